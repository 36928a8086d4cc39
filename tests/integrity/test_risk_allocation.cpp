// Risk allocation (eqs. 14–20) against the paper's numbers and closed forms, and the budget's
// total against a sum computed here.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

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
  const double unmonitored = 1e-5 * 0.999 * 1e-4 + 1e-12;
  EXPECT_NEAR(a.unallocated_prior, unmonitored, 1e-18);
  EXPECT_EQ(a.multi_satellite_prior, 0.0);  // one satellite
  // The horizontal half of P_HMI less the unmonitored priors, shared equally by six modes.
  for (const auto& m : a.allocated()) {
    EXPECT_NEAR(m.p_hmi_h, 0.5 * (1e-7 - unmonitored) / 6, 1e-22);
    const double cond = std::min(1.0, m.p_hmi_h / m.prior);
    EXPECT_DOUBLE_EQ(m.p_hmi_given_h, cond);
    EXPECT_DOUBLE_EQ(m.p_md_h, cond);
    // Half of the conditional budget per horizontal axis: P(|z| > K) = c / 2.
    EXPECT_NEAR(std::erfc(m.k_md_h / std::sqrt(2.0)), cond / 2, 1e-9 * cond);
    EXPECT_NEAR(std::erfc(m.k_md_v / std::sqrt(2.0)), m.p_hmi_given_v, 1e-9 * m.p_hmi_given_v);
  }
  // Fault-free mode: P(HMI | F0) = (1e-7 / 12) / 0.9989, half per axis → K ≈ 5.88.
  EXPECT_NEAR(a.modes[0].k_md_h, 5.88, 0.01);
  // GI: prior ≈ 1e-8 > its budget 8.3e-9 … P(HMI | GI) ≈ 0.83, a small K_md.
  EXPECT_GT(a.modes[G | I].p_hmi_given_h, 0.8);
}

TEST(RiskAllocation, SatelliteCountAndSubtractedBudget) {
  RiskConfig c;
  c.p_hmi = 1e-6;
  c.num_satellites = 10;
  c.unallocated_budget = 5e-9;
  const auto p = faultModePriors(c);
  // Exactly one of ten satellites: 10 p (1 − p)^9.
  EXPECT_NEAR(p[G], 10 * 1e-5 * std::pow(1 - 1e-5, 9) * (1 - 1e-3) * (1 - 1e-4), 1e-18);
  EXPECT_NEAR(p[0], std::pow(1 - 1e-5, 10) * (1 - 1e-3) * (1 - 1e-4), 1e-15);
  // Two or more: C(10, 2) p² to first order (4.5e-9), within the 5e-9 budget on its own.
  const double gg = 1.0L - std::pow(1.0L - 1e-5L, 10) - 10 * 1e-5L * std::pow(1.0L - 1e-5L, 9);
  const RiskAllocation a = allocateRisk(c);
  EXPECT_NEAR(a.multi_satellite_prior, gg, 1e-9 * gg);  // gg cancels to ~1e-19
  EXPECT_NEAR(a.multi_satellite_prior, 45 * 1e-10, 45 * 1e-10 * 1e-4);
  // GG spent first; GIV (1e-11) still fits, GV ≈ 1e-8 does not.
  EXPECT_FALSE(a.modes[G | I | V].allocated);
  EXPECT_TRUE(a.modes[G | V].allocated);
  EXPECT_EQ(a.allocatedCount(), 7);
  // Allocated shares plus the unmonitored priors stay within P_HMI.
  double total = a.unallocated_prior;
  for (const auto& m : a.allocated()) total += m.p_hmi_h + m.p_hmi_v;
  EXPECT_LE(total, c.p_hmi * (1 + 1e-12));
  EXPECT_DOUBLE_EQ(a.modes[0].p_hmi_h, 0.5 * (1e-6 - 5e-9) / 7);
}

