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

std::array<double, 8> faultModePriors(const RiskConfig& c) {
  const double pg = c.num_satellites * c.p_satellite;
  for (double p : {pg, c.p_imu, c.p_vision})
    if (!(p >= 0.0 && p <= 1.0))
      throw std::invalid_argument("faultModePriors: a sensor prior (N_sat·P(G), P(I), P(V)) is outside [0, 1]");
  std::array<double, 8> priors{};
  for (const FaultMode& m : allFaultModes())  // eq. (18), independent faults
    priors[m.faulty] = (m.gnss() ? pg : 1.0 - pg) * (m.imu() ? c.p_imu : 1.0 - c.p_imu) *
                       (m.vision() ? c.p_vision : 1.0 - c.p_vision);
  return priors;
}

RiskAllocation allocateRisk(const RiskConfig& c) {
  if (!(c.p_hmi > 0.0 && c.p_hmi < 1.0)) throw std::invalid_argument("allocateRisk: P_HMI must be in (0, 1)");
  if (!(c.horizontal_fraction > 0.0 && c.horizontal_fraction < 1.0))
    throw std::invalid_argument("allocateRisk: horizontal_fraction must be in (0, 1)");
  if (!(c.unallocated_budget >= 0.0 && c.unallocated_budget < c.p_hmi))
    throw std::invalid_argument("allocateRisk: unallocated_budget must be in [0, P_HMI)");
  const auto priors = faultModePriors(c);
  RiskAllocation out;
  for (const FaultMode& m : allFaultModes()) {
    out.modes[m.faulty].mode = m;
    out.modes[m.faulty].prior = priors[m.faulty];
    out.modes[m.faulty].allocated = true;
  }
  // Leave modes unmonitored, smallest prior first, while their total stays within the
  // unallocated budget (eqs. 17–20: a mode whose P(HMI, F_i) ≤ P(F_i) is negligible).
  std::array<int, 8> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return priors[a] < priors[b]; });
  for (int i : order) {
    if (out.unallocated_prior + priors[i] > c.unallocated_budget) break;
    out.unallocated_prior += priors[i];
    out.modes[i].allocated = false;
  }
  const int n = out.allocatedCount();
  if (n == 0) return out;
  const double shared = c.subtract_unallocated ? c.p_hmi - c.unallocated_budget : c.p_hmi;
  const double per_mode_h = c.horizontal_fraction * shared / n;
  const double per_mode_v = (1.0 - c.horizontal_fraction) * shared / n;
  for (auto& m : out.modes) {
    if (!m.allocated) continue;
    m.p_hmi_h = per_mode_h;
    m.p_hmi_v = per_mode_v;
    m.p_hmi_given_h = std::min(1.0, per_mode_h / m.prior);
    m.p_hmi_given_v = std::min(1.0, per_mode_v / m.prior);
    m.k_md_h = bilateralNormalQuantile(m.p_hmi_given_h);
    m.k_md_v = bilateralNormalQuantile(m.p_hmi_given_v);
  }
  return out;
}

}  // namespace imgiv::integrity
