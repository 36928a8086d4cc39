#include "imgiv/core/row_info.h"

namespace imgiv {

std::string_view toString(SensorBlock block) {
  switch (block) {
    case SensorBlock::kGnss: return "GNSS";
    case SensorBlock::kImu: return "IMU";
    case SensorBlock::kVision: return "VISION";
    case SensorBlock::kPrior: return "PRIOR";
    case SensorBlock::kOther: return "OTHER";
  }
  return "OTHER";
}

std::string_view toString(RowRole role) {
  switch (role) {
    case RowRole::kMeasurement: return "measurement";
    case RowRole::kProcess: return "process";
    case RowRole::kPrior: return "prior";
    case RowRole::kExcluded: return "excluded";
  }
  return "measurement";
}

}  // namespace imgiv
