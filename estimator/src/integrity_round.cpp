#include "integrity_round.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/normal.hpp>

#include "imgiv/factors/imu_factor.h"
#include "imgiv/gnss/satellite_id.h"
#include "imgiv/integrity/exclusion.h"
#include "imgiv/integrity/paper_mode.h"
#include "imgiv/estimator/imu_sample_steps.h"
#include "measurement_factors.h"

namespace imgiv::estimator {

using namespace imgiv::symbol_shorthand;

std::string satelliteName(std::int64_t id) {
  try {
    return gnss::SatelliteId::fromIndex(id).toString();
  } catch (const std::exception&) {
    return std::to_string(id);
  }
}

namespace {

// A step δa of the accelerometer (δω of the gyroscope) during interval [i, j] shifts the
// pre-integrated measurements as a bias change would (Forster eq. 44): Δα += ∂Δα/∂b_a δa,
// Δβ += ∂Δβ/∂b_a δa, ΔR ≈ ΔR Exp(∂Δθ/∂b_g δω), so the residual moves by minus those; the
// bias rows do not move. Whitened with the factor's noise.
void appendImuSteps(const factors::ImuFactor& f, int row0, std::vector<integrity::FaultDirection>& steps) {
  const factors::ImuPreintegration& pim = f.preintegration();
  for (int d = 0; d < 8; ++d) {
    const bool gyro = d >= 4;
    const Eigen::Vector3d axis = (d % 4 == 3) ? Eigen::Vector3d::Ones().eval() : Eigen::Vector3d::Unit(d % 4).eval();
    Eigen::VectorXd u = Eigen::VectorXd::Zero(15);
    if (!gyro) {
      u.segment<3>(0) = -pim.dAlphaDba() * axis;
      u.segment<3>(3) = -pim.dBetaDba() * axis;
    } else {
      u.segment<3>(0) = -pim.dAlphaDbg() * axis;
      u.segment<3>(3) = -pim.dBetaDbg() * axis;
      u.segment<3>(6) = -pim.dThetaDbg() * axis;
    }
    appendWhitenedImuRows(f, row0, std::move(u), steps[static_cast<std::size_t>(d)]);
  }
}

// Each FaultDirection of more into the one of the same index in into (rows concatenated).
void extendDirections(std::vector<integrity::FaultDirection>& into, const std::vector<integrity::FaultDirection>& more) {
  for (std::size_t a = 0; a < into.size(); ++a) {
    integrity::FaultDirection& b = into[a];
    const Eigen::Index n0 = b.values.size();
    b.values.conservativeResize(n0 + more[a].values.size());
    b.values.tail(more[a].values.size()) = more[a].values;
    b.rows.insert(b.rows.end(), more[a].rows.begin(), more[a].rows.end());
  }
}

// The six single-axis steps (accelerometer x, y, z, gyroscope x, y, z: of appendImuSteps' eight)
// over the keyframes' intervals from `from` to `end`.
std::vector<integrity::FaultDirection> axisStepsFrom(ImuStepsByKeyframe::const_iterator from,
                                                     ImuStepsByKeyframe::const_iterator end) {
  constexpr int kAxes[6] = {0, 1, 2, 4, 5, 6};
  std::vector<integrity::FaultDirection> basis(6);
  for (auto it = from; it != end; ++it) {
    std::vector<integrity::FaultDirection> piece;
    for (int a : kAxes) piece.push_back(it->second[static_cast<std::size_t>(a)]);
    extendDirections(basis, piece);
  }
  return basis;
}

// The six single-axis ramps of origin t_origin (accelerometer x, y, z, gyroscope x, y, z) over
// the keyframes' intervals from `from` to `end`.
std::vector<integrity::FaultDirection> axisRampsFrom(ImuStepsByKeyframe::const_iterator from,
                                                     ImuStepsByKeyframe::const_iterator end,
                                                     const std::map<std::uint64_t, ImuInterval>& intervals,
                                                     double t_origin) {
  std::vector<integrity::FaultDirection> ramps(6);
  for (auto it = from; it != end; ++it) {
    const ImuInterval& in = intervals.at(it->first);
    appendImuRampAxes(*in.factor, in.row0, in.influence, t_origin, ramps);
  }
  return ramps;
}

}  // namespace

IntegrityRound::IntegrityRound(const Marginals& marginals, const FactorGraph& graph, const FactorKeyframes& keyframe_of,
                               std::uint64_t k, const Eigen::MatrixXd& G, const IntegrityOptions& options,
                               const std::map<std::uint64_t, double>& keyframe_t)
    : marginals_(marginals),
      system_(marginals.system()),
      options_(options),
      k_(k),
      G_(G),
      rows_(collectRows(graph, keyframe_of, keyframe_t)),
      analysis_(marginals, G_),
      specs_(blockSpecs()),
      allocation_(riskAllocation()) {}

// The satellites measured in the test window and their GNSS rows older than it (pseudoranges
// for the constant bias over the window; with satellite_fault_over_window or
// satellite_fault_persisting every measurement row, entered into wr's row_keyframe and row_kind
// for the worst fault's profile).
IntegrityRound::OlderGnssRows IntegrityRound::olderGnssRows(const FactorGraph& graph, const FactorKeyframes& keyframe_of,
                                                            std::uint64_t k_min, WindowRows& wr) const {
  OlderGnssRows out;
  const auto& handles = system_.factorHandles();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const Factor* f = graph.at(handles[i]).get();
    const auto it = keyframe_of.find(f);
    if (it != keyframe_of.end() && it->second >= k_min && isGnssMeasurement(f)) out.measured.insert(f->blockId());
    if (it == keyframe_of.end() || it->second >= k_min || !isGnssMeasurement(f)) continue;
    const int r0 = system_.factorRowOffset(static_cast<int>(i));
    const bool fault_over_window = options_.satellite_fault_over_window || options_.satellite_fault_persisting;
    if ((options_.satellite_bias_over_window || fault_over_window) && asPseudorange(f))
      out.pr_rows[f->blockId()].push_back(r0);
    if (!fault_over_window) continue;
    for (int j = 0; j < f->dim(); ++j) {
      out.measurement_rows[f->blockId()].push_back(r0 + j);
      wr.row_keyframe[r0 + j] = it->second;
      wr.row_kind[r0 + j] = asPseudorange(f) ? 'p' : 'd';
    }
  }
  return out;
}

