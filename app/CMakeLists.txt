# imgiv::app — the application around the estimator: the dataset runner (a dataset folder in,
# epochs.csv, trajectory.tum and summary.json out) and the evaluation against the truth.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

imgiv_add_module(NAME app
  SOURCES
    src/dataset_runner.cpp
    src/dataset_inputs.cpp
    src/run_outputs.cpp
    src/worst_directions_csv.cpp
    src/integrity_evaluation.cpp
    src/yaw_unobservable_solution.cpp
  DEPENDS imgiv::estimator imgiv::gnss imgiv::vision imgiv::sim nlohmann_json::nlohmann_json
  PRIVATE_DEPENDS yaml-cpp)
imgiv_package_dependency(yaml-cpp)
imgiv_package_dependency(nlohmann_json 3)
