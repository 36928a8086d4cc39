find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d ccalib imgcodecs)
set(vision_tests test_camera_models.cpp test_tracker_euroc.cpp test_shi_tomasi_detector.cpp
    test_tracker_synthetic.cpp test_tracker_bad_input.cpp test_io_and_gyro.cpp)
set(vision_depends imgiv::vision opencv_ccalib opencv_calib3d opencv_imgcodecs)
# On the simulator's rendered images, when the sim module is part of the build.
if(TARGET imgiv::sim AND EXISTS ${PROJECT_SOURCE_DIR}/sim/include/imgiv/sim/image_renderer.h)
  list(APPEND vision_tests test_tracker_sim_images.cpp)
  list(APPEND vision_depends imgiv::sim)
endif()
imgiv_add_test(NAME test_vision SOURCES ${vision_tests} DEPENDS ${vision_depends} LABELS vision)
