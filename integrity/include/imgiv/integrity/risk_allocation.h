#pragma once
// Fault modes and integrity-risk allocation, paper eqs. (14)–(20); docs/architecture.md,
// "Integrity". All probabilities are per epoch (see perEpochFromPerHour()).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace imgiv::integrity {

/// A per-hour probability converted to per epoch, for epochs_per_hour independent epochs
/// (not the measurement rate: epochs decorrelated by the smoother's window count once):
/// p_epoch = 1 − (1 − p_hour)^(1 / epochs_per_hour)  (≈ p_hour / epochs_per_hour).
double perEpochFromPerHour(double p_hour, double epochs_per_hour);

/// One of the eight modes of eq. (14): which of GNSS (G), IMU (I), vision (V) is faulty.
struct FaultMode {
  static constexpr std::uint8_t kGnss = 1, kImu = 2, kVision = 4;
  std::uint8_t faulty = 0;  // bit set of kGnss | kImu | kVision
  bool gnss() const { return (faulty & kGnss) != 0; }
  bool imu() const { return (faulty & kImu) != 0; }
  bool vision() const { return (faulty & kVision) != 0; }
  /// "none", "G", "I", "V", "GI", "GV", "IV", "GIV".
  std::string name() const;
  bool operator==(const FaultMode&) const = default;
};

/// The eight modes, index = bit set.
std::array<FaultMode, 8> allFaultModes();

struct RiskConfig {
  /// Total integrity risk P_HMI per epoch (the paper: 1e-7/h, converted).
  double p_hmi = 1e-7;
  /// Share of P_HMI given to the horizontal domain (the paper: 0.5); the rest is vertical.
  double horizontal_fraction = 0.5;
  /// Prior of a fault of one satellite, P(G); a GNSS-fault mode has N_sat·P(G).
  double p_satellite = 1e-5;
  int num_satellites = 1;
  double p_imu = 1e-3;     // P(I)
  double p_vision = 1e-4;  // P(V)
  /// Budget for the modes that are not monitored: modes are left unallocated, smallest prior
  /// first, while the sum of their priors stays ≤ this (so their risk is bounded by it).
  double unallocated_budget = 5e-9;
  /// true: the monitored modes share (P_HMI − unallocated_budget) so that the total,
  /// unmonitored modes included, is ≤ P_HMI; false: they share P_HMI itself, as the paper.
  bool subtract_unallocated = true;

  /// The paper's numbers taken literally (values per hour used as per epoch, one satellite
  /// prior, P_HMI shared without subtracting the unallocated budget).
  static RiskConfig paper();
  /// The same numbers read as per-hour rates, converted to per epoch for epochs_per_hour
  /// independent epochs (perEpochFromPerHour): P_HMI and the unallocated budget always, the
  /// priors P(G), P(I), P(V) when convert_priors (fault rates rather than per-epoch
  /// probabilities). P_MD is conditional on a fault and P_FA is the caller's, neither is here.
  RiskConfig perEpochFromPerHour(double epochs_per_hour, bool convert_priors) const;
};

struct ModeAllocation {
  FaultMode mode;
  double prior = 0.0;          // P(F_i), eq. (18)
  bool allocated = false;
  double p_hmi_h = 0.0;        // P_HMI,H,i (0 when not allocated)
  double p_hmi_v = 0.0;
  double p_hmi_given_h = 0.0;  // P(HMI | F_i) = P_HMI,H,i / P(F_i), capped at 1
  double p_hmi_given_v = 0.0;
  double k_md_h = 0.0;         // bilateral normal quantile of p_hmi_given_h, eq. (30)
  double k_md_v = 0.0;
};

struct RiskAllocation {
  std::array<ModeAllocation, 8> modes;  // index = FaultMode::faulty
  double unallocated_prior = 0.0;       // Σ P(F_i) of the modes not allocated
  int allocatedCount() const;
  std::vector<ModeAllocation> allocated() const;
};

/// Priors of the eight modes with independent faults (18): Π over G, I, V of P or 1 − P,
/// with P(G-mode) = N_sat·P(G).
std::array<double, 8> faultModePriors(const RiskConfig& config);

/// Eqs. (15)–(20): which modes need risk, and each allocated mode's equal share of the
/// horizontal (and vertical) budget and its K_md.
RiskAllocation allocateRisk(const RiskConfig& config);

}  // namespace imgiv::integrity
