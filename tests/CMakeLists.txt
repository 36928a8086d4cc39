find_package(GTest REQUIRED)
include(GoogleTest)
# One folder of suites per module; modules not written yet are skipped.
foreach(suite core factors gnss vision imu sim estimator integrity tools install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt)
    add_subdirectory(${suite})
  endif()
endforeach()
