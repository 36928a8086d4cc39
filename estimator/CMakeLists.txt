# imgiv::estimator — the GNSS/INS/Vision sliding-window smoother and its dataset runner.
find_package(yaml-cpp REQUIRED)

imgiv_add_module(NAME estimator
  SOURCES
    src/estimator.cpp
    src/snapshot_solution.cpp
    src/gnss_measurement_builder.cpp
    src/dataset_runner.cpp
    src/estimator_integrity.cpp
    src/estimator_input.cpp
    src/gnss_error_states.cpp
    src/integrity_evaluation.cpp
  DEPENDS imgiv::core imgiv::factors imgiv::gnss imgiv::vision imgiv::integrity
  PRIVATE_DEPENDS yaml-cpp)
imgiv_package_dependency(yaml-cpp)
