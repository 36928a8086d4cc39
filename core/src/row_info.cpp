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

}  // namespace imgiv
