#include "imgiv/integrity/risk_allocation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "imgiv/core/chi_square.h"

namespace imgiv::integrity {

double perEpochFromPerHour(double p_hour, double epochs_per_hour) {
  if (!(p_hour >= 0.0 && p_hour < 1.0))
    throw std::invalid_argument("perEpochFromPerHour: probability must be in [0, 1)");
  if (!(epochs_per_hour >= 1.0))
    throw std::invalid_argument("perEpochFromPerHour: epochs_per_hour must be ≥ 1");
  return -std::expm1(std::log1p(-p_hour) / epochs_per_hour);
}

std::string FaultMode::name() const {
  if (faulty == 0) return "none";
  std::string s;
  if (gnss()) s += 'G';
  if (pair()) s += 'G';
  if (imu()) s += 'I';
  if (vision()) s += 'V';
  return s;
}

std::array<FaultMode, 8> allFaultModes() {
  std::array<FaultMode, 8> modes;
  for (std::uint8_t i = 0; i < 8; ++i) modes[i].faulty = i;
  return modes;
}

RiskConfig RiskConfig::paper() {
  RiskConfig c;
  c.p_hmi = 1e-7;
  c.horizontal_fraction = 0.5;
  c.p_satellite = 1e-5;
  c.num_satellites = 1;
  c.p_imu = 1e-3;
  c.p_vision = 1e-4;
  c.unallocated_budget = 5e-9;
  c.subtract_unallocated = false;
  c.p_md_limit = 1.0;
  c.unmonitored_threshold = 0.8;
  return c;
}

RiskConfig RiskConfig::perEpochFromPerHour(double epochs_per_hour, bool convert_priors) const {
  RiskConfig c = *this;
  c.p_hmi = integrity::perEpochFromPerHour(p_hmi, epochs_per_hour);
  c.unallocated_budget = integrity::perEpochFromPerHour(unallocated_budget, epochs_per_hour);
  if (convert_priors) {
    c.p_satellite = integrity::perEpochFromPerHour(p_satellite, epochs_per_hour);
    c.p_imu = integrity::perEpochFromPerHour(p_imu, epochs_per_hour);
    c.p_vision = integrity::perEpochFromPerHour(p_vision, epochs_per_hour);
  }
  return c;
}

int RiskAllocation::allocatedCount() const {
  return static_cast<int>(std::count_if(modes.begin(), modes.end(), [](const ModeAllocation& m) { return m.allocated; }));
}

std::vector<ModeAllocation> RiskAllocation::allocated() const {
  std::vector<ModeAllocation> out;
  for (const auto& m : modes)
    if (m.allocated) out.push_back(m);
  return out;
}

namespace {
void checkSensorPriors(const RiskConfig& c) {
  for (double p : {c.p_satellite, c.p_imu, c.p_vision})
    if (!(p >= 0.0 && p <= 1.0))
      throw std::invalid_argument("faultModePriors: a sensor prior (P(G), P(I), P(V)) is outside [0, 1]");
  if (c.num_satellites < 0) throw std::invalid_argument("faultModePriors: num_satellites must be ≥ 0");
}
}  // namespace

std::array<double, 8> faultModePriors(const RiskConfig& c) {
  checkSensorPriors(c);
  const double n = c.num_satellites, p = c.p_satellite;
  // (1 − p)^N and N p (1 − p)^(N − 1), through log1p for small p.
  const double none_g = n == 0 ? 1.0 : std::exp(n * std::log1p(-p));
  const double one_g = n == 0 ? 0.0 : (p == 1.0 ? (n == 1 ? 1.0 : 0.0) : n * p * std::exp((n - 1) * std::log1p(-p)));
  std::array<double, 8> priors{};
  for (const FaultMode& m : allFaultModes())  // eq. (18), independent faults
    priors[m.faulty] = (m.gnss() ? one_g : none_g) * (m.imu() ? c.p_imu : 1.0 - c.p_imu) *
                       (m.vision() ? c.p_vision : 1.0 - c.p_vision);
  return priors;
}

namespace {
// P(k0 or more of N satellites faulty) = Σ_{k ≥ k0} C(N, k) p^k (1 − p)^(N − k), term by term
// (1 − P(0) − … would cancel).
double atLeastSatellites(const RiskConfig& c, int k0) {
  checkSensorPriors(c);
  const int n = c.num_satellites;
  const double p = c.p_satellite;
  if (n < k0 || p == 0.0) return 0.0;
  if (p == 1.0) return 1.0;
  double log_choose = 0.0;  // log C(n, k)
  for (int k = 1; k < k0; ++k) log_choose += std::log(static_cast<double>(n - k + 1) / k);
  double sum = 0.0;
  for (int k = k0; k <= n; ++k) {
    if (k > 0) log_choose += std::log(static_cast<double>(n - k + 1) / k);
    const double term = std::exp(log_choose + k * std::log(p) + (n - k) * std::log1p(-p));
    sum += term;
    if (term < 1e-18 * sum) break;
  }
  return std::min(1.0, sum);
}
}  // namespace

double multiSatellitePrior(const RiskConfig& c) { return atLeastSatellites(c, 2); }

namespace {
// C(N, 2) p² (1 − p)^(N − 2).
double exactlyTwoSatellites(const RiskConfig& c) {
  checkSensorPriors(c);
  const double n = c.num_satellites, p = c.p_satellite;
  if (n < 2 || p == 0.0) return 0.0;
  return p == 1.0 ? (n == 2 ? 1.0 : 0.0) : 0.5 * n * (n - 1) * p * p * std::exp((n - 2) * std::log1p(-p));
}
}  // namespace

double pairPrior(const RiskConfig& c) { return exactlyTwoSatellites(c) * (1.0 - c.p_imu) * (1.0 - c.p_vision); }

namespace {
// A monitored mode's numbers from its shares of P_HMI (risk_allocation.h: what they guarantee).
void fillShare(ModeAllocation& m, double per_mode_h, double per_mode_v, double p_md_limit) {
  m.p_hmi_h = per_mode_h;
  m.p_hmi_v = per_mode_v;
  m.p_hmi_given_h = m.prior > 0.0 ? std::min(1.0, per_mode_h / m.prior) : 1.0;
  m.p_hmi_given_v = m.prior > 0.0 ? std::min(1.0, per_mode_v / m.prior) : 1.0;
  m.p_md_h = std::min(m.p_hmi_given_h, p_md_limit);
  m.p_md_v = std::min(m.p_hmi_given_v, p_md_limit);
  m.k_md_h = bilateralNormalQuantile(m.p_hmi_given_h / 2.0);  // half per horizontal axis
  m.k_md_v = bilateralNormalQuantile(m.p_hmi_given_v);
}

// ARAIM's MHSS rule for the pairs: monitored when P(≥ 2 satellites) > P_THRES.
void decidePairs(const RiskConfig& c, RiskAllocation& out) {
  out.pairs = ModeAllocation{};
  out.pairs.mode.faulty = FaultMode::kGnss | FaultMode::kSecondSatellite;
  out.pair_threshold = c.unmonitored_threshold * c.p_hmi;
  out.pair_count = c.num_satellites < 2 ? 0 : static_cast<long>(c.num_satellites) * (c.num_satellites - 1) / 2;
  out.multi_satellite_prior = multiSatellitePrior(c);
  if (!(out.multi_satellite_prior > out.pair_threshold)) return;
  out.pairs.allocated = true;
  out.pairs.prior = pairPrior(c);
  // Left unmonitored: three or more satellites, and two with an IMU or vision fault.
  const double two = exactlyTwoSatellites(c);
  out.multi_satellite_prior = atLeastSatellites(c, 3) + two * (1.0 - (1.0 - c.p_imu) * (1.0 - c.p_vision));
}
}  // namespace

RiskAllocation allocateRisk(const RiskConfig& c) {
  if (!(c.p_hmi > 0.0 && c.p_hmi < 1.0)) throw std::invalid_argument("allocateRisk: P_HMI must be in (0, 1)");
  if (!(c.horizontal_fraction > 0.0 && c.horizontal_fraction < 1.0))
    throw std::invalid_argument("allocateRisk: horizontal_fraction must be in (0, 1)");
  if (!(c.unallocated_budget >= 0.0 && c.unallocated_budget < c.p_hmi))
    throw std::invalid_argument("allocateRisk: unallocated_budget must be in [0, P_HMI)");
  if (!(c.p_md_limit > 0.0 && c.p_md_limit <= 1.0)) throw std::invalid_argument("allocateRisk: p_md_limit must be in (0, 1]");
  if (!(c.unmonitored_threshold >= 0.0 && c.unmonitored_threshold < 1.0))
    throw std::invalid_argument("allocateRisk: unmonitored_threshold must be in [0, 1)");
  const auto priors = faultModePriors(c);
  RiskAllocation out;
  out.p_hmi = c.p_hmi;
  out.num_satellites = c.num_satellites;
  for (const FaultMode& m : allFaultModes()) {
    out.modes[m.faulty].mode = m;
    out.modes[m.faulty].prior = priors[m.faulty];
    out.modes[m.faulty].allocated = true;
  }
  // Two or more satellites at once: the pairs monitored or not (decidePairs); what is left
  // unmonitored is spent first.
  decidePairs(c, out);
  out.unallocated_prior = out.multi_satellite_prior;
  // Leave modes unmonitored, smallest prior first, while their total stays within the
  // unallocated budget (eqs. 17–20: a mode whose P(HMI, F_i) ≤ P(F_i) is negligible).
  std::array<int, 8> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return priors[a] < priors[b]; });
  // A mode of prior 0 (no vision row: P(V) = 0; no satellite) cannot occur and takes no share,
  // even when the unmonitored multi-satellite prior alone exceeds the unallocated budget.
  for (int i : order)
    if (priors[i] == 0.0) out.modes[i].allocated = false;
  for (int i : order) {
    if (priors[i] == 0.0) continue;
    if (out.unallocated_prior + priors[i] > c.unallocated_budget) break;
    out.unallocated_prior += priors[i];
    out.modes[i].allocated = false;
  }
  const double spent = c.subtract_unallocated ? std::max(c.unallocated_budget, out.unallocated_prior) : out.unallocated_prior;
  const double shared = c.p_hmi - spent;
  if (!(shared > 0.0))
    throw std::invalid_argument("allocateRisk: the unmonitored modes' priors (two or more satellites: " +
                                std::to_string(out.multi_satellite_prior) + ") leave nothing of P_HMI " +
                                std::to_string(c.p_hmi));
  const int n = out.allocatedCount() + (out.pairs.allocated ? 1 : 0);
  if (n == 0) return out;
  const double per_mode_h = c.horizontal_fraction * shared / n;
  const double per_mode_v = (1.0 - c.horizontal_fraction) * shared / n;
  for (auto& m : out.modes)
    if (m.allocated) fillShare(m, per_mode_h, per_mode_v, c.p_md_limit);
  if (out.pairs.allocated) fillShare(out.pairs, per_mode_h, per_mode_v, c.p_md_limit);
  return out;
}

