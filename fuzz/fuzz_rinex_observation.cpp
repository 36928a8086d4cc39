// libFuzzer target: gnss::readRinexObservation (RINEX 2.10-3.05 observation files).
#include <sstream>
#include <string>

#include "fuzz_support.h"
#include "imgiv/gnss/rinex_observation_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imgiv::fuzz::expectCleanOutcome([&] {
    std::istringstream is(std::string(reinterpret_cast<const char*>(data), size));
    const auto obs = imgiv::gnss::readRinexObservation(is, "fuzz.obs");
    // Touch what was read, so that the sanitizers see every element.
    std::size_t n = 0;
    for (const auto& ep : obs.epochs) n += ep.satellites.size() + (ep.time.toString().empty() ? 1 : 0);
    (void)n;
  });
  return 0;
}
