#pragma once
// The per-epoch files of a run (docs/dataset-format.md, "Outputs"): epochs.csv, one row per GNSS
// epoch with the estimate, its σ, the factor counts, the integrity columns, with a truth the
// errors, and last the ECEF and geodetic position; trajectory.tum, the ENU positions in TUM
// format (with the attitude when the window holds it); trajectory.pos, the solution in
// RTKLIB's .pos layout with the attitude in three more columns. The ENU origin heads
// trajectory.tum and trajectory.pos.
#include <fstream>
#include <string>

#include <Eigen/Core>

#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/integrity_options.h"

namespace imgiv::app {

/// The truth columns of an epoch: its ENU position, the error e of the estimate, |e_h|, |e_u|,
/// the NEES, the SPP's errors, and whether the epoch was misleading or hazardous.
struct TruthColumns {
  Eigen::Vector3d truth, error;
  double hpe, vpe, nees, spp_hpe, spp_vpe;
  bool misleading, hazardous;
};

class RunOutputs {
 public:
  /// Opens and heads both files in out_dir (created); with an empty out_dir nothing is written.
  /// Throws std::runtime_error when they cannot be written.
  RunOutputs(const std::string& out_dir, const estimator::IntegrityOptions& integrity, bool has_truth,
             const Eigen::Vector3d& origin_ecef);

  /// An epoch's row up to the truth columns, and its TUM line when it has a position.
  void writeEpoch(double t, const estimator::EpochResult& r, const Eigen::Vector3d& sigma_enu);
  /// The truth columns of the row (empty ones with `nullptr` when the truth does not cover it).
  void writeTruth(const TruthColumns* columns);
  void endRow();

 private:
  void writePos(double t, const estimator::EpochResult& r);

  std::ofstream epochs_, tum_, pos_;
  Eigen::Vector3d row_ecef_ = Eigen::Vector3d::Zero();
  bool row_has_position_ = false;
  const estimator::IntegrityOptions& integrity_;
  bool has_truth_;
};

}  // namespace imgiv::app
