# A diagnostic of the window's solves (window_dump.cpp); not installed.
if(TARGET imgiv::app)
  add_executable(window_dump window_dump.cpp)
  target_link_libraries(window_dump PRIVATE imgiv::app imgiv::core)
  imgiv_warnings(window_dump)
endif()
