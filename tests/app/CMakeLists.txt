# The estimator end to end through the dataset runner: simulated datasets written to a
# temporary folder, run by app::runDataset, its summary and epochs.csv checked.
imgiv_add_test(NAME test_estimator_sim SOURCES test_estimator_sim.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator)
imgiv_add_test(NAME test_estimator_integrity SOURCES test_estimator_integrity.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator)
imgiv_add_test(NAME test_estimator_images SOURCES test_estimator_images.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator vision COST 30)
imgiv_add_test(NAME test_estimator_landmark_behind SOURCES test_estimator_landmark_behind.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator vision)
imgiv_add_test(NAME test_summary_json SOURCES test_summary_json.cpp DEPENDS imgiv::app LABELS app)
imgiv_add_test(NAME test_yaw_unobservable SOURCES test_yaw_unobservable.cpp
               DEPENDS imgiv::app imgiv::sim imgiv::gnss yaml-cpp LABELS app estimator)
imgiv_add_test(NAME test_run_outputs SOURCES test_run_outputs.cpp
               DEPENDS imgiv::app imgiv::sim yaml-cpp LABELS app)
imgiv_add_test(NAME test_unaligned_camera SOURCES test_unaligned_camera.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator vision)
imgiv_add_test(NAME test_solution_separation_run SOURCES test_solution_separation_run.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator integrity)
imgiv_add_test(NAME test_satellite_fault_groups SOURCES test_satellite_fault_groups.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator integrity)
imgiv_add_test(NAME test_imu_step_inside_intervals SOURCES test_imu_step_inside_intervals.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator integrity)
imgiv_add_test(NAME test_integrity_outage SOURCES test_integrity_outage.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator integrity)
imgiv_add_test(NAME test_separation_exclusion_run SOURCES test_separation_exclusion_run.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator integrity COST 25)
imgiv_add_test(NAME test_vision_outage_heading SOURCES test_vision_outage_heading.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator vision)
imgiv_add_test(NAME test_outage_unobservable_directions SOURCES test_outage_unobservable_directions.cpp
               DEPENDS imgiv::app imgiv::sim LABELS app estimator vision)
