# A diagnostic of the window's solves (window_dump.cpp); not installed.
if(TARGET imgiv::app)
  add_executable(window_dump window_dump.cpp)
  target_link_libraries(window_dump PRIVATE imgiv::app imgiv::core)
  target_include_directories(window_dump PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  imgiv_warnings(window_dump)
endif()
