#pragma once
// What the integrity layer needs to know of every row of the linear system.
#include <cstdint>
#include <string_view>

namespace imgiv {

/// The sensor block a row belongs to; the integrity monitor tests each block separately.
enum class SensorBlock : std::uint8_t { kGnss, kImu, kVision, kPrior, kOther };

std::string_view toString(SensorBlock block);

/// What a row states: a sensor's measurement (a pseudorange, a reprojection, an IMU
/// pre-integration), a model of how states evolve (a Gauss-Markov error state, a receiver
/// clock), a prior (an initial or a marginalization prior), or an excluded measurement kept at
/// a negligible weight. The integrity layer tests and excludes measurements; the other rows
/// shape the solution only.
enum class RowRole : std::uint8_t { kMeasurement, kProcess, kPrior, kExcluded };

std::string_view toString(RowRole role);

/// Metadata of one residual row.
struct RowInfo {
  SensorBlock block = SensorBlock::kOther;
  /// An id inside the block: satellite, feature, epoch; -1 when there is none.
  std::int64_t id = -1;
  /// The row's standard deviation in the units of the unwhitened residual (for a full
  /// covariance, the square root of its diagonal entry).
  double sigma = 1.0;
  RowRole role = RowRole::kMeasurement;
};

}  // namespace imgiv
