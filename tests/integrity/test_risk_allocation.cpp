// Risk allocation (eqs. 14–20) against the paper's numbers and closed forms.
#include <cmath>

#include <gtest/gtest.h>

#include "imgiv/integrity/risk_allocation.h"
#include "imgiv/core/chi_square.h"

using namespace imgiv;
using namespace imgiv::integrity;

namespace {
constexpr int G = FaultMode::kGnss, I = FaultMode::kImu, V = FaultMode::kVision;
}

TEST(RiskAllocation, PaperPriors) {
  const auto p = faultModePriors(RiskConfig::paper());
  // Eq. (19): P(Ḡ Ī V̄) = (1 − 1e-5)(1 − 1e-3)(1 − 1e-4) = 0.9989.
  EXPECT_NEAR(p[0], 0.9989, 5e-5);
  EXPECT_DOUBLE_EQ(p[0], (1 - 1e-5) * (1 - 1e-3) * (1 - 1e-4));
  // Eq. (20)'s 0.999·1e-9 is P(G)·P(Ī)·P(V) = 1e-5 · 0.999 · 1e-4 (the paper's label reads
  // G Ī V̄, whose prior is 1e-5 · 0.999 · 0.9999 ≈ 1e-5; the number is that of G Ī V).
  EXPECT_NEAR(p[G | V], 0.999e-9, 1e-15);
  EXPECT_NEAR(p[G], 1e-5 * 0.999 * 0.9999, 1e-15);
  double sum = 0;
  for (double x : p) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TEST(RiskAllocation, PaperAllocatesSixModes) {
  const RiskAllocation a = allocateRisk(RiskConfig::paper());
  // Section III.B: none, V, G, I, IV, GI are allocated; GV (eq. 20) and GIV are not.
  EXPECT_EQ(a.allocatedCount(), 6);
  for (int m : {0, V, G, I, I | V, G | I}) EXPECT_TRUE(a.modes[m].allocated) << FaultMode{static_cast<std::uint8_t>(m)}.name();
  for (int m : {G | V, G | I | V}) EXPECT_FALSE(a.modes[m].allocated) << FaultMode{static_cast<std::uint8_t>(m)}.name();
  EXPECT_NEAR(a.unallocated_prior, 1e-5 * 0.999 * 1e-4 + 1e-12, 1e-18);
  // The horizontal half shared equally by six modes, as the paper.
  for (const auto& m : a.allocated()) {
    EXPECT_DOUBLE_EQ(m.p_hmi_h, 0.5 * 1e-7 / 6);
    const double cond = std::min(1.0, m.p_hmi_h / m.prior);
    EXPECT_DOUBLE_EQ(m.p_hmi_given_h, cond);
    EXPECT_DOUBLE_EQ(m.k_md_h, bilateralNormalQuantile(cond));
  }
  // Fault-free mode: P(HMI | F0) = (1e-7 / 12) / 0.9989 → K ≈ 5.76.
  EXPECT_NEAR(a.modes[0].k_md_h, bilateralNormalQuantile(1e-7 / 12 / ((1 - 1e-5) * (1 - 1e-3) * (1 - 1e-4))), 1e-9);
  EXPECT_NEAR(a.modes[0].k_md_h, 5.76, 0.01);
  // GI: prior ≈ 1e-8 > its budget 8.3e-9 … P(HMI | GI) ≈ 0.83, a small K_md.
  EXPECT_GT(a.modes[G | I].p_hmi_given_h, 0.8);
}

TEST(RiskAllocation, SatelliteCountAndSubtractedBudget) {
  RiskConfig c;
  c.p_hmi = 1e-6;
  c.num_satellites = 10;
  c.unallocated_budget = 5e-9;
  const auto p = faultModePriors(c);
  EXPECT_NEAR(p[G], 10 * 1e-5 * (1 - 1e-3) * (1 - 1e-4), 1e-18);
  const RiskAllocation a = allocateRisk(c);
  // Sorted priors: GIV 1e-11, GV ≈ 1e-8 (with N_sat = 10), … : GIV + GV > 5e-9, so only GIV is left out.
  EXPECT_FALSE(a.modes[G | I | V].allocated);
  EXPECT_TRUE(a.modes[G | V].allocated);
  EXPECT_EQ(a.allocatedCount(), 7);
  // Allocated shares plus the unmonitored priors stay within P_HMI.
  double total = a.unallocated_prior;
  for (const auto& m : a.allocated()) total += m.p_hmi_h + m.p_hmi_v;
  EXPECT_LE(total, c.p_hmi * (1 + 1e-12));
  EXPECT_DOUBLE_EQ(a.modes[0].p_hmi_h, 0.5 * (1e-6 - 5e-9) / 7);
}

TEST(RiskAllocation, PerHourConversion) {
  const RiskConfig h = RiskConfig::paper();
  const RiskConfig e = h.perEpochFromPerHour(3600.0, false);
  EXPECT_NEAR(e.p_hmi, 1e-7 / 3600.0, 1e-7 * 1e-7 / 3600.0);
  EXPECT_NEAR(e.unallocated_budget, 5e-9 / 3600.0, 1e-7 * 5e-9 / 3600.0);
  EXPECT_EQ(e.p_imu, h.p_imu);
  const RiskConfig ep = h.perEpochFromPerHour(3600.0, true);
  EXPECT_NEAR(ep.p_imu, -std::expm1(std::log1p(-1e-3) / 3600.0), 1e-18);
  EXPECT_NEAR(ep.p_imu, 1e-3 / 3600.0, 1e-3 * 1e-3 / 3600.0);
  // A per-epoch P_HMI of 2.8e-11 with the priors kept: the fault-free mode's K_md grows.
  EXPECT_GT(allocateRisk(e).modes[0].k_md_h, allocateRisk(h).modes[0].k_md_h);
}

TEST(RiskAllocation, PerHourToPerEpoch) {
  // 1 − (1 − p)^(1/N): in long double for large p, by its binomial series for small p.
  for (double n : {1.0, 3600.0, 36000.0}) {
    for (double p : {0.01, 0.5}) {
      const long double exact = 1.0L - std::pow(1.0L - static_cast<long double>(p), 1.0L / n);
      EXPECT_NEAR(perEpochFromPerHour(p, n), static_cast<double>(exact), 1e-12 * static_cast<double>(exact));
    }
    const double p = 1e-7, a = 1.0 / n;
    const double series = a * p + a * (1 - a) / 2 * p * p + a * (1 - a) * (2 - a) / 6 * p * p * p;
    EXPECT_NEAR(perEpochFromPerHour(p, n), series, 1e-14 * series);
  }
  // ≈ p/N for small p (relative difference p (N − 1) / (2N)).
  EXPECT_NEAR(perEpochFromPerHour(1e-7, 3600.0), 1e-7 / 3600.0, 1e-7 * 1e-7 / 3600.0);
  EXPECT_THROW(perEpochFromPerHour(1e-7, 0.5), std::invalid_argument);
}
