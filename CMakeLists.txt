# 3.22: Ubuntu 22.04 / ROS 2 Humble; nothing newer is used.
cmake_minimum_required(VERSION 3.22)
project(imgiv VERSION 0.1.0 LANGUAGES CXX C)

# imgiv: tightly-coupled GNSS/INS/Vision factor-graph smoother with integrity monitoring.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IMGIV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IMGIV_BUILD_BENCHMARKS "Build the Google Benchmark harnesses" ON)
option(IMGIV_BUILD_TOOLS "Build the imgiv command-line program" ON)
option(IMGIV_BUILD_EXAMPLES "Build the examples in examples/" ON)
option(IMGIV_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# Off, every test file is its own translation unit (a quicker rebuild after editing one file).
option(IMGIV_UNITY_TESTS "Compile each test suite in batches of files (unity build)" ON)
set(IMGIV_TEST_UNITY_BATCH 4 CACHE STRING "Test files per translation unit of a unity test build")
set(IMGIV_SANITIZERS "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
set(IMGIV_NO_SANITIZE "" CACHE STRING "Checks taken back out of IMGIV_SANITIZERS, e.g. alignment,null")

if(IMGIV_SANITIZERS)
  add_compile_options(-fsanitize=${IMGIV_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${IMGIV_SANITIZERS})
  if(IMGIV_NO_SANITIZE)
    # After -fsanitize= on the command line, where GCC reads it as the exception it is.
    add_compile_options(-fno-sanitize=${IMGIV_NO_SANITIZE})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ImgivHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)

# Each module is a folder with its own CMakeLists.txt; modules not written yet are skipped.
# IMGIV_MODULES restricts the build to some of them (e.g. "core;factors"), for work on one module;
# empty (the default) builds all, so that a build folder configured before a module was added
# gets it too.
set(IMGIV_ALL_MODULES core factors frontend/csv frontend/gnss frontend/vision frontend/imu sim integrity estimator app)
set(IMGIV_MODULES "" CACHE STRING "Modules to build (empty: all)")
set(imgiv_modules ${IMGIV_MODULES})
if(NOT imgiv_modules)
  set(imgiv_modules ${IMGIV_ALL_MODULES})
endif()
foreach(module IN LISTS imgiv_modules)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(IMGIV_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()

if(IMGIV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(IMGIV_BUILD_EXAMPLES AND TARGET imgiv_core)
  add_subdirectory(examples)
endif()

if(IMGIV_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(IMGIV_BUILD_FUZZERS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# Package export: find_package(imgiv) gives imgiv::core, imgiv::factors, ...
# Modules register the packages their public targets need with imgiv_package_dependency().
get_property(_deps GLOBAL PROPERTY IMGIV_PACKAGE_DEPENDENCIES)
set(IMGIV_FIND_DEPENDENCIES "")
foreach(dep IN LISTS _deps)
  string(APPEND IMGIV_FIND_DEPENDENCIES "find_dependency(${dep})\n")
endforeach()
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/imgivConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/imgivConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imgiv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/imgivConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT imgivTargets NAMESPACE imgiv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imgiv)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/imgivConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/imgivConfigVersion.cmake
              cmake/FindCHOLMOD.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imgiv)
