#include "imgiv/factors/imu_sample_influence.h"

#include "imu_step_terms.h"

namespace imgiv::factors {

namespace {
using Matrix9 = Eigen::Matrix<double, 9, 9>;

// The nav rows and columns (δα, δβ, δθ) of the step's F (imu_preintegration.cpp).
Matrix9 navTransition(const detail::ImuStepTerms& t) {
  Matrix9 F = Matrix9::Identity();
  F.block<3, 3>(0, 3) = t.dt * Eigen::Matrix3d::Identity();
  F.block<3, 3>(0, 6) = 0.5 * t.dt * t.dt * t.A_theta;
  F.block<3, 3>(3, 6) = t.dt * t.A_theta;
  F.block<3, 3>(6, 6) = t.dRt;
  return F;
}

// One sample's half of the step's input (R: ΔR of that sample, ΔR_k for the start, ΔR_{k+1} for
// the end); the gyroscope's half is the same for both.
SampleInfluence halfInput(const detail::ImuStepTerms& t, const Eigen::Matrix3d& R) {
  SampleInfluence G = SampleInfluence::Zero();
  G.block<3, 3>(0, 0) = -0.25 * t.dt * t.dt * R;
  G.block<3, 3>(3, 0) = -0.5 * t.dt * R;
  G.block<3, 3>(0, 3) = 0.25 * t.dt * t.dt * t.A_bg;
  G.block<3, 3>(3, 3) = 0.5 * t.dt * t.A_bg;
  G.block<3, 3>(6, 3) = -0.5 * t.dt * t.Jr;
  return G;
}
}  // namespace

std::vector<SampleInfluence> sampleInfluences(const ImuPreintegration& pim) {
  const std::vector<ImuSample>& s = pim.samples();
  if (s.size() < 2) return {};
  std::vector<detail::ImuStepTerms> steps;
  steps.reserve(s.size() - 1);
  Rot3 dR = Rot3::Identity();
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    steps.push_back(detail::imuStepTerms(dR, pim.biasHat(), s[k], s[k + 1]));
    dR = steps.back().R1rot;
  }
  const std::size_t n = steps.size();
  std::vector<SampleInfluence> out(n + 1, SampleInfluence::Zero());
  Matrix9 phi = Matrix9::Identity();  // Φ(n, k+1), then Φ(n, k)
  out[n] = halfInput(steps[n - 1], steps[n - 1].R1);
  for (std::size_t k = n; k-- > 0;) {
    out[k] += phi * halfInput(steps[k], steps[k].R0);
    phi = phi * navTransition(steps[k]);
    if (k > 0) out[k] += phi * halfInput(steps[k - 1], steps[k - 1].R1);
  }
  return out;
}

}  // namespace imgiv::factors
