#include "imgiv/estimator/excluded_factor.h"

namespace imgiv::estimator {

ExcludedFactor::ExcludedFactor(Factor::shared_ptr excluded, double scale)
    : Factor(excluded->keys(), NoiseModel::Gaussian(excluded->noiseModel().covariance() * (scale * scale)),
             SensorBlock::kOther, excluded->blockId()),
      excluded_(std::move(excluded)) {}

}  // namespace imgiv::estimator
