#include "imgiv/factors/excluded_factor.h"

namespace imgiv::factors {

namespace {
NoiseModel::shared_ptr scaledNoise(const Factor& f, double scale, int kept_from) {
  Eigen::VectorXd d = Eigen::VectorXd::Constant(f.dim(), scale);
  if (kept_from >= 0 && kept_from < f.dim()) d.tail(f.dim() - kept_from).setOnes();
  return NoiseModel::Gaussian(d.asDiagonal() * f.noiseModel().covariance() * d.asDiagonal());
}
}  // namespace

ExcludedFactor::ExcludedFactor(Factor::shared_ptr excluded, double scale, int kept_from)
    : Factor(excluded->keys(), scaledNoise(*excluded, scale, kept_from), SensorBlock::kOther, excluded->blockId()),
      excluded_(std::move(excluded)) {
  setRole(RowRole::kExcluded);
}

}  // namespace imgiv::factors
