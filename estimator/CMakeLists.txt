# imgiv::estimator — the GNSS/INS/Vision sliding-window smoother (no file I/O: the dataset
# runner that feeds it from files is app/).
imgiv_add_module(NAME estimator
  SOURCES
    src/estimator.cpp
    src/initializer.cpp
    src/vision_landmarks.cpp
    src/camera_frame_buffer.cpp
    src/gnss_factor_builder.cpp
    src/snapshot_solution.cpp
    src/gnss_measurement_builder.cpp
    src/estimator_integrity.cpp
    src/integrity_round.cpp
    src/imu_worst_step.cpp
    src/imu_sample_steps.cpp
    src/measurement_worst_fault.cpp
    src/integrity_separation.cpp
    src/estimator_input.cpp
    src/input_guard.cpp
    src/imu_factor_builder.cpp
    src/gnss_error_states.cpp
    src/window_update.cpp
  DEPENDS imgiv::core imgiv::factors imgiv::gnss imgiv::integrity)
