# libFuzzer targets for the readers of untrusted input. A separate clang build:
#   scripts/fuzz [seconds]   (configures build-fuzz, builds these, seeds and runs each target)
# The module libraries are instrumented through IMGIV_SANITIZERS=fuzzer-no-link,address,undefined
# (set by scripts/fuzz); the targets themselves link libFuzzer's main with -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "IMGIV_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
endif()

function(imgiv_add_fuzzer name)
  cmake_parse_arguments(F "" "" "DEPENDS" ${ARGN})
  foreach(dep IN LISTS F_DEPENDS)
    if(NOT TARGET ${dep})
      message(STATUS "fuzz: ${name} skipped (${dep} is not built)")
      return()
    endif()
  endforeach()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_DEPENDS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  imgiv_warnings(${name})
  set_property(GLOBAL APPEND PROPERTY IMGIV_FUZZERS ${name})
endfunction()

imgiv_add_fuzzer(fuzz_rinex_observation DEPENDS imgiv::gnss)
imgiv_add_fuzzer(fuzz_rinex_navigation DEPENDS imgiv::gnss)
imgiv_add_fuzzer(fuzz_csv_table DEPENDS imgiv::csv)
imgiv_add_fuzzer(fuzz_imu_csv DEPENDS imgiv::sim imgiv::vision)
imgiv_add_fuzzer(fuzz_groundtruth_csv DEPENDS imgiv::sim)
imgiv_add_fuzzer(fuzz_features_csv DEPENDS imgiv::vision)
imgiv_add_fuzzer(fuzz_camera_yaml DEPENDS imgiv::vision)
imgiv_add_fuzzer(fuzz_fault_yaml DEPENDS imgiv::sim)

get_property(_fuzzers GLOBAL PROPERTY IMGIV_FUZZERS)
add_custom_target(imgiv_fuzzers DEPENDS ${_fuzzers})
# The list of built targets, for scripts/fuzz.
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzzers.txt CONTENT "$<JOIN:${_fuzzers},\n>\n")
