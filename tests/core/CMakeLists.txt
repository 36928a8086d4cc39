find_package(Boost REQUIRED)
# test_chi_square.cpp checks against Boost.Math; test_geodesy.cpp against GeographicLib.
imgiv_add_test(NAME test_core
  SOURCES test_rot3_pose3.cpp test_noise_and_robust.cpp test_sparse_solver.cpp test_nonlinear_optimizer.cpp
          test_marginalization.cpp test_factor_graph.cpp test_epoch_speedups.cpp test_linearization_reuse.cpp
          test_marginals.cpp test_fixed_lag_smoother.cpp test_selected_inverse_runs.cpp test_chi_square.cpp
          test_geodesy.cpp test_block_adjacency.cpp
  DEPENDS imgiv::core Boost::headers GeographicLib::GeographicLib LABELS core)
