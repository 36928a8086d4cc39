# imgiv::vision — camera models and the OpenCV feature tracker.
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc video features2d calib3d imgcodecs)

imgiv_add_module(NAME vision
  SOURCES
    src/camera_model.cpp
    src/radtan_distortion.cpp
    src/pinhole_radtan_camera.cpp
    src/equidistant_camera.cpp
    src/mei_camera.cpp
    src/camera_model_loader.cpp
    src/shi_tomasi_detector.cpp
    src/feature_tracker.cpp
    src/features_csv.cpp
    src/image_list.cpp
    src/gyro_integration.cpp
    src/image_sequence.cpp
    src/track_dataset.cpp
  PRIVATE_DEPENDS imgiv::csv
  DEPENDS Eigen3::Eigen yaml-cpp opencv_core opencv_imgproc opencv_video opencv_features2d
          opencv_calib3d opencv_imgcodecs)
imgiv_package_dependency(yaml-cpp)
imgiv_package_dependency(OpenCV COMPONENTS core imgproc video features2d calib3d imgcodecs)
