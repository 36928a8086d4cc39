#pragma once
// A sliding window of the estimator's shape built from the sports-field simulation, for the
// benchmarks. It does not use estimator/, so that the window stays the same when the
// estimator's model or options change: the states come from the simulator's truth, the
// measurements from its sensors:
//  * keyframes every dt_keyframe_s from t_start_s, states P Q V B C D (20 dims) + Y(0);
//  * IMU: ImuFactor on the simulated IMU samples between consecutive keyframes (rig's
//    config noise, the scenario's gravity);
//  * vision: the simulated KLT tracks at the keyframe frames, undistorted to the unit plane
//    by the rig's camera, anchored at each feature's first keyframe, inverse depth L(l);
//    `features` of the features seen in ≥ 3 keyframes with their landmark closer
//    than max_depth_m, the longest tracks first (ties at random, seeded); when the simulated
//    tracks run out (large feature counts), synthetic points in front of a random keyframe
//    seen in 3–8 keyframes with the simulator's pixel noise;
//  * GNSS: the simulated pseudoranges at the keyframe epochs (satellite position, clock,
//    group delay and model delays from the simulator's per-observation truth),
//    `satellites` per epoch by decreasing elevation; when more are asked for than are
//    visible, the visible ones are copied rotated about the local vertical and their
//    pseudoranges generated from the factor's model at the truth plus N(0, σ²);
//  * clock factors (bias and drift random walk) between keyframes; priors on the first
//    keyframe's P Q V B C D and on Y(0).
// Initial values: the truth perturbed (seeded), so that Gauss-Newton needs iterations.
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "imgiv/core/factor_graph.h"
#include "imgiv/core/ordering_constraints.h"
#include "imgiv/core/pose3.h"
#include "imgiv/core/values.h"

namespace imgiv::bench {

struct WindowSpec {
  int keyframes = 10;
  int features = 150;
  int satellites = 30;           // pseudoranges per keyframe
  bool doppler = false;          // not available from the simulator's truth (no satellite velocity)
  double t_start_s = 20.0;       // first keyframe, seconds from the scenario's start
  double dt_keyframe_s = 0.5;
  int max_tracked_features = 600;  // the simulated tracker's budget per frame (raise for many features)
  double max_depth_m = 40.0;     // features of landmarks farther than this are not used
  std::uint64_t seed = 1;        // of the perturbation and the feature choice
};

/// How a variable is stored, for wrappers that need raw parameter arrays (Ceres).
enum class VariableKind { kVector1, kVector3, kVector4, kVector6, kRot3 };

struct ReferenceWindow {
  WindowSpec spec;
  FactorGraph graph;
  Values truth;
  Values initial;
  OrderingConstraints ordering;     // landmarks 0, states 1, newest keyframe 2
  std::map<Key, VariableKind> kinds;
  std::vector<Key> landmarks;
  std::vector<Key> newest;          // P Q V B C D of the newest keyframe
  std::vector<Key> oldest;          // of the oldest keyframe
  std::vector<Key> oldest_landmarks;  // anchored in the oldest keyframe
  Key newest_position = 0;
  Pose3 T_bc;                       // the camera in the body frame (fixed in the visual factors)
  int imu_factors = 0, vision_factors = 0, pseudorange_factors = 0, doppler_factors = 0,
      clock_factors = 0, prior_factors = 0;
  // The estimator's window only (estimator_window.h): pseudoranges with error states (counted
  // in pseudorange_factors too), the error states' Gauss-Markov links and stationary priors,
  // landmark anchor factors, marginalization priors, and the error states' unknowns.
  int correlated_factors = 0, error_state_factors = 0, anchor_factors = 0, marginal_prior_factors = 0,
      error_state_unknowns = 0;
  int synthetic_satellite_rows = 0;  // pseudoranges of rotated copies (see above)
  int synthetic_features = 0;        // features beyond the simulated tracks (see above)
  double truth_pseudorange_rms_m = 0;  // pseudorange residual RMS at the truth (sanity)

  int unknowns() const;
  int rows() const { return graph.rows(); }
  std::string describe() const;
};

/// Perturbs the P Q V B C D of `keyframes` and Y(0) of `from` into `to` (seeded by the caller's
/// generator): a common offset of the window plus small per-keyframe errors, as an estimator's
/// prediction leaves them.
void perturbKeyframeStates(const std::vector<std::uint64_t>& keyframes, const Values& from, std::mt19937_64& rng,
                           std::normal_distribution<double>& normal, Values& to);

/// Builds the window (the simulation for a tracker budget is run once and cached).
/// Throws std::runtime_error when the simulation cannot supply the requested shape.
ReferenceWindow buildReferenceWindow(const WindowSpec& spec = {});

}  // namespace imgiv::bench