// No vision row (P(V) = 0) and 40 satellites: the pairs' prior C(40, 2) p² ≈ 7.8e-8 alone exceeds
// the 5e-9 unallocated budget, so no mode fits in it; the four vision modes, of prior 0, still
// take no share: P_HMI less the pairs' prior is shared by none, G, I and GI alone.
TEST(RiskAllocation, ModesOfPriorZeroTakeNoShare) {
  RiskConfig c = RiskConfig::paper();
  c.p_vision = 0.0;
  c.num_satellites = 40;
  const RiskAllocation a = allocateRisk(c);
  ASSERT_GT(a.multi_satellite_prior, c.unallocated_budget);
  for (int m : {V, G | V, I | V, G | I | V}) EXPECT_FALSE(a.modes[m].allocated) << m;
  for (int m : {0, G, I, G | I}) EXPECT_TRUE(a.modes[m].allocated) << m;
  EXPECT_EQ(a.allocatedCount(), 4);
  const double shared = c.p_hmi - a.multi_satellite_prior;
  EXPECT_NEAR(a.modes[0].p_hmi_h, 0.5 * shared / 4, 1e-12 * shared);
  const RiskBudget b = riskBudget(a);
  EXPECT_LE(b.total, c.p_hmi * (1 + 1e-12));
  EXPECT_NEAR(b.total, c.p_hmi, 1e-12 * c.p_hmi);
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

namespace {

// The priors computed here, independently of faultModePriors: the 3 × 2 × 2 sensor states
// (no satellite, exactly one, two or more; I; V) by enumeration in long double.
struct IndependentPriors {
  long double mode[8] = {};
  long double multi = 0;  // two or more satellites, any I, V
  long double pair = 0;   // exactly two, I and V fault-free (the pair mode)
  long double two = 0;    // exactly two, any I, V
};
IndependentPriors independentPriors(const RiskConfig& c) {
  IndependentPriors out;
  const long double p = c.p_satellite, n = c.num_satellites;
  const long double g0 = std::pow(1.0L - p, n), g1 = n * p * std::pow(1.0L - p, n - 1);
  for (int m = 0; m < 8; ++m)
    out.mode[m] = ((m & G) ? g1 : g0) * ((m & I) ? c.p_imu : 1.0L - c.p_imu) * ((m & V) ? c.p_vision : 1.0L - c.p_vision);
  // Σ_{k ≥ 2} C(n, k) p^k (1 − p)^(n − k) as a direct sum.
  long double choose = 1;
  for (int k = 0; k <= c.num_satellites; ++k) {
    if (k > 0) choose = choose * (n - k + 1) / k;
    if (k >= 2) out.multi += choose * std::pow(p, static_cast<long double>(k)) * std::pow(1.0L - p, n - k);
    if (k == 2) out.two = choose * p * p * std::pow(1.0L - p, n - 2);
  }
  out.pair = out.two * (1.0L - c.p_imu) * (1.0L - c.p_vision);
  return out;
}

// Σ monitored P_HMI,H,i + P_HMI,V,i + Σ unmonitored priors, the priors from independentPriors.
long double independentTotal(const RiskConfig& c, const RiskAllocation& a) {
  const IndependentPriors ip = independentPriors(c);
  // The pairs monitored: their share, and the rest of the multi-satellite prior unmonitored.
  long double total = a.pairs.allocated ? (ip.multi - ip.two) + (ip.two - ip.pair) + a.pairs.p_hmi_h + a.pairs.p_hmi_v : ip.multi;
  for (int m = 0; m < 8; ++m) total += a.modes[m].allocated ? a.modes[m].p_hmi_h + a.modes[m].p_hmi_v : ip.mode[m];
  return total;
}

}  // namespace

TEST(RiskBudget, PaperNumbersCloseForEverySatelliteCount) {
  for (int n = 1; n <= 40; ++n) {
    RiskConfig c = RiskConfig::paper();
    c.num_satellites = n;
    const RiskAllocation a = allocateRisk(c);
    const RiskBudget b = riskBudget(a);
    const long double total = independentTotal(c, a);
    EXPECT_LE(total, 1e-7L * (1 + 1e-12L)) << n << " satellites";
    EXPECT_NEAR(static_cast<double>(total), b.total, 1e-12 * b.total) << n;
    EXPECT_LE(b.total, b.p_hmi * (1 + 1e-12));
    ASSERT_EQ(b.lines.size(), 9u);
    EXPECT_EQ(b.lines.back().mode, "GG");
    EXPECT_FALSE(b.lines.back().monitored);
    // C(n, 2) P(G)² bounds the two-satellite prior from above and is close at these numbers.
    EXPECT_LE(b.lines.back().prior, 0.5 * n * (n - 1) * 1e-10 * (1 + 1e-12));
    // Each monitored mode's P_MD is within its conditional budget.
    for (const BudgetLine& l : b.lines)
      if (l.monitored) {
        EXPECT_LE(l.p_md_h, l.p_hmi_given_h);
        EXPECT_LE(l.p_md_v, l.p_hmi_given_v);
      }
  }
}

namespace {
// A random risk configuration: P_HMI log-uniform in [p_hmi_lo, 1e-2], the unallocated budget up
// to budget_max of it, the unmonitored threshold 0.8 or up to threshold_max.
RiskConfig randomRiskConfig(std::mt19937& rng, double p_hmi_lo, double budget_max, double threshold_max) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto logUniform = [&](double lo, double hi) { return std::pow(10.0, std::log10(lo) + u(rng) * (std::log10(hi) - std::log10(lo))); };
  RiskConfig c;
  c.p_hmi = logUniform(p_hmi_lo, 1e-2);
  c.horizontal_fraction = 0.05 + 0.9 * u(rng);
  c.p_satellite = logUniform(1e-9, 1e-3);
  c.num_satellites = 1 + static_cast<int>(u(rng) * 60);
  c.p_imu = logUniform(1e-7, 1e-1);
  c.p_vision = u(rng) < 0.2 ? 0.0 : logUniform(1e-7, 1e-1);
  c.unallocated_budget = u(rng) * budget_max * c.p_hmi;
  c.subtract_unallocated = u(rng) < 0.5;
  c.p_md_limit = u(rng) < 0.5 ? 1.0 : logUniform(1e-6, 1.0);
  c.unmonitored_threshold = u(rng) < 0.3 ? 0.8 : threshold_max * u(rng);
  return c;
}
}  // namespace

