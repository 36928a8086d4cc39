#pragma once
// The I mode's sensor faults that start at an IMU sample inside an interval of the test window
// (ImuStepStarts::kSamples; docs/integrity.md, "Fault hypotheses"). A fault f_k added to
// sample k moves the interval's increments (Δα, Δβ, δθ) by −S_k f_k, S_k the influence of
// sample k (factors/imu_sample_influence.h). A step δ from sample m on (f_k = δ, k ≥ m) moves
// them by −Σ_{k ≥ m} S_k δ and every later interval by its full step; a ramp of rate ρ from
// sample m (f_k = (t_k − t_m) ρ) by −Σ_{k ≥ m} (t_k − t_m) S_k ρ, and a later interval l, whose
// first sample is at T_l, by −[R_l + (T_l − t_m) J_l] ρ, with J_l = Σ S_k its step and
// R_l = Σ (t_k − T_l) S_k its ramp from T_l. With T the interval's end (the next keyframe),
// T_l − t_m = (T_l − T) + (T − t_m): on the later intervals the ramp from t_m is the ramp from
// the next keyframe plus (T − t_m) times the step from it.
// Over the interval's basis (its 9 increment rows, whitened; the six axis steps over the later
// intervals; with ramps, the six axis ramps from the next keyframe over them) the fault from
// sample m is the member
//   steps:           M_m = [−Σ_{k ≥ m} S_k ; I₆]                                  (6 columns)
//   steps and ramps: M_m = [−Σ_{k ≥ m} S_k , −Σ_{k ≥ m} (t_k − t_m) S_k ;
//                           I₆ , (T − t_m) I₆ ;  0 , I₆]                            (12 columns)
// (9 rows for the newest interval), one per sample m ≥ 1 for steps (m = 0 is the step from the
// keyframe) and m ≥ 0 with ramps (the step and ramp from the keyframe), so one Gram of the basis
// gives the slope of every start sample (integrity::memberSubspaceSlopes).
#include <vector>

#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/imu_sample_influence.h"
#include "imgiv/integrity/fault_subspace.h"

namespace imgiv::estimator {

/// One interval's sample influences and their sums: the step's J = Σ_k S_k and the ramp's
/// R = Σ_k (t_k − t_0) S_k from its first sample's time t_0 (the keyframe's).
struct ImuIntervalInfluence {
  std::vector<factors::SampleInfluence> samples;
  factors::SampleInfluence step = factors::SampleInfluence::Zero();
  factors::SampleInfluence ramp = factors::SampleInfluence::Zero();
  double t_start = 0.0, t_end = 0.0;
};

ImuIntervalInfluence imuIntervalInfluence(const factors::ImuFactor& f);

/// Appends the change u of f's 15 residual rows (from row0), whitened with the factor's noise,
/// to d: one interval's part of a fault direction over several intervals.
void appendWhitenedImuRows(const factors::ImuFactor& f, int row0, Eigen::VectorXd u, integrity::FaultDirection& d);

/// Unit vectors of the interval's pre-integrated Δα, Δβ, ΔR (its 9 measurement rows before the
/// bias rows, from row0), whitened with the factor's noise: with them any change of the
/// interval's increments, such as a sensor step that starts inside it.
void appendImuIntervalRows(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& basis);

/// Extends each of the six axis ramps (accelerometer x, y, z [per m/s³], gyroscope x, y, z [per
/// rad/s²]) of origin t_origin ≤ the interval's start by the interval's rows: the whitened
/// −(R + (t_start − t_origin) J) e_axis on its 15 rows (the bias rows 0).
void appendImuRampAxes(const factors::ImuFactor& f, int row0, const ImuIntervalInfluence& influence, double t_origin,
                       std::vector<integrity::FaultDirection>& ramps);

/// The faults from every start sample of f's pre-integration (the header's members): steps
/// continued by later_axis_steps (the accelerometer x, y, z and gyroscope x, y, z steps over the
/// later intervals of the test window, integrity_round.cpp's order; empty for the newest
/// interval), and with ramps also the ramps, continued by later_axis_ramps (the six axis ramps
/// from the next keyframe over the later intervals; empty for the newest interval).
integrity::SubspaceUnion imuSampleFaultUnion(const factors::ImuFactor& f, int row0,
                                             const ImuIntervalInfluence& influence, bool ramps,
                                             std::vector<integrity::FaultDirection> later_axis_steps,
                                             std::vector<integrity::FaultDirection> later_axis_ramps);

}  // namespace imgiv::estimator
