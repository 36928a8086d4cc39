// Estimator's inputs through its InputGuard (input_guard.h): the GNSS epoch's checks and clock
// repair before the window sees it, and the notes of what was dropped or repaired on every
// result.
#include <algorithm>

#include "imgiv/estimator/estimator.h"
#include "imgiv/factors/clock_factors.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;
using factors::Vector1;
using factors::Vector4;

std::optional<EpochResult> Estimator::addGnss(double t, const std::vector<factors::SatelliteMeasurement>& raw) {
  if (std::optional<EpochResult> rejected = input_guard_.rejectEpochTime(t, static_cast<int>(raw.size())))
    return rejected;
  std::vector<std::string> notes;
  std::vector<factors::SatelliteMeasurement> meas = input_guard_.validMeasurements(raw, notes);
  if (window_started_ && !window_.empty()) {
    // The receiver clocks the window predicts at t, from the newest keyframe's clocks and drift.
    const std::uint64_t i = window_.back().index;
    const Vector4 predicted =
        values().at<Vector4>(C(i)) + Vector4::Constant(values().at<Vector1>(D(i))(0) * (t - window_.back().t));
    const double prediction_sigma =
        drift_unmeasured_ ? opt_.prior_drift_without_doppler_mps * (t - window_.back().t) : 0.0;
    input_guard_.repairClockJump(meas, predicted, initializer_.lastFix().value_or(Eigen::Vector3d::Zero()), notes,
                                 prediction_sigma);
  }
  std::optional<EpochResult> res = processGnss(t, meas);
  if (res) finishEpoch(*res, std::move(notes));
  return res;
}

void Estimator::finishEpoch(EpochResult& r, std::vector<std::string> notes) {
  if (r.keyframe && opt_.camera.enabled) {
    const std::optional<KeyframeFrame> frame = vision_.frameAt(r.t_s);
    if (!frame) notes.push_back("camera: no frame at the keyframe");
    else if (std::none_of(frame->features.begin(), frame->features.end(),
                          [](const FeatureObservation& f) { return f.point.allFinite(); }))
      notes.push_back("camera: no feature in the keyframe's frame");
  }
  input_guard_.finishEpoch(r, std::move(notes));
  if (r.keyframe) {
    last_kf_result_.status = r.status;
    last_kf_result_.reason = r.reason;
  }
}

}  // namespace imgiv::estimator
