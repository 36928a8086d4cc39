#pragma once
// What the integrity layer needs to know of every row of the linear system.
#include <cstdint>
#include <string_view>

namespace imgiv {

/// The sensor block a row belongs to; the integrity monitor tests each block separately.
enum class SensorBlock : std::uint8_t { kGnss, kImu, kVision, kPrior, kOther };

std::string_view toString(SensorBlock block);

/// Metadata of one residual row.
struct RowInfo {
  SensorBlock block = SensorBlock::kOther;
  /// An id inside the block: satellite, feature, epoch; -1 when there is none.
  std::int64_t id = -1;
  /// The row's standard deviation in the units of the unwhitened residual (for a full
  /// covariance, the square root of its diagonal entry).
  double sigma = 1.0;
};

}  // namespace imgiv
