// libFuzzer target: gnss::readRinexNavigation (RINEX 2.10-3.05 navigation files).
#include <sstream>
#include <string>

#include "fuzz_support.h"
#include "imgiv/gnss/rinex_navigation_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imgiv::fuzz::expectCleanOutcome([&] {
    std::istringstream is(std::string(reinterpret_cast<const char*>(data), size));
    imgiv::gnss::NavigationReadStats stats;
    const auto nav = imgiv::gnss::readRinexNavigation(is, "fuzz.nav", &stats);
    (void)nav;
  });
  return 0;
}
