# The validation commands (imgiv montecarlo, imgiv table) run as a user runs them,
# on a few seeds of a short scenario, and checked against an independent recount from the
# epochs.csv they wrote and against Boost.Math directly.
find_package(Boost REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
imgiv_add_test(NAME test_tools_validation SOURCES test_validation_commands.cpp
               DEPENDS Boost::headers nlohmann_json::nlohmann_json LABELS tools COST 30)
target_compile_definitions(test_tools_validation PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools_validation imgiv)
imgiv_add_test(NAME test_tools_consistency SOURCES test_consistency_command.cpp
               DEPENDS Eigen3::Eigen nlohmann_json::nlohmann_json LABELS tools COST 100)
target_include_directories(test_tools_consistency PRIVATE ${PROJECT_SOURCE_DIR}/tools/commands)
target_compile_definitions(test_tools_consistency PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools_consistency imgiv)
add_test(NAME tools.VersionFlag COMMAND imgiv --version)
set_tests_properties(tools.VersionFlag PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "^imgiv ${PROJECT_VERSION}")
imgiv_add_test(NAME test_tools_sweep SOURCES test_sweep_command.cpp
               DEPENDS imgiv::app imgiv::sim nlohmann_json::nlohmann_json Boost::headers LABELS tools COST 20)
target_include_directories(test_tools_sweep PRIVATE ${PROJECT_SOURCE_DIR}/tools/commands)
target_compile_definitions(test_tools_sweep PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools_sweep imgiv)
# tools/cluster: a Slurm array on a single-node cluster started by the test, and GNU parallel.
add_test(NAME tools.ClusterCampaign
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_cluster_campaign.sh $<TARGET_FILE:imgiv> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.ClusterCampaign PROPERTIES LABELS "tools;cluster" SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
# imgiv import-bag: needs Debian's python3-rosbag (scripts/setup); a bag written from a simulation.
imgiv_add_test(NAME test_tools_import_bag SOURCES test_import_bag.cpp
               DEPENDS imgiv::gnss imgiv::sim imgiv::vision nlohmann_json::nlohmann_json ${OpenCV_LIBS} LABELS tools COST 40)
target_compile_definitions(test_tools_import_bag PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools_import_bag imgiv)
add_test(NAME tools.ImportBagTables COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/import_bag/test_import_tables.py)
set_tests_properties(tools.ImportBagTables PROPERTIES LABELS tools)
imgiv_add_test(NAME test_tools_run_camera_flags SOURCES test_run_camera_flags.cpp
               DEPENDS nlohmann_json::nlohmann_json LABELS tools)
target_compile_definitions(test_tools_run_camera_flags PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools_run_camera_flags imgiv)
add_test(NAME tools.OutageDrift COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/outage_drift/test_outage_drift.py)
set_tests_properties(tools.OutageDrift PROPERTIES LABELS tools)
