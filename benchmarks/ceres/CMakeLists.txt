# imgiv against Ceres on the same window (the targets of benchmarks/README.md): the same factor
# code as ceres::CostFunctions, and native SizedCostFunctions, on the reference window and on a
# window recorded from the estimator.
find_package(Ceres QUIET)
if(Ceres_FOUND AND TARGET imgiv::sim AND TARGET imgiv::factors AND TARGET imgiv::integrity AND TARGET imgiv::estimator)
  add_executable(ceres_comparison_benchmark ceres_comparison_benchmark.cpp imgiv_ceres_adapter.cpp
                 native_cost_functions.cpp native_estimator_costs.cpp
                 ${PROJECT_SOURCE_DIR}/benchmarks/window/reference_window.cpp
                 ${PROJECT_SOURCE_DIR}/benchmarks/window/estimator_window.cpp
                 ${PROJECT_SOURCE_DIR}/benchmarks/estimator/estimator_stream.cpp)
  target_include_directories(ceres_comparison_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks/window
                             ${PROJECT_SOURCE_DIR}/benchmarks/estimator)
  target_link_libraries(ceres_comparison_benchmark PRIVATE imgiv::estimator imgiv::integrity imgiv::factors imgiv::sim
                        imgiv::gnss Ceres::ceres benchmark::benchmark)
  imgiv_warnings(ceres_comparison_benchmark)
  # The agreement checks alone (both solvers reach the same cost and estimate on both windows,
  # Ceres' covariance and the Eigen leverages match imgiv's on the reference window): ~10 s, so
  # they run with the test suite.
  if(IMGIV_BUILD_TESTS)
    add_test(NAME bench_ceres_agreement COMMAND ceres_comparison_benchmark --check-only)
    set_tests_properties(bench_ceres_agreement PROPERTIES LABELS "bench" TIMEOUT 120)
  endif()
else()
  message(STATUS "benchmarks/ceres: skipped (Ceres ${Ceres_FOUND}, needs imgiv::sim, factors, integrity, estimator)")
endif()
