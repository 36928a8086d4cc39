// libFuzzer target: sim::loadFaultFile (the --faults YAML of `imgiv simulate`).
#include "fuzz_support.h"
#include "imgiv/sim/fault_schedule.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = imgiv::fuzz::writeScratch(data, size, "-faults.yaml");
  imgiv::fuzz::expectCleanOutcome([&] { (void)imgiv::sim::loadFaultFile(path); });
  return 0;
}
