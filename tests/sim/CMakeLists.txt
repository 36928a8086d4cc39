imgiv_add_test(NAME test_sim_trajectory_imu SOURCES test_sim_trajectory_imu.cpp DEPENDS imgiv::sim LABELS sim)
imgiv_add_test(NAME test_sim_camera SOURCES test_sim_camera.cpp DEPENDS imgiv::sim LABELS sim)
imgiv_add_test(NAME test_sim_gnss SOURCES test_sim_gnss.cpp DEPENDS imgiv::sim LABELS sim)
imgiv_add_test(NAME test_sim_dataset SOURCES test_sim_dataset.cpp DEPENDS imgiv::sim yaml-cpp LABELS sim)
