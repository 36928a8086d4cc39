# A host program embedding the estimator (no dataset folder, no file I/O in the library).
add_executable(embed_estimator embed_estimator.cpp)
target_link_libraries(embed_estimator PRIVATE imgiv::estimator imgiv::sim imgiv::gnss)
if(IMGIV_BUILD_TESTS)
  # The example must get the window started (exit 0) on 30 s of the sports field.
  add_test(NAME example_embed_estimator COMMAND embed_estimator 30)
  set_tests_properties(example_embed_estimator PROPERTIES LABELS example TIMEOUT 300)
endif()
