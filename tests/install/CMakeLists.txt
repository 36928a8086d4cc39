# Installs the project into a temporary prefix, then configures, builds and runs a tiny
# consumer project against it with find_package(imgiv REQUIRED): embedding is proven.
add_test(NAME install.ConsumerProjectBuildsAgainstInstalledPackage
  COMMAND ${CMAKE_COMMAND}
    -DIMGIV_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DBUILD_TYPE=$<CONFIG>
    -DIMGIV_VERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer_test.cmake)
set_tests_properties(install.ConsumerProjectBuildsAgainstInstalledPackage PROPERTIES
  LABELS install TIMEOUT 900 RUN_SERIAL TRUE)
