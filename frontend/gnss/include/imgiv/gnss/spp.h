#pragma once
// Single point positioning from single-frequency pseudoranges with broadcast ephemerides,
// and RAIM fault detection and exclusion with slope-based protection levels.
//
// Measurement model (per satellite s of system k, RTKLIB's pntpos):
//   P - c TGD = |r_s(t_tx) - r| + sagnac + c dt_k - c dt_s + I_Klobuchar + T_Saastamoinen + e
// t_tx = t_rx - P/c - dt_s (satellite clock incl. relativity). One receiver clock per
// constellation (QZSS shares GPS's: QZSST is steered to GPST).
// Error model (document of the weights), variance of e in m^2:
//   sigma^2 = F_k^2 (a^2 + b^2 / sin(max(el, 5 deg)))       receiver noise + multipath (RTKLIB varerr)
//           + URA^2                                         broadcast orbit/clock (GLONASS: 5 m)
//           + 0.3^2                                         code bias
//           + (0.5 I)^2 (f_L1/f)^2                          Klobuchar residual
//           + (0.3 / (sin el + 0.1))^2                      Saastamoinen residual
// with a = b = 0.3 m, F = 1 (GLONASS 1.5).
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imgiv/gnss/navigation_data.h"
#include "imgiv/gnss/observation.h"
#include "imgiv/gnss/raim.h"

namespace imgiv::gnss {

struct SppOptions {
  std::set<GnssSystem> systems{GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo,
                               GnssSystem::kBeidou, GnssSystem::kQzss};
  double elevation_mask_rad = 15.0 * 3.14159265358979323846 / 180.0;
  double cn0_mask_dbhz = 0.0;           // 0: no mask
  bool ionosphere = true;               // Klobuchar (GPS coefficients)
  bool beidou_klobuchar = false;        // BeiDou satellites use BDS coefficients when present
  bool troposphere = true;              // Saastamoinen
  double sigma_a_m = 0.3;               // error model a, b (see above)
  double sigma_b_m = 0.3;
  double glonass_factor = 1.5;
  double max_gdop = 30.0;
  int max_iterations = 10;
  RaimOptions raim;
};

struct SatelliteResidual {
  SatelliteId sat;
  std::string code;
  double elevation_rad = 0;
  double azimuth_rad = 0;
  double cn0_dbhz = 0;
  double residual_m = 0;      // post-fit
  double sigma_m = 0;
  double normalized = 0;      // residual / sqrt(cov of residual)
  bool used = false;
  bool excluded = false;      // by RAIM
};

struct SppSolution {
  GnssTime time;               // receiver time tag of the epoch
  bool valid = false;          // a position passing the checks (and RAIM when enabled)
  std::string status;          // why not valid, or "ok"
  Eigen::Vector3d position_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_enu = Eigen::Matrix3d::Zero();  // m^2
  Eigen::Matrix3d covariance_ecef = Eigen::Matrix3d::Zero();
  bool velocity_valid = false;
  Eigen::Vector3d velocity_ecef = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0;
  std::map<GnssSystem, double> clock_bias_m;  // per constellation (QZSS under GPS)
  double gdop = 0, pdop = 0, hdop = 0, vdop = 0;
  int num_used = 0;
  std::vector<SatelliteId> excluded;
  bool integrity_available = false;  // redundancy >= 1 for the test and the protection levels
  int dof = 0;
  double test_statistic = 0;
  double threshold = 0;
  double hpl = std::numeric_limits<double>::infinity();
  double vpl = std::numeric_limits<double>::infinity();
  std::vector<SatelliteResidual> satellites;
};

class SppSolver {
 public:
  /// nav must outlive the solver (it is held by reference); the header gives the codes per system.
  SppSolver(const NavigationData& nav, const ObservationHeader& header, SppOptions options = {});

  /// Solves one epoch; the previous valid solution is the initial guess.
  SppSolution solve(const ObservationEpoch& epoch);

  const SppOptions& options() const { return options_; }
  /// The pseudorange code used per system (from the header's obs types).
  const std::map<GnssSystem, std::string>& codes() const { return codes_; }

 private:
  struct Measurement;
  bool estimate(std::vector<Measurement>& meas, const GnssTime& t, Eigen::VectorXd& x,
                std::map<int, int>& clock_columns, std::string& status) const;
  void estimateVelocity(const std::vector<Measurement>& meas, SppSolution& sol) const;
  double lambdaFor(int dof);

  const NavigationData& nav_;
  ObservationHeader header_;
  SppOptions options_;
  std::map<GnssSystem, std::string> codes_;
  std::optional<Eigen::Vector3d> last_position_;
  std::map<int, double> lambda_cache_;
};

/// Converts RTKLIB-style: URA (m) to the variance RTKLIB uses (URA index table upper values).
double uraVariance(GnssSystem system, double ura_m);

}  // namespace imgiv::gnss
