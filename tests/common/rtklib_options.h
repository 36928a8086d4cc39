#pragma once
// rnx2rtkp's options file for the tests that run RTKLIB's single-point solution: the one copy
// of the options, tools/rtklib_spp.conf, with the elevation mask, the systems (pos1-navsys bits
// G 1, R 4, E 8, J 16, C 32) and any overriding lines after it (rnx2rtkp keeps an option's last value).
#include <filesystem>
#include <fstream>
#include <string>

namespace imgiv::testing {

inline std::string writeRtklibOptions(const std::filesystem::path& dir, int navsys, double elmask_deg,
                                      const std::string& overrides = "") {
  const auto path = dir / "spp.conf";
  std::ifstream common(std::filesystem::path(IMGIV_SOURCE_DIR) / "tools" / "rtklib_spp.conf");
  std::ofstream os(path);
  os << common.rdbuf() << "pos1-elmask        =" << elmask_deg << "\n"
     << "pos1-navsys        =" << navsys << "\n"
     << overrides;
  return path.string();
}

}  // namespace imgiv::testing
