#pragma once
// The answer of an epoch before the estimator's yaw is observable (a receiver standing still,
// or one that waits before it moves, estimator/initializer.h): the heading-free GNSS solution
// of imgiv's SPP (gnss/spp.h: elevation mask, variance model, RAIM fault detection and
// exclusion) with status degraded, reason "yaw unobservable", and the SPP's RAIM protection
// levels as its bound. The window and its integrity step need the aligned attitude, so the
// fused bound does not exist yet; the RAIM bound is the one computed over the very solution
// that is output (the same rows, the same weights), with the run's P_FA and P_HMI. The IMU
// only decides the standstill: it adds no position information before the alignment. Once the
// yaw is aligned the estimator's window takes over.
#include <optional>

#include <Eigen/Core>

#include "imgiv/estimator/epoch_result.h"
#include "imgiv/estimator/integrity_options.h"
#include "imgiv/gnss/spp.h"

namespace imgiv::app {

/// SPP options of the yaw-unobservable epochs: RAIM's P_FA and P_HMI from the run's integrity
/// options (P_HMI per epoch), exclusion when the run's integrity excludes, detection only
/// otherwise (a failed test is then a fault remaining: not available).
gnss::SppOptions yawUnobservableSppOptions(const estimator::IntegrityOptions& integrity);

/// r (a not-initialized result) as the degraded SPP answer, ENU at origin_ecef; false and r
/// unchanged when the SPP has no position at the epoch. With integrity enabled the report holds
/// the SPP's HPL/VPL as hpeb/vpeb, its χ² test as the gnss block's, its exclusions; available
/// when the fix is valid (test passed), redundant (dof ≥ 1) and HPL ≤ HAL.
bool answerWithSpp(const gnss::SppSolution& spp, const Eigen::Vector3d& origin_ecef,
                   const estimator::IntegrityOptions& integrity, estimator::EpochResult& r);

/// True for the result of a not-initialized epoch that waits for the yaw (it had a snapshot
/// fix, so it has IMU data and satellites; only the heading is missing).
bool waitsForYaw(const estimator::EpochResult& r);

}  // namespace imgiv::app