namespace {
BudgetLine budgetLine(const ModeAllocation& m) {
  BudgetLine l;
  l.mode = m.mode.name();
  l.prior = m.prior;
  l.monitored = m.allocated;
  if (!m.allocated) {
    l.risk = m.prior;
    return l;
  }
  l.risk = m.p_hmi_h + m.p_hmi_v;
  l.p_hmi_given_h = m.p_hmi_given_h;
  l.p_hmi_given_v = m.p_hmi_given_v;
  l.p_md_h = m.p_md_h;
  l.p_md_v = m.p_md_v;
  l.k_h = m.k_md_h;
  l.k_v = m.k_md_v;
  return l;
}
}  // namespace

RiskBudget riskBudget(const RiskAllocation& a) {
  RiskBudget b;
  b.p_hmi = a.p_hmi;
  b.p_thres = a.pair_threshold;
  b.pairs_monitored = a.pairs.allocated;
  b.pair_count = a.pair_count;
  for (const ModeAllocation& m : a.modes) {
    b.lines.push_back(budgetLine(m));
    if (!m.allocated) b.lines.back().note = m.prior == 0.0 ? "prior 0: the sensor has no rows" : "prior within the unallocated budget";
  }
  const std::string pairs = std::to_string(a.pair_count) + " pairs";
  if (a.pairs.allocated) {
    b.lines.push_back(budgetLine(a.pairs));
    b.lines.back().note = pairs + " monitored: P(≥ 2 satellites) > P_THRES";
    BudgetLine rest;
    rest.mode = "GG+";
    rest.prior = rest.risk = a.multi_satellite_prior;
    rest.note = "three or more satellites, or two with an IMU or vision fault: not monitored";
    b.lines.push_back(rest);
    b.pair_prior = a.pairs.prior;
  } else {
    BudgetLine gg;
    gg.mode = "GG";
    gg.prior = gg.risk = a.multi_satellite_prior;
    gg.note = "two or more satellites (" + pairs + "): P(≥ 2 satellites) ≤ P_THRES, not monitored";
    b.lines.push_back(gg);
    b.pair_prior = a.multi_satellite_prior;
  }
  for (const BudgetLine& l : b.lines) {
    b.total += l.risk;
    if (!l.monitored) b.unmonitored_total += l.risk;
  }
  return b;
}

}  // namespace imgiv::integrity