TEST(RiskBudget, RandomConfigurationsClose) {
  std::mt19937 rng(7);
  int checked = 0, refused = 0, pairs_monitored = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const RiskConfig c = randomRiskConfig(rng, 1e-10, 0.9, 0.99);
    const IndependentPriors ip = independentPriors(c);
    RiskAllocation a;
    try {
      a = allocateRisk(c);
    } catch (const std::invalid_argument&) {
      // Refused only when the unmonitored multi-satellite prior leaves nothing of P_HMI.
      const bool pairs = ip.multi > c.unmonitored_threshold * c.p_hmi;
      EXPECT_GE(pairs ? ip.multi - ip.pair : ip.multi, c.p_hmi * (1 - 1e-9L)) << trial;
      ++refused;
      continue;
    }
    ++checked;
    const long double total = independentTotal(c, a);
    EXPECT_LE(total, c.p_hmi * (1 + 1e-12L)) << trial;
    // ARAIM's rule: the pairs are monitored exactly when P(≥ 2) > P_THRES.
    const long double thres = static_cast<long double>(c.unmonitored_threshold) * c.p_hmi;
    if (std::fabs(ip.multi - thres) > 1e-9L * thres) {
      EXPECT_EQ(a.pairs.allocated, ip.multi > thres) << trial;
    }
    if (a.pairs.allocated) {
      ++pairs_monitored;
      EXPECT_NEAR(a.pairs.prior, static_cast<double>(ip.pair), 1e-9 * a.pairs.prior) << trial;
      const double rest = static_cast<double>((ip.multi - ip.two) + (ip.two - ip.pair));
      EXPECT_NEAR(a.multi_satellite_prior, rest, 1e-9 * rest + 1e-300) << trial;
    } else {
      EXPECT_NEAR(static_cast<double>(ip.multi), a.multi_satellite_prior, 1e-9 * a.multi_satellite_prior + 1e-300) << trial;
    }
    EXPECT_NEAR(riskBudget(a).total, static_cast<double>(total), 1e-9 * static_cast<double>(total)) << trial;
    for (const ModeAllocation& m : a.modes) {
      if (!m.allocated) continue;
      EXPECT_LE(m.p_md_h, std::min(m.p_hmi_given_h, c.p_md_limit)) << trial;
      EXPECT_LE(m.p_md_v, std::min(m.p_hmi_given_v, c.p_md_limit)) << trial;
      // The noise outside the horizontal box: ≤ 2 · P(|z| > K_h) = c_h.
      EXPECT_LE(2 * std::erfc(m.k_md_h / std::sqrt(2.0)), m.p_hmi_given_h * (1 + 1e-9)) << trial;
    }
  }
  EXPECT_GT(checked, 1500);
  EXPECT_GT(pairs_monitored, 100);
  std::cout << "[budget] " << checked << " configurations closed, " << refused << " refused, " << pairs_monitored
            << " with the pairs monitored\n";
}

