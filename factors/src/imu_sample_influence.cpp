#include "imgiv/factors/imu_sample_influence.h"

#include "imu_step_terms.h"

namespace imgiv::factors {

namespace {
using Matrix9 = Eigen::Matrix<double, 9, 9>;

// phi ← phi F, F the nav rows and columns (δα, δβ, δθ) of the step's transition
// (imu_preintegration.cpp): F = I except F_αβ = δt I, F_αθ = ½δt² A_θ, F_βθ = δt A_θ, F_θθ = ΔR_kᵀ
// of the step; formed by column blocks, as the pre-integration forms its products.
void rightMultiplyByNavTransition(Matrix9& phi, const detail::ImuStepTerms& t) {
  const Eigen::Matrix<double, 9, 3> a = phi.middleCols<3>(0), b = phi.middleCols<3>(3);
  phi.middleCols<3>(6) =
      (a * (0.5 * t.dt * t.dt * t.A_theta) + b * (t.dt * t.A_theta) + phi.middleCols<3>(6) * t.dRt).eval();
  phi.middleCols<3>(3) = b + t.dt * a;
}

// phi G, G one sample's half of the step's input (R: ΔR of that sample, ΔR_k for the start,
// ΔR_{k+1} for the end; the gyroscope's half is the same for both): in the α, β rows
// −¼δt² R, −½δt R for the accelerometer, ¼δt² A_bg, ½δt A_bg for the gyroscope, whose θ row is
// −½δt J_r.
SampleInfluence timesHalfInput(const Matrix9& phi, const detail::ImuStepTerms& t, const Eigen::Matrix3d& R) {
  const auto a = phi.middleCols<3>(0), b = phi.middleCols<3>(3), th = phi.middleCols<3>(6);
  const Eigen::Matrix<double, 9, 3> ab = 0.25 * t.dt * t.dt * a + 0.5 * t.dt * b;  // α, β rows' common part
  SampleInfluence out;
  out.leftCols<3>() = -ab * R;
  out.rightCols<3>() = ab * t.A_bg - th * (0.5 * t.dt * t.Jr);
  return out;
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
  out[n] = timesHalfInput(phi, steps[n - 1], steps[n - 1].R1);
  for (std::size_t k = n; k-- > 0;) {
    out[k] += timesHalfInput(phi, steps[k], steps[k].R0);
    rightMultiplyByNavTransition(phi, steps[k]);
    if (k > 0) out[k] += timesHalfInput(phi, steps[k - 1], steps[k - 1].R1);
  }
  return out;
}

}  // namespace imgiv::factors
