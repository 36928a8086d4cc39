find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(nlohmann_json REQUIRED)
imgiv_add_test(NAME test_sim
  SOURCES test_sim_trajectory_imu.cpp test_sim_camera.cpp test_sim_gnss.cpp test_sim_dataset.cpp
          test_sim_images_nav.cpp test_sim_cli.cpp test_sim_gnss_outage.cpp test_sim_truth_file.cpp
          test_sim_replay.cpp
  DEPENDS imgiv::sim imgiv::csv yaml-cpp nlohmann_json::nlohmann_json ${OpenCV_LIBS} LABELS sim)
if(TARGET imgiv)
  # test_sim_cli.cpp and test_sim_replay.cpp run `imgiv simulate`.
  target_compile_definitions(test_sim PRIVATE IMGIV_CLI="$<TARGET_FILE:imgiv>")
  add_dependencies(test_sim imgiv)
endif()
