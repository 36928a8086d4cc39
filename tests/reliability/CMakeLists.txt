# Reliability suite: the inputs the fuzzers (fuzz/) found to crash a reader, each
# read again by that reader, which must reject it with a clean exception naming the problem.
imgiv_add_test(NAME test_reliability_reader_regressions
  SOURCES test_reader_regressions.cpp
  DEPENDS imgiv::gnss imgiv::vision imgiv::sim
  LABELS reliability)

# Degenerate conditions and the epochs' failed status on short simulated runs:
# 13 tests of 2-7 s each in Release (59 s in all), 49-190 s each under ASan+UBSan on a loaded
# 2-core machine (1880 s in all, 16 min with -j2)
# (label 'degenerate', to leave them out of a sanitizer run with -LE degenerate if CI is short).
imgiv_add_test(NAME test_reliability_degenerate
  SOURCES test_degenerate_conditions.cpp
  DEPENDS imgiv::app imgiv::sim yaml-cpp
  LABELS reliability degenerate)

# The soak run: a tool, not a test (the 1500 s run takes minutes). Built with the
# tests; run build/tests/reliability/reliability_soak [--duration S].
add_executable(reliability_soak soak.cpp)
target_link_libraries(reliability_soak PRIVATE imgiv::app imgiv::sim)
target_compile_definitions(reliability_soak PRIVATE IMGIV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(reliability_soak PRIVATE -Wall -Wextra -Wpedantic)