// ARAIM's MHSS rule by hand at the paper's numbers: P(≥ 2 of N) against P_THRES = 0.8 · 1e-7.
// 39 satellites: C(39, 2) 1e-10 (1 − 1e-5)^37 + C(39, 3) 1e-15 … = 7.408e-8 ≤ 8e-8, the pairs stay
// unmonitored; 41: 8.2e-8 > 8e-8, the pairs are monitored and share P_HMI with the other modes.
TEST(RiskBudget, SatellitePairsDecidedByThePrior) {
  RiskConfig c = RiskConfig::paper();
  c.num_satellites = 39;
  const double p = 1e-5;
  const double two39 = 741 * p * p * std::pow(1 - p, 37), three39 = 9139 * p * p * p * std::pow(1 - p, 36);
  RiskAllocation a = allocateRisk(c);
  EXPECT_FALSE(a.pairs.allocated);
  EXPECT_NEAR(a.multi_satellite_prior, two39 + three39, 1e-6 * two39);
  EXPECT_NEAR(a.pair_threshold, 8e-8, 1e-20);
  RiskBudget b = riskBudget(a);
  EXPECT_FALSE(b.pairs_monitored);
  EXPECT_EQ(b.pair_count, 741);
  ASSERT_EQ(b.lines.size(), 9u);
  EXPECT_EQ(b.lines.back().mode, "GG");
  EXPECT_EQ(a.allocatedCount(), 8);  // GG alone passes the 5e-9 budget: every other mode is monitored
  EXPECT_NEAR(b.unmonitored_total, two39 + three39, 1e-6 * two39);

  c.num_satellites = 41;
  a = allocateRisk(c);
  ASSERT_TRUE(a.pairs.allocated);
  const double two41 = 820 * p * p * std::pow(1 - p, 39), three41 = 10660 * p * p * p * std::pow(1 - p, 38);
  const double pair = two41 * (1 - 1e-3) * (1 - 1e-4);
  EXPECT_NEAR(a.pairs.prior, pair, 1e-9 * pair);
  EXPECT_NEAR(a.multi_satellite_prior, three41 + two41 - pair, 1e-4 * (two41 - pair));
  // Unmonitored: the multi-satellite rest (≈ 1.0e-10) and GIV (41e-5 · 1e-3 · 1e-4 ≈ 4.1e-11); GV
  // (≈ 4.1e-8) passes the 5e-9 budget. The paper shares P_HMI less the unmonitored priors among
  // the seven other modes and the pairs.
  EXPECT_FALSE(a.modes[7].allocated);
  EXPECT_TRUE(a.modes[5].allocated);
  EXPECT_EQ(a.allocatedCount(), 7);
  const double share_h = 0.5 * (1e-7 - a.multi_satellite_prior - a.modes[7].prior) / 8;
  EXPECT_NEAR(a.pairs.p_hmi_h, share_h, 1e-12 * share_h);
  EXPECT_NEAR(a.pairs.p_hmi_given_h, share_h / pair, 1e-9 * share_h / pair);
  b = riskBudget(a);
  EXPECT_TRUE(b.pairs_monitored);
  ASSERT_EQ(b.lines.size(), 10u);
  EXPECT_EQ(b.lines[8].mode, "GG");
  EXPECT_TRUE(b.lines[8].monitored);
  EXPECT_EQ(b.lines[9].mode, "GG+");
  EXPECT_FALSE(b.lines[9].monitored);
  EXPECT_NEAR(b.total, 1e-7, 1e-7 * 1e-12);
  EXPECT_NEAR(b.unmonitored_total, a.multi_satellite_prior + a.modes[7].prior, 1e-12 * b.unmonitored_total);
}

