# Reliability suite (issue 10): the inputs the fuzzers (fuzz/) found to crash a reader, each
# read again by that reader, which must reject it with a clean exception naming the problem.
imgiv_add_test(NAME test_reliability_reader_regressions
  SOURCES test_reader_regressions.cpp
  DEPENDS imgiv::gnss imgiv::vision imgiv::sim
  LABELS reliability)
