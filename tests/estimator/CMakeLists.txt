imgiv_add_test(NAME test_estimator_marginalization SOURCES test_marginalization.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_gnss_error_states SOURCES test_gnss_error_states.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_gnss_error_model SOURCES test_gnss_error_model.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_input_guard SOURCES test_input_guard.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_vision_reanchoring SOURCES test_vision_reanchoring.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_imu_factor_builder SOURCES test_imu_factor_builder.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_gnss_between_keyframes SOURCES test_gnss_between_keyframes.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
imgiv_add_test(NAME test_camera_frame_buffer SOURCES test_camera_frame_buffer.cpp
               DEPENDS imgiv::estimator LABELS estimator vision)
imgiv_add_test(NAME test_unobserved_clocks SOURCES test_unobserved_clocks.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_gnss_satellite_selection SOURCES test_gnss_satellite_selection.cpp
               DEPENDS imgiv::estimator LABELS estimator)
imgiv_add_test(NAME test_imu_reintegration SOURCES test_imu_reintegration.cpp
               DEPENDS imgiv::estimator imgiv::sim LABELS estimator)