WindowRows IntegrityRound::collectRows(const FactorGraph& graph, const FactorKeyframes& keyframe_of,
                                       const std::map<std::uint64_t, double>& keyframe_t) const {
  // The oldest keyframe of a test window of m keyframes.
  const auto firstTested = [this](int m) {
    const std::uint64_t window = static_cast<std::uint64_t>(m);
    return k_ + 1 >= window ? k_ + 1 - window : std::uint64_t{0};
  };
  const std::uint64_t k_min = firstTested(options_.window_epochs);
  const std::uint64_t k_min_gnss = firstTested(options_.gnssWindowEpochs());
  WindowRows wr;
  ImuStepsByKeyframe imu_by_keyframe;
  std::map<std::uint64_t, ImuInterval> imu_intervals;
  const bool increments = options_.imu_step_starts == ImuStepStarts::kIntervalIncrements;
  const bool influences = options_.imu_step_starts == ImuStepStarts::kSamples || options_.imu_fault_ramps;
  const auto& handles = system_.factorHandles();
  const OlderGnssRows older = olderGnssRows(graph, keyframe_of, k_min_gnss, wr);
  const std::set<std::int64_t>& measured = older.measured;
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const Factor* f = graph.at(handles[i]).get();
    const auto it = keyframe_of.find(f);
    if (it == keyframe_of.end() || it->second < (f->block() == SensorBlock::kGnss ? k_min_gnss : k_min)) continue;
    if (f->block() == SensorBlock::kGnss && !isGnssMeasurement(f) && !measured.count(f->blockId())) continue;
    const int r0 = system_.factorRowOffset(static_cast<int>(i));
    for (int j = 0; j < f->dim(); ++j) {
      wr.test_rows[f->block()].push_back(r0 + j);
      if (it->second != k_) continue;
      if (f->block() == SensorBlock::kVision) wr.newest_vision_rows.push_back(r0 + j);
      if (f->block() == SensorBlock::kImu) wr.newest_imu_rows.push_back(r0 + j);
    }
    if (f->block() == SensorBlock::kVision) addVisionRows(*f, r0, it->second, wr);
    if (f->block() == SensorBlock::kGnss && isGnssMeasurement(f))
      for (int j = 0; j < f->dim(); ++j) {
        wr.satellite_fault_rows[f->blockId()].push_back(r0 + j);
        wr.row_keyframe[r0 + j] = it->second;
        wr.row_kind[r0 + j] = asPseudorange(f) ? 'p' : 'd';
      }
    if (auto* imu = dynamic_cast<const factors::ImuFactor*>(f)) {
      appendImuSteps(*imu, r0, wr.imu_steps);
      auto& mine = imu_by_keyframe[it->second];
      // The eight steps over the keyframe's IMU factors (one, the interval from the previous
      // keyframe), then, for ImuStepStarts::kIntervalIncrements, the 9 interval rows of each.
      if (mine.empty()) mine.resize(8);
      appendImuSteps(*imu, r0, mine);
      if (increments) appendImuIntervalRows(*imu, r0, mine);
      imu_intervals[it->second] = {imu, r0, influences ? imuIntervalInfluence(*imu) : ImuIntervalInfluence{}};
    }
    if (const factors::PseudorangeFactor* pr = asPseudorange(f)) {
      wr.satellite_pr_rows[f->blockId()].push_back(r0);
      wr.satellites.insert(f->blockId());
      if (it->second == k_) {
        wr.newest_pr_rows.push_back(r0);
        double scale = 1.0;
        if (auto* c = dynamic_cast<const factors::CorrelatedPseudorangeFactor*>(f)) {
          const double sw = system_.rowInfo()[static_cast<std::size_t>(r0)].sigma;
          scale = sw / std::hypot(sw, c->correlatedSigma());
        }
        wr.newest_pr_scale.push_back(scale);
        wr.newest_systems.insert(pr->measurement().system);
      }
    }
  }
  auto prependOlder = [](std::map<std::int64_t, std::vector<int>>& rows_of, const std::map<std::int64_t, std::vector<int>>& older) {
    for (auto& [sat, rows] : rows_of) {
      const auto it = older.find(sat);
      if (it != older.end()) rows.insert(rows.begin(), it->second.begin(), it->second.end());
    }
  };
  prependOlder(wr.satellite_pr_rows, older.pr_rows);
  if (options_.satellite_fault_persisting) addPersistingFaults(older, keyframe_t, wr);
  if (options_.satellite_fault_over_window) prependOlder(wr.satellite_fault_rows, older.measurement_rows);
  addImuStepSubspaces(imu_by_keyframe, imu_intervals, wr);
  return wr;
}

