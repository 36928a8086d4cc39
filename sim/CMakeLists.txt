# imgiv::sim — the sports-field scenario simulator with fault injection.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

imgiv_add_module(NAME sim
  SOURCES
    src/random.cpp
    src/uniform_bspline.cpp
    src/sports_field_geometry.cpp
    src/sports_field_trajectory.cpp
    src/gravity.cpp
    src/imu_simulator.cpp
    src/scene.cpp
    src/feature_track_simulator.cpp
    src/fault_schedule.cpp
    src/rig.cpp
    src/synthetic_constellation.cpp
    src/gnss_simulator.cpp
    src/dataset_csv.cpp
    src/image_renderer.cpp
    src/handheld_carrier.cpp
    src/replay_trajectory.cpp
    src/truth_file.cpp
    src/replay.cpp
    src/simulator.cpp
  DEPENDS Eigen3::Eigen imgiv::gnss imgiv::vision
  PRIVATE_DEPENDS imgiv::csv yaml-cpp ${OpenCV_LIBS})
# The library is static by default: its private dependencies are in its link interface.
imgiv_package_dependency(yaml-cpp)
imgiv_package_dependency(OpenCV COMPONENTS core imgproc imgcodecs)
