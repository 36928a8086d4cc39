#include "imgiv/estimator/gnss_factor_builder.h"

#include <algorithm>

#include "imgiv/factors/correlated_error_factors.h"
#include "imgiv/factors/clock_factors.h"
#include "imgiv/factors/doppler_factor.h"
#include "imgiv/factors/imu_propagated_gnss_factors.h"
#include "imgiv/factors/pseudorange_factor.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;

void GnssFactorBuilder::addEpoch(std::uint64_t k, double t, const std::vector<factors::SatelliteMeasurement>& meas,
                                 const factors::EcefAnchor& anchor, const factors::Vector4& clock_k,
                                 WindowUpdate& update) {
  new_states_ = Values();
  bool observed[4] = {false, false, false, false};
  for (const auto& m : meas) {
    if (m.system >= 0 && m.system < 4) observed[m.system] = true;
    auto pr = std::make_shared<factors::PseudorangeFactor>(factors::GnssStateKeys::single(P(k), C(k), Y(0)), m, anchor);
    if (opt_.error_states && GnssErrorStates::hasErrorModel(m)) {
      links_.clear();
      auto terms = error_states_.termsFor(m, k, t, update.window().values(), new_states_, links_);
      for (auto& f : links_) update.add(std::move(f), k);
      update.add(std::make_shared<factors::CorrelatedPseudorangeFactor>(std::move(pr), std::move(terms)), k);
    } else {
      update.add(std::move(pr), k);
    }
    if (m.has_doppler) {
      factors::GnssStateKeys keys = factors::GnssStateKeys::single(P(k), D(k), Y(0));
      keys.v_i = V(k);
      update.add(std::make_shared<factors::DopplerFactor>(keys, m, anchor), k);
    }
  }
  update.insert(new_states_);
  // The clocks no pseudorange reaches: a loose prior on their offset from the first observed
  // one (none without any pseudorange: the links alone carry the clocks through an outage).
  const int reference = static_cast<int>(std::find(observed, observed + 4, true) - observed);
  std::vector<int> unobserved;
  for (int s = 0; s < 4 && reference < 4; ++s)
    if (!observed[s]) unobserved.push_back(s);
  if (!unobserved.empty())
    update.add(std::make_shared<factors::InterSystemBiasPriorFactor>(C(k), std::move(unobserved), reference, clock_k,
                                                                     opt_.unobserved_clock_sigma_m),
               k);
}

void GnssFactorBuilder::addBetweenEpoch(std::uint64_t i, double t_i, double t,
                                        const std::vector<factors::SatelliteMeasurement>& meas,
                                        const factors::EcefAnchor& anchor,
                                        std::shared_ptr<const factors::ImuPreintegration> pim, WindowUpdate& update) {
  using factors::ImuPropagatedPseudorangeFactor;
  new_states_ = Values();
  const Values& window = update.window().values();
  const factors::PropagationKeys keys{P(i), Q(i), V(i), B(i), C(i), D(i), Y(0)};
  for (const auto& m : meas) {
    auto pr = std::make_shared<factors::PseudorangeFactor>(factors::GnssStateKeys::single(P(i), C(i), Y(0)), m, anchor);
    if (opt_.error_states && GnssErrorStates::hasErrorModel(m)) {
      links_.clear();
      double innovation_variance = 0.0;
      auto terms = error_states_.termsBetween(m, i, t_i, t, window, new_states_, links_, &innovation_variance);
      for (auto& f : links_) update.add(std::move(f), i);
      auto propagated = std::make_shared<ImuPropagatedPseudorangeFactor>(std::move(pr), keys, pim, window,
                                                                         innovation_variance);
      update.add(std::make_shared<factors::CorrelatedPseudorangeFactor>(std::move(propagated), std::move(terms)), i);
    } else {
      update.add(std::make_shared<ImuPropagatedPseudorangeFactor>(std::move(pr), keys, pim, window), i);
    }
    if (m.has_doppler) {
      factors::GnssStateKeys dk = factors::GnssStateKeys::single(P(i), D(i), Y(0));
      dk.v_i = V(i);
      auto dop = std::make_shared<factors::DopplerFactor>(dk, m, anchor);
      update.add(std::make_shared<factors::ImuPropagatedDopplerFactor>(std::move(dop), keys, pim, window), i);
    }
  }
  update.insert(new_states_);
}

void GnssFactorBuilder::addClockLinks(std::uint64_t i, std::uint64_t k, double dt, WindowUpdate& update) const {
  update.add(std::make_shared<factors::ClockBiasFactor>(
      C(i), C(k), D(i), dt,
      factors::ClockBiasFactor::noiseFromDensities(opt_.clock_q_bias_m2_per_s, opt_.clock_q_drift_m2_per_s3, dt),
      static_cast<std::int64_t>(i)));
  update.add(std::make_shared<factors::ClockDriftFactor>(
      D(i), D(k), factors::ClockDriftFactor::noiseFromDensity(opt_.clock_q_drift_m2_per_s3, dt),
      static_cast<std::int64_t>(i)));
}

}  // namespace imgiv::estimator