// Per satellite of the test window with older rows, the faults that started at one of its older
// keyframes and persist: its older rows, then its tested ones, each with its keyframe's time.
void IntegrityRound::addPersistingFaults(const OlderGnssRows& older, const std::map<std::uint64_t, double>& keyframe_t,
                                         WindowRows& wr) const {
  auto rowOf = [&](int r, bool tested) {
    const auto t = keyframe_t.find(wr.row_keyframe.at(r));
    if (t == keyframe_t.end()) throw std::logic_error("IntegrityRound: a GNSS row of a keyframe without a time");
    return integrity::SatelliteRow{r, t->second, wr.row_kind.at(r), tested};
  };
  for (const auto& [sat, tested] : wr.satellite_fault_rows) {
    const auto it = older.measurement_rows.find(sat);
    if (it == older.measurement_rows.end()) continue;
    std::vector<integrity::SatelliteRow> rows;
    for (int r : it->second) rows.push_back(rowOf(r, false));
    for (int r : tested) rows.push_back(rowOf(r, true));
    integrity::PersistingFault fault = integrity::persistingSatelliteFault(system_.rowInfo(), rows);
    if (!fault.subspaces.members.empty()) wr.satellite_persisting.emplace_back(sat, std::move(fault));
  }
}

// A vision factor's rows into its feature's and its keyframe's groups; an observation (two rows:
// x, y) into its keyframe's common offset, whitened 1/σ per row.
void IntegrityRound::addVisionRows(const Factor& f, int r0, std::uint64_t keyframe, WindowRows& wr) const {
  for (int j = 0; j < f.dim(); ++j) {
    wr.vision_feature_rows[system_.rowInfo()[static_cast<std::size_t>(r0 + j)].id].push_back(r0 + j);
    wr.vision_frame_rows[keyframe].push_back(r0 + j);
    wr.row_keyframe[r0 + j] = keyframe;
    wr.row_kind[r0 + j] = j % 2 == 0 ? 'x' : 'y';
  }
  if (f.dim() != 2) return;
  auto& offset = wr.vision_frame_offsets[keyframe];
  if (offset.empty()) offset.resize(2);
  for (int a = 0; a < 2; ++a) {
    integrity::FaultDirection& d = offset[static_cast<std::size_t>(a)];
    d.rows.push_back(r0 + a);
    d.values.conservativeResize(d.values.size() + 1);
    d.values[d.values.size() - 1] = 1.0 / system_.rowInfo()[static_cast<std::size_t>(r0 + a)].sigma;
  }
}

