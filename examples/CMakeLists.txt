# A host program embedding the estimator (no dataset folder, no file I/O in the library).
if(TARGET imgiv_estimator AND TARGET imgiv_sim)
  add_executable(embed_estimator embed_estimator.cpp)
  target_link_libraries(embed_estimator PRIVATE imgiv::estimator imgiv::sim imgiv::gnss)
  if(IMGIV_BUILD_TESTS)
    # The example must get the window started (exit 0) on 30 s of the sports field.
    add_test(NAME example_embed_estimator COMMAND embed_estimator 30)
    set_tests_properties(example_embed_estimator PROPERTIES LABELS example TIMEOUT 300)
  endif()
endif()

# Core's fixed-lag smoother with the application's own factors (range beacons, no sensors of
# imgiv's): imgiv::core only.
add_executable(range_beacon_smoother range_beacon_smoother.cpp)
target_link_libraries(range_beacon_smoother PRIVATE imgiv::core)
imgiv_warnings(range_beacon_smoother)
if(IMGIV_BUILD_TESTS)
  # Exits 1 when the RMS error, the mean NEES, the exclusions or the analysis reuse is wrong.
  add_test(NAME example_range_beacon_smoother COMMAND range_beacon_smoother)
  set_tests_properties(example_range_beacon_smoother PROPERTIES LABELS example TIMEOUT 120)
  # The example's factors: analytic Jacobians against central differences.
  find_package(GTest REQUIRED)
  include(GoogleTest)
  imgiv_add_test(NAME test_range_beacon_factors SOURCES ${PROJECT_SOURCE_DIR}/tests/examples/test_range_beacon_factors.cpp
                 DEPENDS imgiv::core LABELS example)
  target_include_directories(test_range_beacon_factors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
