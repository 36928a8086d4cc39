# imgiv::gnss: RINEX I/O, broadcast ephemerides, corrections, SPP with RAIM FDE.
find_package(Boost REQUIRED)
imgiv_add_module(NAME gnss
  SOURCES
    src/gnss_time.cpp
    src/satellite_id.cpp
    src/navigation_data.cpp
    src/satellite_state.cpp
    src/line_of_sight.cpp
    src/troposphere.cpp
    src/ionosphere.cpp
    src/rinex_observation_writer.cpp
    src/rinex_navigation_writer.cpp
    src/rinex_observation_reader.cpp
    src/rinex_navigation_reader.cpp
    src/signal.cpp
    src/pseudorange_corrections.cpp
    src/position_clock_step.cpp
    src/raim.cpp
    src/spp.cpp
  DEPENDS Eigen3::Eigen imgiv::core
  PRIVATE_DEPENDS Boost::boost)
# Boost is private, but a static library's link interface still names Boost::boost, so
# find_package(imgiv) must find Boost too.
imgiv_package_dependency(Boost)