// The keyframe starts' steps (reported as the worst step), then per ImuStepStarts the faults
// that start inside the intervals, and with imu_fault_ramps the ramps (WindowRows' comments).
void IntegrityRound::addImuStepSubspaces(const ImuStepsByKeyframe& by_keyframe,
                                         const std::map<std::uint64_t, ImuInterval>& intervals, WindowRows& wr) const {
  const auto end = by_keyframe.end();
  const bool ramps = options_.imu_fault_ramps;
  auto rampsFrom = [&](ImuStepsByKeyframe::const_iterator from, double t_origin) {
    return axisRampsFrom(from, end, intervals, t_origin);
  };
  for (auto start = by_keyframe.begin(); start != end; ++start) {
    wr.imu_step_subspaces.push_back(axisStepsFrom(start, end));
    wr.imu_step_starts.push_back(start->first);
  }
  wr.imu_inside_start_from = wr.imu_step_subspaces.size();
  if (options_.imu_step_starts == ImuStepStarts::kSamples) {
    for (auto it = by_keyframe.begin(); it != end; ++it) {
      const ImuInterval& in = intervals.at(it->first);
      const auto later = std::next(it);
      std::vector<integrity::FaultDirection> later_steps, later_ramps;
      if (later != end) later_steps = axisStepsFrom(later, end);
      if (later != end && ramps) later_ramps = rampsFrom(later, in.influence.t_end);
      wr.imu_sample_step_unions.push_back(imuSampleFaultUnion(*in.factor, in.row0, in.influence, ramps,
                                                              std::move(later_steps), std::move(later_ramps)));
    }
    return;
  }
  // kIntervalIncrements' bases below hold the ramp from a keyframe; kKeyframes needs its own.
  const bool keyframe_ramps = ramps && options_.imu_step_starts == ImuStepStarts::kKeyframes;
  for (auto start = by_keyframe.begin(); start != end && keyframe_ramps; ++start) {
    std::vector<integrity::FaultDirection> basis = axisStepsFrom(start, end);
    for (integrity::FaultDirection& d : rampsFrom(start, intervals.at(start->first).influence.t_start))
      basis.push_back(std::move(d));
    wr.imu_step_subspaces.push_back(std::move(basis));
    wr.imu_step_starts.push_back(start->first);
  }
  if (options_.imu_step_starts != ImuStepStarts::kIntervalIncrements) return;
  for (auto start = by_keyframe.begin(); start != end; ++start) {
    std::vector<integrity::FaultDirection> basis(start->second.begin() + 8, start->second.end());
    const auto later = std::next(start);
    if (later != end)
      for (integrity::FaultDirection& d : axisStepsFrom(later, end)) basis.push_back(std::move(d));
    if (later != end && ramps)
      for (integrity::FaultDirection& d : rampsFrom(later, intervals.at(start->first).influence.t_end))
        basis.push_back(std::move(d));
    wr.imu_step_subspaces.push_back(std::move(basis));
    wr.imu_step_starts.push_back(start->first);
  }
}

