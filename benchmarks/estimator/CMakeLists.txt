# The estimator's steady-state epoch on the sports-field simulation (the 2 ms keyframe target of
# benchmarks/README.md).
if(TARGET imgiv::sim)
  add_executable(estimator_epoch_benchmark estimator_epoch_benchmark.cpp estimator_stream.cpp)
  target_include_directories(estimator_epoch_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks/window)
  target_link_libraries(estimator_epoch_benchmark PRIVATE imgiv::estimator imgiv::sim imgiv::gnss benchmark::benchmark)
  imgiv_warnings(estimator_epoch_benchmark)
endif()
