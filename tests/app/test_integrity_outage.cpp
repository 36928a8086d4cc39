// The integrity step through a GNSS outage on a 55 s simulated sports field with camera (seed
// 1, every GNSS measurement dropped at 30-45 s by RunOptions::outage_*, as `imgiv run
// --gnss-outage` does), through the dataset runner:
//  * every outage keyframe whose test window holds no GNSS row (IntegrityReport::num_satellites
//    0) has a finite bound, at least its true horizontal error, and its modes are exactly the
//    fault-free one, I, V and IV: no GNSS mode;
//  * the fault-free mode's bound is K √(σ_E² + σ_N²) (plus the pending step) with K from the
//    budget shared by those four modes alone, computed here from the paper's numbers:
//    c = (P_HMI / 2 / 4) / P(none), P(none) = (1 − P(I)) (1 − P(V)), K = Φ⁻¹(1 − c / 4). With
//    the GNSS modes silently kept (one satellite's prior, six modes monitored) K is 1.2 % larger
//    (5.879 against 5.810), which the 1e-4 tolerance tells apart;
//  * the keyframes whose test window still holds the GNSS rows from before the outage keep
//    their protection levels withheld ("few satellites");
//  * the paper variant, asked for alongside, gives no bound there and says why: without the
//    GNSS sub-problem its covariance (29) holds the newest position only against the window's
//    other states (a bound of centimetres under metres of error, were it taken).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>

#include "imgiv/app/dataset_runner.h"
#include "../estimator/sim_dataset.h"

namespace imgiv::app {
namespace {

// The fault-free mode's K_h with the budget shared by the modes none, I, V, IV (P_HMI,H half of
// P_HMI, split equally; half of each mode's horizontal conditional budget per axis).
double faultFreeKWithoutGnss(const integrity::RiskConfig& risk) {
  const double prior_none = (1.0 - risk.p_imu) * (1.0 - risk.p_vision);
  const double c_h = risk.p_hmi * risk.horizontal_fraction / 4.0 / prior_none;
  return boost::math::quantile(boost::math::complement(boost::math::normal(), c_h / 4.0));
}

struct OutageKeyframe {
  estimator::EpochResult r;
  double hpe = 0.0;
};

TEST(IntegrityOutage, OutageKeyframesAreBoundedByTheImuAndVisionModesAlone) {
  const std::string data = estimator::testing::simulatedDataset(55.0, true, "none", "_integrity_outage");
  RunOptions ro;
  ro.estimator.time_budget_s = 1e3;  // accuracy, not speed: a sanitizer build is ~10x slower
  ro.dataset = data;
  ro.estimator.integrity.enabled = true;
  ro.estimator.integrity.paper_peb_alongside = true;
  ro.outage_start_s = 30.0;
  ro.outage_end_s = 45.0;
  std::vector<OutageKeyframe> without_gnss;
  int with_gnss_rows = 0, withheld = 0;
  ro.on_epoch = [&](const estimator::EpochResult& r, const Eigen::Vector3d* truth) {
    if (!r.keyframe || r.satellites != 0 || !r.integrity.evaluated || !truth) return;
    if (r.integrity.num_satellites == 0) {
      without_gnss.push_back({r, (r.position_enu - *truth).head<2>().norm()});
      return;
    }
    ++with_gnss_rows;
    withheld += !std::isfinite(r.integrity.hpeb) && !r.integrity.available;
  };
  const RunSummary s = runDataset(ro);
  EXPECT_EQ(s.failed, 0);
  // 15 s at about two keyframes a second, less the first few whose test window has GNSS rows.
  ASSERT_GT(without_gnss.size(), 20u);
  EXPECT_GT(with_gnss_rows, 0);
  EXPECT_EQ(withheld, with_gnss_rows);
  const double k_expected = faultFreeKWithoutGnss(ro.estimator.integrity.perEpochRisk());
  const std::set<std::string> expected_modes{"none", "I", "V", "IV"};
  double worst_ratio = 0.0, max_hpe = 0.0, min_hpeb = INFINITY;
  for (const OutageKeyframe& o : without_gnss) {
    const estimator::IntegrityReport& ir = o.r.integrity;
    ASSERT_TRUE(std::isfinite(ir.hpeb)) << o.r.t_s;
    EXPECT_GE(ir.hpeb, o.hpe) << "misleading at " << o.r.t_s;
    std::set<std::string> modes;
    for (const auto& m : ir.modes) modes.insert(m.mode);
    EXPECT_EQ(modes, expected_modes) << o.r.t_s;
    EXPECT_NE(o.r.reason.find("few satellites (0)"), std::string::npos) << o.r.reason;
    EXPECT_FALSE(ir.paper_evaluated) << o.r.t_s;
    // (A note of an unconverged solve takes the reason's place.)
    if (ir.reason.rfind("solve not converged", 0) != 0) {
      EXPECT_NE(ir.reason.find("paper variant: no bound without the GNSS sub-problem"), std::string::npos) << ir.reason;
    }
    for (const auto& m : ir.modes) {
      if (m.mode != "none") continue;
      const double xi_h = std::hypot(std::sqrt(o.r.covariance_enu(0, 0)), std::sqrt(o.r.covariance_enu(1, 1)));
      EXPECT_NEAR((m.hpeb - ir.pending_step_h_m) / xi_h, k_expected, 1e-4 * k_expected) << o.r.t_s;
    }
    worst_ratio = std::max(worst_ratio, o.hpe / ir.hpeb);
    max_hpe = std::max(max_hpe, o.hpe);
    min_hpeb = std::min(min_hpeb, ir.hpeb);
  }
  std::cout << without_gnss.size() << " keyframes without GNSS rows, " << with_gnss_rows
            << " with the rows from before the outage (withheld); max HPE " << max_hpe << " m, min HPEB " << min_hpeb
            << " m, max HPE / HPEB " << worst_ratio << ", K " << k_expected << "\n";
  std::filesystem::remove_all(data);
}

}  // namespace
}  // namespace imgiv::app
