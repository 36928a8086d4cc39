# The smoother epoch's stages on simulator windows: reference shape and scaling
# (benchmarks/README.md).
if(TARGET imgiv::sim AND TARGET imgiv::factors)
  add_executable(integrity_window_benchmark integrity_window_benchmark.cpp
                 ${PROJECT_SOURCE_DIR}/benchmarks/window/reference_window.cpp)
  target_include_directories(integrity_window_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks/window)
  target_link_libraries(integrity_window_benchmark PRIVATE imgiv::integrity imgiv::factors imgiv::sim
                        benchmark::benchmark)
  imgiv_warnings(integrity_window_benchmark)
endif()