// A smaller P_HMI (its unallocated budget scaled with it, as the sweeps and Monte Carlo runs set
// it) gives every mode monitored at both a smaller conditional risk: a smaller P(HMI | F) and
// P_MD, a larger K. Where the pairs are decided alike at both, it also monitors every mode the
// larger one does (a smaller budget leaves no more modes out). Where the pairs become monitored
// at the smaller one only, the multi-satellite prior no longer fills the budget and a mode of a
// small prior may be left out instead (counted in full as risk). The tests and exclusions read
// P_FA only, so on the same data the estimate is the same and, with the same modes, every mode's
// bound grows (the estimator's side: RiskNumbers in tests/app). Random configurations, the scale
// from 1e-6 to 0.1.
TEST(RiskAllocation, ASmallerPHmiGivesEachModeASmallerShareAndWithTheSamePairsNoFewerModes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0, switched = 0, common = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const RiskConfig c = randomRiskConfig(rng, 1e-8, 0.5, 0.9);
    RiskConfig small = c;
    const double s = std::pow(10.0, -6.0 + 5.0 * u(rng));  // 1e-6 … 0.1
    small.p_hmi = s * c.p_hmi;
    small.unallocated_budget = s * c.unallocated_budget;
    RiskAllocation a, b;
    try {
      a = allocateRisk(c);
      b = allocateRisk(small);
    } catch (const std::invalid_argument&) {
      continue;  // the unmonitored prior leaves nothing of one P_HMI (RandomConfigurationsClose)
    }
    ++compared;
    if (a.pairs.allocated) {
      EXPECT_TRUE(b.pairs.allocated) << trial;
    }
    const bool same_pairs = a.pairs.allocated == b.pairs.allocated;
    switched += !same_pairs;
    auto expectSmaller = [&](const ModeAllocation& m, const ModeAllocation& n, const char* what) {
      if (!m.allocated) return;
      if (same_pairs) {
        EXPECT_TRUE(n.allocated) << trial << " " << what;
      }
      if (!n.allocated) return;
      ++common;
      EXPECT_LE(n.p_hmi_given_h, m.p_hmi_given_h * (1 + 1e-12)) << trial << " " << what;
      EXPECT_LE(n.p_hmi_given_v, m.p_hmi_given_v * (1 + 1e-12)) << trial << " " << what;
      EXPECT_LE(n.p_md_h, m.p_md_h * (1 + 1e-12)) << trial << " " << what;
      EXPECT_LE(n.p_md_v, m.p_md_v * (1 + 1e-12)) << trial << " " << what;
      EXPECT_GE(n.k_md_h, m.k_md_h * (1 - 1e-12)) << trial << " " << what;
      EXPECT_GE(n.k_md_v, m.k_md_v * (1 - 1e-12)) << trial << " " << what;
    };
    for (std::size_t i = 0; i < a.modes.size(); ++i) expectSmaller(a.modes[i], b.modes[i], "mode");
    expectSmaller(a.pairs, b.pairs, "pairs");
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(common, 5000);
  std::cout << "[risk scale] " << compared << " configurations compared, " << switched
            << " with the pairs monitored at the smaller P_HMI only\n";
}