// Single-row faults of the test rows; for GNSS any vector on one satellite's measurement rows
// of the test window (with satellite_fault_over_window, of the smoother's window; with
// satellite_fault_single_rows, its single rows only; with satellite_fault_persisting also a fault
// that started at an older keyframe and persists) and a constant bias of each satellite over
// the test window (with satellite_bias_over_window, satellite_fault_over_window or
// satellite_fault_persisting, over all its
// pseudoranges in the smoother's window: a step that lasts); the IMU block's faults are its
// sensor steps: any combination of accelerometer and gyroscope axes, starting at any keyframe
// of the test window, or at any IMU sample inside one of its intervals (ImuStepStarts::kSamples,
// the default), or any change of one interval's increments (kIntervalIncrements).
std::vector<integrity::BlockSpec> IntegrityRound::blockSpecs() const {
  std::vector<integrity::BlockSpec> specs;
  for (SensorBlock b : {SensorBlock::kGnss, SensorBlock::kImu, SensorBlock::kVision}) {
    integrity::BlockSpec spec;
    spec.block = b;
    const auto rows = rows_.test_rows.find(b);
    if (rows != rows_.test_rows.end()) spec.test_rows = rows->second;
    spec.p_fa = options_.p_fa;
    spec.other_tests_detect = options_.other_tests_detect;
    if (b == SensorBlock::kGnss && !options_.satellite_fault_single_rows)
      for (const auto& [sat, sat_rows] : rows_.satellite_fault_rows) spec.row_groups.push_back(sat_rows);
    if (b == SensorBlock::kGnss)
      for (const auto& [sat, fault] : rows_.satellite_persisting) spec.subspace_unions.push_back(fault.subspaces);
    if (b == SensorBlock::kGnss)
      for (const auto& [sat, sat_rows] : rows_.satellite_pr_rows) {
        spec.satellite_faults.push_back(integrity::constantBiasFault(system_, sat_rows));  // pairs of them: GG
        if (sat_rows.size() > 1) spec.extra_faults.push_back(spec.satellite_faults.back());
      }
    // With vision_fault_all_rows, the paper's vision fault that moves every feature: any vector
    // on the vision test rows; otherwise single-row faults.
    spec.all_rows_fault = b == SensorBlock::kVision && options_.vision_fault_all_rows;
    if (b == SensorBlock::kVision && !spec.all_rows_fault && !options_.vision_fault_single_rows) addVisionHypotheses(spec);
    if (b == SensorBlock::kImu && !spec.test_rows.empty()) {
      spec.single_row_faults = false;
      // The worst step of each subspace; with other_tests_detect, the eight fixed steps (whose
      // terms over several tests are per direction).
      if (options_.other_tests_detect) spec.extra_faults = rows_.imu_steps;
      else {
        spec.fault_subspaces = rows_.imu_step_subspaces;
        spec.subspace_unions = rows_.imu_sample_step_unions;
      }
    }
    specs.push_back(std::move(spec));
  }
  return specs;
}

std::vector<integrity::FaultDirection> cameraOffsetBasis(const WindowRows& wr) {
  std::vector<integrity::FaultDirection> basis;
  for (const auto& [kf, offset] : wr.vision_frame_offsets) basis.insert(basis.end(), offset.begin(), offset.end());
  return basis;
}

// The default vision faults: any vector on one feature's test rows or on one keyframe's, and a
// common offset of the observations of each keyframe, all keyframes at once (row_group_subspace.h,
// fault_subspace.h).
void IntegrityRound::addVisionHypotheses(integrity::BlockSpec& spec) const {
  for (const auto& [id, rows] : rows_.vision_feature_rows) spec.row_groups.push_back(rows);
  for (const auto& [kf, rows] : rows_.vision_frame_rows) spec.row_groups.push_back(rows);
  std::vector<integrity::FaultDirection> offsets = cameraOffsetBasis(rows_);
  if (!offsets.empty()) spec.fault_subspaces.push_back(std::move(offsets));
}

// A sensor with no row in the test window has no fault mode: without GNSS (an outage) N_sat is
// 0, so the modes G, GI, GV, GIV have prior 0 and are left out of the allocation, and the
// budget is shared by the fault-free mode, I, V and IV alone; without vision, P(V) = 0 alike.
integrity::RiskAllocation IntegrityRound::riskAllocation() const {
  integrity::RiskConfig risk = options_.perEpochRisk();
  risk.num_satellites =
      specs_[0].test_rows.empty() ? 0 : std::max<int>(1, static_cast<int>(rows_.satellites.size()));
  if (specs_[2].test_rows.empty()) risk.p_vision = 0.0;
  return integrity::allocateRisk(risk);
}

integrity::EpochIntegrity IntegrityRound::evaluate(PebVariant variant) const {
  if (variant == PebVariant::kPaper) return evaluatePaper();
  return integrity::evaluateFused(analysis_, specs_, allocation_, options_.hal_m, options_.val_m);
}

