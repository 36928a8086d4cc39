imgiv_add_module(NAME factors
  SOURCES
    src/imu_preintegration.cpp
    src/imu_sample_influence.cpp
    src/running_preintegration.cpp
    src/imu_factor.cpp
    src/inverse_depth_factor.cpp
    src/gnss_receiver_model.cpp
    src/pseudorange_factor.cpp
    src/imu_propagated_gnss_factors.cpp
    src/doppler_factor.cpp
    src/clock_factors.cpp
    src/correlated_error_factors.cpp
    src/excluded_factor.cpp
  DEPENDS imgiv::core)
