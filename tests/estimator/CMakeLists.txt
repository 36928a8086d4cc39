imgiv_add_test(NAME test_estimator
  SOURCES test_marginalization.cpp test_gnss_error_states.cpp test_gnss_error_model.cpp test_input_guard.cpp
          test_vision_reanchoring.cpp test_imu_factor_builder.cpp test_gnss_between_keyframes.cpp
          test_camera_frame_buffer.cpp test_unobserved_clocks.cpp test_gnss_satellite_selection.cpp
          test_imu_reintegration.cpp test_imu_sample_steps.cpp
  DEPENDS imgiv::estimator imgiv::sim LABELS estimator vision)
