find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d ccalib)
imgiv_add_test(NAME test_vision_camera_models
  SOURCES test_camera_models.cpp
  DEPENDS imgiv::vision opencv_ccalib opencv_calib3d
  LABELS vision)
imgiv_add_test(NAME test_vision_tracker_euroc
  SOURCES test_tracker_euroc.cpp
  DEPENDS imgiv::vision
  LABELS vision)
imgiv_add_test(NAME test_vision_shi_tomasi
  SOURCES test_shi_tomasi_detector.cpp
  DEPENDS imgiv::vision
  LABELS vision)
imgiv_add_test(NAME test_vision_tracker_synthetic
  SOURCES test_tracker_synthetic.cpp
  DEPENDS imgiv::vision opencv_calib3d
  LABELS vision)
imgiv_add_test(NAME test_vision_tracker_bad_input
  SOURCES test_tracker_bad_input.cpp
  DEPENDS imgiv::vision opencv_calib3d opencv_imgcodecs
  LABELS vision)
imgiv_add_test(NAME test_vision_io
  SOURCES test_io_and_gyro.cpp
  DEPENDS imgiv::vision
  LABELS vision)
# On the simulator's rendered images, when the sim module is part of the build.
if(TARGET imgiv::sim AND EXISTS ${PROJECT_SOURCE_DIR}/sim/include/imgiv/sim/image_renderer.h)
  imgiv_add_test(NAME test_vision_tracker_sim_images
    SOURCES test_tracker_sim_images.cpp
    DEPENDS imgiv::vision imgiv::sim
    LABELS vision)
endif()
