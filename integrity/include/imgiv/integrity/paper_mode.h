#pragma once
// The `paper` variant: eqs. (23)–(29) literally. Each sensor block s is solved alone by
// least squares over the states its rows are related to (the paper: IMU → x_k; camera →
// p; pseudorange → [p, δt, ψ]); in whitened units (σ folded into A_s):
//   C_s = (A_sᵀ A_s)⁻¹                     eqs. (27), (28)
//   B_s = C_s A_sᵀ                         eq. (23)
//   P   = Σ_s G_s C_s G_sᵀ                 eq. (29), G_s: the position among s's columns
//   slope_qm,s = |(G_s B_s)_qm| / √τ_mm    eq. (35). τ_mm is "the (m, m) element of the
//       inverse of the covariance matrix of r": read literally, of the measurement noise,
//       τ_mm = W_mm (whitened: 1; the default, PaperSlope::kMeasurementWeight); or, as the
//       classical RAIM slope, of the residual: τ_mm = (W (I − J B))_mm (whitened: the
//       redundancy of row m in the sensor-alone solution, PaperSlope::kResidualRedundancy,
//       ∞ for rows without redundancy).
// These per-sensor matrices are small (one block's rows of the newest epochs × a few
// states), so they are dense.
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/row_info.h"
#include "imgiv/core/sparse_linear_system.h"
#include "imgiv/integrity/fused_analysis.h"

namespace imgiv::integrity {

struct PaperSensorModel {
  SensorBlock block = SensorBlock::kOther;
  std::vector<int> rows;     // rows of the system (e.g. this block's rows of epoch k)
  std::vector<int> columns;  // state columns the rows are solved for
  Eigen::MatrixXd G;         // 3 × columns.size(): ENU position from those columns
  /// Empty, or one factor per row: σ_system / σ_alone, the row's noise in the system over its
  /// noise in the sensor-alone solution. A pseudorange whose multipath and atmosphere are states
  /// of the smoother carries only its white σ there; solved alone (no error states, as in the
  /// paper and GVINS) its noise is the whole error, √(σ_w² + σ_mp² + σ_a²). Whitened rows are
  /// multiplied by it.
  std::vector<double> row_weight_scale;
};

struct PaperSensorResult {
  SensorBlock block = SensorBlock::kOther;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // G_s C_s G_sᵀ
  std::vector<FaultSlope> slopes;                        // one per row (noncentrality = whitened τ_mm)
  Eigen::Vector3d max_slope = Eigen::Vector3d::Zero();
};

struct PaperModeResult {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // eq. (29)
  std::vector<PaperSensorResult> sensors;
  Eigen::Vector3d positionSigma() const { return covariance.diagonal().cwiseSqrt(); }
};

enum class PaperSlope { kMeasurementWeight, kResidualRedundancy };

/// Throws std::runtime_error when a sensor's A_sᵀA_s is singular on its columns.
PaperModeResult paperMode(const SparseLinearSystem& system, const std::vector<PaperSensorModel>& sensors,
                          PaperSlope slope = PaperSlope::kMeasurementWeight);

}  // namespace imgiv::integrity
