# The commands (imgiv montecarlo, table, consistency, sweep, import-bag, run) run as a user runs
# them, on a few seeds of a short scenario, and checked against an independent recount from the
# files they wrote and against Boost.Math directly.
find_package(Boost REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
# test_import_bag.cpp: a bag written from a simulation by Debian's python3-rosbag (scripts/setup).
imgiv_add_test(NAME test_tools
  SOURCES test_validation_commands.cpp test_consistency_command.cpp test_sweep_command.cpp test_import_bag.cpp
          test_run_camera_flags.cpp
  DEPENDS imgiv::app imgiv::sim imgiv::gnss imgiv::vision Boost::headers nlohmann_json::nlohmann_json
          ${OpenCV_LIBS}
  LABELS tools COST 40)
target_include_directories(test_tools PRIVATE ${PROJECT_SOURCE_DIR}/tools/commands)
target_compile_definitions(test_tools PRIVATE IMGIV_BINARY="$<TARGET_FILE:imgiv>")
add_dependencies(test_tools imgiv)
add_test(NAME tools.VersionFlag COMMAND imgiv --version)
set_tests_properties(tools.VersionFlag PROPERTIES LABELS tools PASS_REGULAR_EXPRESSION "^imgiv ${PROJECT_VERSION}")
# tools/cluster: a Slurm array on a single-node cluster started by the test, and GNU parallel.
add_test(NAME tools.ClusterCampaign
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_cluster_campaign.sh $<TARGET_FILE:imgiv> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.ClusterCampaign PROPERTIES LABELS "tools;cluster" SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
# imgiv import-bag: needs Debian's python3-rosbag (scripts/setup); a bag written from a simulation.
add_test(NAME tools.ImportBagTables COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/import_bag/test_import_tables.py)
set_tests_properties(tools.ImportBagTables PROPERTIES LABELS tools)
add_test(NAME tools.OutageDrift COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/outage_drift/test_outage_drift.py)
set_tests_properties(tools.OutageDrift PROPERTIES LABELS tools)
