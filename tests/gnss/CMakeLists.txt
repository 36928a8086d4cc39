imgiv_add_test(NAME test_gnss
  SOURCES test_spp_rtklib.cpp test_satellite_state_rtklib.cpp test_gnss_time.cpp test_rinex_io.cpp
          test_raim.cpp test_position_clock_step.cpp
  DEPENDS imgiv::gnss LABELS gnss)
if(TARGET imgiv)
  # test_spp_rtklib.cpp runs `imgiv spp` too.
  target_compile_definitions(test_gnss PRIVATE IMGIV_CLI="$<TARGET_FILE:imgiv>")
  add_dependencies(test_gnss imgiv)
endif()
# imgiv spp against rnx2rtkp epoch by epoch on a 10 min slice (tools/rtklib_spp.py); skipped without rtklib.
if(TARGET imgiv)
  add_test(NAME gnss.SppAgreesWithRtklibOnASlice
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_rtklib_spp_slice.py $<TARGET_FILE:imgiv> ${PROJECT_SOURCE_DIR})
  set_tests_properties(gnss.SppAgreesWithRtklibOnASlice PROPERTIES LABELS gnss SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
