// The satellites the estimator's measurement builder uses are the ones SPP uses: on the
// mosaic-X5 recording (GPS, GLONASS, Galileo, BeiDou, QZSS), at every epoch, the builder at
// SPP's position with SPP's mask and no C/N0 mask keeps exactly the satellites SppSolver
// (RAIM off) solves with. Its QZSS ephemerides have the L1C/LEX health bit set, which the
// ephemeris selection ignores as RTKLIB does; a second health test of the builder's own
// dropped J02, J03 and J07 and moved the fused static solution 0.5 m from SPP's.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "imgiv/estimator/gnss_measurement_builder.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/gnss/spp.h"

namespace {

using namespace imgiv;

std::filesystem::path mosaicDir() {
  if (const char* env = std::getenv("IMGIV_DATA")) return std::filesystem::path(env) / "gnss" / "mosaic-x5-static";
  return std::filesystem::path(IMGIV_SOURCE_DIR) / ".." / "shared" / "data" / "gnss" / "mosaic-x5-static";
}

TEST(GnssSatelliteSelection, TheBuilderUsesTheSatellitesSppUsesQzssIncluded) {
  const std::filesystem::path d = mosaicDir();
  if (!std::filesystem::exists(d / "rover.obs")) GTEST_SKIP() << "recording not found in " << d << " (set IMGIV_DATA)";
  const gnss::NavigationData nav = gnss::readRinexNavigation((d / "base.nav").string());
  const gnss::ObservationData obs = gnss::readRinexObservation((d / "rover.obs").string());
  gnss::SppOptions so;
  so.raim.enabled = false;
  gnss::SppSolver spp(nav, obs.header, so);
  estimator::GnssNoiseOptions go;
  go.elevation_mask_deg = 15.0;  // SppOptions' default
  go.cn0_mask_dbhz = 0.0;
  const estimator::GnssMeasurementBuilder builder(nav, obs.header, go);
  int epochs = 0, qzss = 0;
  for (std::size_t i = 0; i < obs.epochs.size(); i += 30) {
    const gnss::SppSolution fix = spp.solve(obs.epochs[i]);
    ASSERT_TRUE(fix.valid) << fix.status;
    std::set<int> used;
    for (const gnss::SatelliteResidual& s : fix.satellites)
      if (s.used) used.insert(s.sat.toIndex());
    std::set<int> built;
    for (const factors::SatelliteMeasurement& m : builder.build(obs.epochs[i], fix.position_ecef)) built.insert(m.sat_id);
    EXPECT_EQ(built, used) << "epoch " << i;
    qzss += static_cast<int>(std::count_if(used.begin(), used.end(), [](int id) {
      return gnss::SatelliteId::fromIndex(id).system == gnss::GnssSystem::kQzss;
    }));
    ++epochs;
  }
  EXPECT_EQ(epochs, 11);
  EXPECT_GE(qzss, epochs);  // at least one QZSS satellite an epoch
}

}  // namespace
