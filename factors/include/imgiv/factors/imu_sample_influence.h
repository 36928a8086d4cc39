#pragma once
// How one IMU sample moves an interval's pre-integrated increments (imu_preintegration.h).
// Sample k enters the mid-point steps k−1 (as their end) and k (as their start), half of each:
// a bias-like offset δ = [δb_a; δb_g] on it alone (the sample read as if b̂ were off by δ) adds
// to the specific force and rate of each of the two steps (k − 1 as their end, k as their start)
//   δā = −½ ΔR_k δb_a + ½ A_bg δb_g,  δω̄ = −½ δb_g   (ΔR_k the sample's own, A_bg the step's),
// i.e. the step's input G1 (end) or G0 (start) in the α, β, θ rows: the halves of the bias
// columns of the step's F. Carried to t_j by the nav part Φ(n, ·) of the product of the F's:
//   S_k = Φ(n, k+1) G0_k + Φ(n, k) G1_{k−1}   (9 × 6, rows δα, δβ, δθ at t_j),
// so Σ_k S_k is the bias Jacobian of the whole interval (the bias columns of
// ImuPreintegration::jacobian()), and Σ_{k ≥ m} S_k δ is, with a minus, what a sensor step δ
// from sample m on does to the increments (δ added to the samples reads as b̂ − δ).
#include <vector>

#include <Eigen/Core>

#include "imgiv/factors/imu_preintegration.h"

namespace imgiv::factors {

using SampleInfluence = Eigen::Matrix<double, 9, 6>;

/// S_k for every sample k of pim.samples() (size samples().size(); empty without a step), about
/// pim's linearization bias, from one forward pass over the samples and one backward pass.
std::vector<SampleInfluence> sampleInfluences(const ImuPreintegration& pim);

}  // namespace imgiv::factors
