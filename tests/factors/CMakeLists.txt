# test_imu_euroc.cpp reads the EuRoC recording of $IMGIV_DATA (skipped without it).
imgiv_add_test(NAME test_factors
  SOURCES test_imu_factor.cpp test_imu_euroc.cpp test_inverse_depth_factor.cpp test_gnss_factors.cpp
          test_clock_prior_between.cpp test_correlated_error_factors.cpp test_excluded_factor.cpp
          test_imu_propagated_gnss_factors.cpp
  DEPENDS imgiv::factors LABELS factors data)
