find_package(GTest REQUIRED)
include(GoogleTest)
# GeographicLib (Debian libgeographiclib-dev) is the oracle of core's geodesy test; only the
# tests link it.
find_library(GEOGRAPHICLIB_LIBRARY NAMES GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geocentric.hpp REQUIRED)
add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
set_target_properties(GeographicLib::GeographicLib PROPERTIES
  IMPORTED_LOCATION ${GEOGRAPHICLIB_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${GEOGRAPHICLIB_INCLUDE_DIR})
# One folder of suites per module; a suite is added when its folder and module exist.
foreach(suite core factors csv gnss vision imu sim estimator integrity app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt AND TARGET imgiv::${suite})
    add_subdirectory(${suite})
  endif()
endforeach()
# Cross-module suites: bad input and degenerate conditions (needs the dataset runner), and the
# regression inputs found by the fuzzers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reliability/CMakeLists.txt AND TARGET imgiv::app)
  add_subdirectory(reliability)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt AND TARGET imgiv)
  add_subdirectory(tools)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/install/CMakeLists.txt)
  add_subdirectory(install)
endif()
