# The estimator end to end through the dataset runner: simulated datasets written to a
# temporary folder, run by app::runDataset, its summary and epochs.csv checked.
imgiv_add_test(NAME test_app
  SOURCES test_estimator_sim.cpp test_estimator_integrity.cpp test_estimator_images.cpp
          test_estimator_landmark_behind.cpp test_summary_json.cpp test_yaw_unobservable.cpp
          test_run_outputs.cpp test_unaligned_camera.cpp test_solution_separation_run.cpp
          test_satellite_fault_groups.cpp test_imu_step_starts.cpp test_integrity_outage.cpp
          test_separation_exclusion_run.cpp test_vision_outage_heading.cpp
          test_outage_unobservable_directions.cpp test_risk_numbers.cpp
  DEPENDS imgiv::app imgiv::sim imgiv::gnss yaml-cpp LABELS app estimator integrity vision COST 25)
