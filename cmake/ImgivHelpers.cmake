# imgiv_add_module(NAME name SOURCES ... DEPENDS ...)
#   A library imgiv_<name>, aliased imgiv::<name>, with public headers in include/,
#   exported for find_package(imgiv), warnings on.
function(imgiv_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  set(target imgiv_${M_NAME})
  add_library(${target} ${M_SOURCES})
  add_library(imgiv::${M_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME imgiv_${M_NAME})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${M_DEPENDS} PRIVATE ${M_PRIVATE_DEPENDS})
  imgiv_warnings(${target})
  install(TARGETS ${target} EXPORT imgivTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(imgiv_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# imgiv_add_test(NAME name SOURCES ... DEPENDS ... [LABELS ...] [COST seconds])
# COST: the rough run time of the executable's longest test on one core. A parallel ctest
# without timings of an earlier run (a clean clone) starts the costliest tests first, so that a
# long test does not start last and run alone at the end.
# A suite of several files is compiled as a unity build (IMGIV_UNITY_TESTS, on by default):
# IMGIV_TEST_UNITY_BATCH files go into one translation unit. The test files are heavy in Eigen
# and GoogleTest templates that each file instantiates again; four of them in one unit compile
# in about a third of the time of four units, and the suite links once. Each test file is then
# compiled beside its batch-mates: helpers in its anonymous namespace need names of their own.
function(imgiv_add_test)
  cmake_parse_arguments(T "" "NAME;COST" "SOURCES;DEPENDS;LABELS" ${ARGN})
  # A suite of a built module may test it with another module (the estimator's with the
  # simulator's datasets): with IMGIV_MODULES leaving that one out, the test is left out.
  foreach(dep IN LISTS T_DEPENDS)
    if(dep MATCHES "^imgiv::" AND NOT TARGET ${dep})
      message(STATUS "imgiv: test ${T_NAME} left out (it needs ${dep}, not in IMGIV_MODULES)")
      return()
    endif()
  endforeach()
  add_executable(${T_NAME} ${T_SOURCES})
  if(IMGIV_UNITY_TESTS)
    set_target_properties(${T_NAME} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${IMGIV_TEST_UNITY_BATCH})
    # Included into the unity unit, a test file's fixtures in its anonymous namespace look to GCC
    # like a header's, and every TEST_F derived from one draws -Wsubobject-linkage.
    target_compile_options(${T_NAME} PRIVATE -Wno-subobject-linkage)
  endif()
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPENDS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(${T_NAME} PRIVATE IMGIV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  imgiv_warnings(${T_NAME})
  if(NOT T_COST)
    set(T_COST 0)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 TEST_LIST ${T_NAME}_TESTS PROPERTIES COST ${T_COST})
  # The labels are set by a file of our own that ctest reads after the discovered tests: passed
  # in gtest_discover_tests' PROPERTIES, a list of several labels reaches the generated
  # set_tests_properties() as separate arguments, the first the only label and the rest taken
  # for property names (COST among them).
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake)
  # (The list is empty while the executable is not built: ctest then lists one NOT_BUILT test.)
  file(WRITE ${labels_file}
    "if(${T_NAME}_TESTS)\n  set_tests_properties(\${${T_NAME}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

# imgiv_package_dependency(OpenCV) — a package that find_package(imgiv) must find too.
function(imgiv_package_dependency)
  string(JOIN " " dep ${ARGN})
  set_property(GLOBAL APPEND PROPERTY IMGIV_PACKAGE_DEPENDENCIES "${dep}")
endfunction()