// Eqs. (23)–(29): each sensor's newest rows solved alone for the states the paper names:
// IMU → x_k (P Q V B of k), camera → p_k, pseudorange → [p_k, the clocks it uses].
integrity::EpochIntegrity IntegrityRound::evaluatePaper() const {
  auto columnsOf = [&](Key key) {
    std::vector<int> c;
    const int b = system_.blockIndex(key);
    for (int j = 0; j < system_.blockDim(b); ++j) c.push_back(system_.blockOffset(b) + j);
    return c;
  };
  auto gOf = [&](const std::vector<int>& cols) {
    Eigen::MatrixXd g(3, static_cast<int>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j) g.col(static_cast<int>(j)) = G_.col(cols[j]);
    return g;
  };
  std::vector<integrity::PaperSensorModel> models;
  if (!rows_.newest_imu_rows.empty()) {
    std::vector<int> cols;
    for (Key key : {P(k_), Q(k_), V(k_), B(k_)}) {
      const auto c = columnsOf(key);
      cols.insert(cols.end(), c.begin(), c.end());
    }
    models.push_back({SensorBlock::kImu, rows_.newest_imu_rows, cols, gOf(cols), {}});
  }
  if (rows_.newest_vision_rows.size() >= 4) {
    const auto cols = columnsOf(P(k_));
    models.push_back({SensorBlock::kVision, rows_.newest_vision_rows, cols, gOf(cols), {}});
  }
  std::vector<int> cols = columnsOf(P(k_));
  const auto clk = columnsOf(C(k_));
  for (int s : rows_.newest_systems) cols.push_back(clk[static_cast<std::size_t>(s)]);
  // Solved alone, a pseudorange's noise is its whole error: the multipath and atmosphere that
  // the smoother carries as states go back into its σ (row_weight_scale).
  // Without the GNSS sub-problem the sum (29) is no position covariance: the IMU and camera
  // sub-problems hold p_k only against the window's other states, which they take as known.
  if (rows_.newest_pr_rows.size() < cols.size())
    throw std::runtime_error("no bound without the GNSS sub-problem (" + std::to_string(rows_.newest_pr_rows.size()) +
                             " pseudoranges in the newest epoch for " + std::to_string(cols.size()) + " unknowns)");
  models.push_back({SensorBlock::kGnss, rows_.newest_pr_rows, cols, gOf(cols), rows_.newest_pr_scale});
  const integrity::PaperModeResult paper = integrity::paperMode(system_, models);
  return integrity::evaluatePaper(analysis_, paper, specs_, allocation_, options_.hal_m, options_.val_m);
}

ExclusionChoice IntegrityRound::chooseExclusion(const integrity::BlockTest& worst) const {
  ExclusionChoice out;
  const Eigen::VectorXd& e = analysis_.residuals();
  const Eigen::VectorXd& red = analysis_.redundancies();
  if (worst.block == SensorBlock::kVision) {
    const boost::math::normal unit;
    const double w_threshold = boost::math::quantile(boost::math::complement(unit, options_.p_fa / 2.0));
    std::vector<int> big;
    for (int row : worst.rows)
      if (red(row) > 1e-6 && std::fabs(e(row)) / std::sqrt(red(row)) > w_threshold) big.push_back(row);
    int newest_big = 0;
    for (int row : rows_.newest_vision_rows)
      if (std::find(big.begin(), big.end(), row) != big.end()) ++newest_big;
    if (!rows_.newest_vision_rows.empty() && 2 * newest_big > static_cast<int>(rows_.newest_vision_rows.size())) {
      return {rows_.newest_vision_rows, "vision:frame " + std::to_string(k_)};
    }
    if (!big.empty()) return {big, "vision:" + std::to_string(big.size()) + " rows"};
  }
  const integrity::ExclusionCandidate c = integrity::largestNormalizedResidual(worst.rows, e, red, system_.rowInfo());
  if (c.row < 0) return out;
  if (worst.block == SensorBlock::kGnss) {
    // The satellite: all its GNSS rows (pseudorange and Doppler) in the test window.
    for (int row : worst.rows)
      if (system_.rowInfo()[static_cast<std::size_t>(row)].id == c.id) out.rows.push_back(row);
    out.what = "gnss:" + satelliteName(c.id);
  } else if (worst.block == SensorBlock::kImu) {
    out = {{c.row}, "imu:interval " + std::to_string(c.id)};
  } else {
    out = {c.group, "vision:feature " + std::to_string(c.id)};
  }
  return out;
}

Eigen::Vector3d IntegrityRound::pendingStep() const {
  const Eigen::VectorXd step = marginals_.solve(Eigen::VectorXd(-system_.gradient()));
  return G_ * step;
}

const integrity::BlockTest* worstFailedTest(const std::vector<integrity::BlockTest>& tests) {
  const integrity::BlockTest* worst = nullptr;
  for (const auto& t : tests)
    if (t.failed && (!worst || t.statistic / t.threshold > worst->statistic / worst->threshold)) worst = &t;
  return worst;
}

}  // namespace imgiv::estimator
