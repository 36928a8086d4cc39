// window_dump DATASET OUT.csv [--outage START END] [--window N]: a diagnostic of the window's
// solves. Runs the dataset as `imgiv run` does (time budget 1000 s) and writes, per keyframe,
// how the solve moved the keyframes it shares with the last keyframe's window (their world
// heading and horizontal position, against their values before the solve), how far the
// variables of the marginalization prior are from its linearization point (rotation angle,
// heading, position), which kinds of variable the prior touches, and the prior's cost before
// and after the solve.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv/core/rot3.h"
#include "imgiv/core/schur_marginalization.h"
#include "imgiv/core/sparse_linear_system.h"

#include "commands/landmark_exit_names.h"

namespace {

using imgiv::Key;
using imgiv::Rot3;
using imgiv::Values;

// The rotation from a to b about the world vertical [rad]: the z of Log(b aᵀ) (the body axes
// need not be level, so not a difference of atan2 headings).
double headingChange(const Rot3& a, const Rot3& b) { return Rot3::Log(b * a.inverse()).z(); }

constexpr double kDeg = 180.0 / M_PI;

const imgiv::LinearPriorFactor* findPrior(const imgiv::FactorGraph& graph) {
  for (const auto& f : graph.slots())
    if (auto* p = dynamic_cast<const imgiv::LinearPriorFactor*>(f.get())) return p;
  return nullptr;
}

double priorCost(const imgiv::LinearPriorFactor& prior, const Values& values) {
  for (Key k : prior.keys())
    if (!values.exists(k)) return NAN;
  Eigen::VectorXd e(prior.r0().size());
  prior.evaluateError(values, e, nullptr);
  return 0.5 * e.squaredNorm();
}

struct Row {
  double t = 0;
  int shared = 0;
  double dpsi_oldest = 0, dpsi_newest = 0, dpsi_min = 1e9, dpsi_max = -1e9;
  double dp_oldest = 0, dp_newest = 0;
  double dbias_z_oldest = 0;  // change of the oldest shared keyframe's gyro bias about the world vertical [rad/s]
  int prior_q = 0, prior_p = 0, prior_l = 0, prior_other = 0, priors = 0;
  double prior_rot_max = 0, prior_psi_max = 0, prior_p_max = 0;
  double prior_cost_before = NAN, prior_cost_after = NAN, graph_cost = NAN;
  int prior_rows = 0, prior_cols = 0;
  double prior_yaw_sigma_deg = NAN;
  double prior_yaw_sigma_given_y_deg = NAN;  // the same with Y(0) held at its value  // σ of the heading (world vertical) of the prior's pose, from (RᵀR)⁺
};

// σ of the world-vertical rotation of the prior's pose key q: ez_wᵀ Q Σ_θθ Qᵀ ez_w with Σ the
// pseudo-inverse of the prior's information RᵀR (δθ is on the right, in the body frame).
double priorYawSigma(const imgiv::LinearPriorFactor& prior, Key q, bool given_yaw_offset) {
  const Values& lin = prior.linearizationPoints();
  std::vector<int> cols;  // the prior's columns kept (all, or all but Y(0)'s)
  int offset = 0, q_col = 0;
  for (Key k : prior.keys()) {
    if (k == q) q_col = static_cast<int>(cols.size());
    const bool drop = given_yaw_offset && imgiv::symbolChr(k) == 'y';
    for (int d = 0; d < lin.dim(k); ++d)
      if (!drop) cols.push_back(offset + d);
    offset += lin.dim(k);
  }
  Eigen::MatrixXd r(prior.R().rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j) r.col(static_cast<Eigen::Index>(j)) = prior.R().col(cols[j]);
  const Eigen::MatrixXd info = r.transpose() * r;
  const Eigen::MatrixXd cov = info.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::Vector3d d = lin.at<Rot3>(q).matrix().transpose() * Eigen::Vector3d::UnitZ();
  return std::sqrt(d.dot(cov.block<3, 3>(q_col, q_col) * d)) * kDeg;
}

// The shared keyframes' heading and position changes of the solve (before: the last values).
void solveMotion(const Values& before, const Values& after, Row& row) {
  using namespace imgiv::symbol_shorthand;
  bool first = true;
  for (Key k : after.keys()) {
    if (imgiv::symbolChr(k) != 'q' || !before.exists(k)) continue;
    const double d = headingChange(before.at<Rot3>(k), after.at<Rot3>(k)) * kDeg;
    const Key pk = P(imgiv::symbolIndex(k));
    const double dp = (after.at<Eigen::Vector3d>(pk) - before.at<Eigen::Vector3d>(pk)).head<2>().norm();
    if (first) {
      using Vector6 = Eigen::Matrix<double, 6, 1>;
      const Key bk = B(imgiv::symbolIndex(k));
      const Eigen::Vector3d up = after.at<Rot3>(k).matrix().transpose() * Eigen::Vector3d::UnitZ();
      row.dbias_z_oldest = up.dot((after.at<Vector6>(bk) - before.at<Vector6>(bk)).tail<3>());
      row.dpsi_oldest = d, row.dp_oldest = dp, first = false;
    }
    row.dpsi_newest = d, row.dp_newest = dp;
    row.dpsi_min = std::min(row.dpsi_min, d);
    row.dpsi_max = std::max(row.dpsi_max, d);
    ++row.shared;
  }
}

void priorDistance(const imgiv::FactorGraph& graph, const Values& values, Row& row) {
  for (const auto& f : graph.slots()) {
    auto* prior = dynamic_cast<const imgiv::LinearPriorFactor*>(f.get());
    if (!prior) continue;
    ++row.priors;
    row.prior_rows = static_cast<int>(prior->R().rows());
    row.prior_cols = static_cast<int>(prior->R().cols());
    for (Key k : prior->keys()) {
      const char c = imgiv::symbolChr(k);
      const Values& lin = prior->linearizationPoints();
      if (c == 'q') {
        ++row.prior_q;
        row.prior_yaw_sigma_deg = priorYawSigma(*prior, k, false);
        row.prior_yaw_sigma_given_y_deg = priorYawSigma(*prior, k, true);
        const Rot3& a = lin.at<Rot3>(k);
        const Rot3& b = values.at<Rot3>(k);
        row.prior_rot_max = std::max(row.prior_rot_max, Rot3::Log(a.between(b)).norm() * kDeg);
        row.prior_psi_max = std::max(row.prior_psi_max, std::abs(headingChange(a, b)) * kDeg);
      } else if (c == 'p') {
        ++row.prior_p;
        row.prior_p_max = std::max(row.prior_p_max,
                                   (values.at<Eigen::Vector3d>(k) - lin.at<Eigen::Vector3d>(k)).norm());
      } else if (c == 'l') {
        ++row.prior_l;
      } else {
        ++row.prior_other;
      }
    }
  }
}

// The hold of the prior on the oldest pose k: its heading about the world vertical alone and
// with the position free, and the gyro bias about the vertical with its correlation to the
// heading (Y(0) held).
void logPriorHold(const imgiv::LinearPriorFactor& prior, const Values& values, std::uint64_t oldest, std::ostream& log) {
  using namespace imgiv::symbol_shorthand;
  const imgiv::LinearPriorFactor* old_prior = &prior;
  // σ of the gyro bias about the world vertical and its correlation with the heading, in the
  // prior of the oldest pose (Y(0) held).
  const Values& lin = old_prior->linearizationPoints();
  int off = 0, q_col = -1, b_col = -1;
  std::vector<int> cols;
  for (Key k : old_prior->keys()) {
    if (k == Q(oldest)) q_col = static_cast<int>(cols.size());
    if (k == B(oldest)) b_col = static_cast<int>(cols.size()) + 3;
    for (int d = 0; d < lin.dim(k); ++d)
      if (imgiv::symbolChr(k) != 'y') cols.push_back(off + d);
    off += lin.dim(k);
  }
  if (q_col >= 0 && b_col >= 0) {
    Eigen::MatrixXd r(old_prior->R().rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j) r.col(static_cast<Eigen::Index>(j)) = old_prior->R().col(cols[j]);
    const Eigen::MatrixXd cov = (r.transpose() * r).completeOrthogonalDecomposition().pseudoInverse();
    const Eigen::Vector3d d = lin.at<Rot3>(Q(oldest)).matrix().transpose() * Eigen::Vector3d::UnitZ();
    const double vq = d.dot(cov.block<3, 3>(q_col, q_col) * d), vb = d.dot(cov.block<3, 3>(b_col, b_col) * d);
    const double c = d.dot(cov.block<3, 3>(q_col, b_col) * d);
    // The prior's hold on a rotation of the oldest state about the world vertical (Q and V
    // rotated, about the keyframe's position or about any point: P shifted freely), every other
    // variable held: the window's factors are blind to that rotation of the whole window.
    Eigen::MatrixXd dir = Eigen::MatrixXd::Zero(old_prior->R().cols(), 3);
    int o2 = 0;
    for (Key k : old_prior->keys()) {
      if (k == Q(oldest)) dir.block<3, 1>(o2, 0) = d;
      if (k == V(oldest)) dir.block<3, 1>(o2, 0) = Eigen::Vector3d::UnitZ().cross(values.at<Eigen::Vector3d>(k));
      if (k == P(oldest)) dir.block<3, 2>(o2, 1) = Eigen::Matrix<double, 3, 2>::Identity();
      o2 += lin.dim(k);
    }
    const Eigen::MatrixXd jd = old_prior->R() * dir;
    const Eigen::Matrix3d info3 = jd.transpose() * jd;
    log << "   yaw hold: sigma about the keyframe " << kDeg / std::sqrt(info3(0, 0)) << " deg, about any point "
        << kDeg * std::sqrt(info3.inverse()(0, 0)) << " deg\n";
    log << "   bias_z_sigma " << std::sqrt(vb) << " rad/s, corr(heading, bias_z) " << c / std::sqrt(vq * vb)
        << ", bias sigmas (body) " << cov.block<3, 3>(b_col, b_col).diagonal().cwiseSqrt().transpose() << "\n";
  }
}

// What the next marginalization will do to the heading: the oldest keyframe's states
// marginalized now (core's marginalize over the factors touching them), the factors that
// touch them by type, and the heading σ of the next keyframe's pose in the resulting prior
// against that of the oldest pose in the present prior.
void trialMarginalization(const imgiv::FactorGraph& graph, const Values& values, std::ostream& log, double t) {
  using namespace imgiv::symbol_shorthand;
  std::uint64_t oldest = ~0ull;
  for (Key k : values.keys())
    if (imgiv::symbolChr(k) == 'q') oldest = std::min(oldest, imgiv::symbolIndex(k));
  std::vector<Key> keys{P(oldest), Q(oldest), V(oldest), B(oldest), C(oldest), D(oldest)};
  std::erase_if(keys, [&](Key k) { return !values.exists(k); });
  std::vector<imgiv::FactorHandle> handles = imgiv::factorsTouching(graph, keys);
  // The estimator re-anchors the landmarks anchored in the leaving keyframe first: their
  // factors are not in its marginalization.
  std::erase_if(handles, [&](imgiv::FactorHandle h) {
    return imgiv::symbolChr(graph.at(h)->keys().back()) == 'l' || imgiv::symbolChr(graph.at(h)->keys().front()) == 'l';
  });
  std::map<std::string, int> types;
  const imgiv::LinearPriorFactor* old_prior = nullptr;
  for (imgiv::FactorHandle h : handles) {
    ++types[typeid(*graph.at(h)).name()];
    if (auto* p = dynamic_cast<const imgiv::LinearPriorFactor*>(graph.at(h).get())) old_prior = p;
  }
  const imgiv::MarginalizationResult m = imgiv::marginalize(graph, values, handles, keys, 1e-12);
  std::uint64_t next = ~0ull;
  if (!m.prior || keys.empty()) return;
  for (Key k : m.prior->keys())
    if (imgiv::symbolChr(k) == 'q') next = std::min(next, imgiv::symbolIndex(k));
  if (next == ~0ull) return;
  log << t << " oldest " << oldest << " sigma_old " << (old_prior ? priorYawSigma(*old_prior, Q(oldest), true) : NAN)
      << " sigma_new " << priorYawSigma(*m.prior, Q(next), true) << " dropped " << m.dropped_directions << " |";
  for (const auto& [name, n] : types) log << " " << name << "×" << n;
  log << "\n";
  if (old_prior) logPriorHold(*old_prior, values, oldest, log);
}

// The window's own covariance (dense inverse of its Hessian at the estimate): σ of the
// heading of the oldest and newest poses, of the oldest's gyro bias about the vertical, and the
// correlation of the oldest's heading with that bias.
void windowMarginals(const imgiv::FactorGraph& graph, const Values& values, std::ostream& log, double t) {
  using namespace imgiv::symbol_shorthand;
  std::uint64_t oldest = ~0ull, newest = 0;
  for (Key k : values.keys())
    if (imgiv::symbolChr(k) == 'q') oldest = std::min(oldest, imgiv::symbolIndex(k)), newest = std::max(newest, imgiv::symbolIndex(k));
  imgiv::SparseLinearSystem system(graph, values);
  system.linearize(values);
  const Eigen::MatrixXd h = system.denseHessian();
  const Eigen::MatrixXd cov = h.ldlt().solve(Eigen::MatrixXd::Identity(h.rows(), h.cols()));
  auto col = [&](Key k) { return system.blockOffset(system.blockIndex(k)); };
  auto up = [&](std::uint64_t i) { return Eigen::Vector3d(values.at<Rot3>(Q(i)).matrix().transpose() * Eigen::Vector3d::UnitZ()); };
  const Eigen::Vector3d uo = up(oldest), un = up(newest);
  const int qo = col(Q(oldest)), qn = col(Q(newest)), bo = col(B(oldest)) + 3;
  const double vqo = uo.dot(cov.block<3, 3>(qo, qo) * uo), vqn = un.dot(cov.block<3, 3>(qn, qn) * un);
  const double vb = uo.dot(cov.block<3, 3>(bo, bo) * uo), c = uo.dot(cov.block<3, 3>(qo, bo) * uo);
  log << t << " window: sigma heading oldest " << std::sqrt(vqo) * kDeg << " newest " << std::sqrt(vqn) * kDeg
      << " deg, sigma bias_z " << std::sqrt(vb) << " rad/s, corr " << c / std::sqrt(vqo * vb) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: window_dump DATASET OUT.csv [--outage START END] [--window N] [--landmark-exit marginalize|reanchor|drop]\n";
    return 2;
  }
  imgiv::app::RunOptions ro;
  ro.dataset = argv[1];
  ro.estimator.time_budget_s = 1000.0;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--outage" && i + 2 < argc) {
      ro.outage_start_s = std::atof(argv[i + 1]);
      ro.outage_end_s = std::atof(argv[i + 2]);
      i += 2;
    } else if (a == "--landmark-exit" && i + 1 < argc) {
      try {
        ro.estimator.camera.landmark_exit = imgiv::tools::landmarkExitFromName(argv[++i]);
      } catch (const std::invalid_argument& e) {
        std::cerr << "window_dump: " << e.what() << "\n";
        return 2;
      }
    } else if (a == "--window" && i + 1 < argc) {
      ro.estimator.window_size = std::atoi(argv[++i]);
    } else {
      std::cerr << "window_dump: unknown or incomplete argument '" << a << "'\n";
      return 2;
    }
  }
  std::ofstream out(argv[2]);
  out << "t_gps_s,shared,dpsi_oldest_deg,dpsi_newest_deg,dpsi_min_deg,dpsi_max_deg,dp_oldest_m,dp_newest_m,"
         "priors,prior_q,prior_p,prior_l,prior_other,prior_rot_max_deg,prior_psi_max_deg,prior_p_max_m,"
         "prior_cost_before,prior_cost_after,graph_cost,prior_rows,prior_cols,prior_yaw_sigma_deg,prior_yaw_sigma_given_y_deg,dbias_z_oldest\n";
  Values last;
  // WINDOW_DUMP_MARGINALS=FROM,TO (GPS seconds): the window's dense covariance in that span.
  double window_from = 0, window_to = 0;
  if (const char* span = std::getenv("WINDOW_DUMP_MARGINALS")) std::sscanf(span, "%lf,%lf", &window_from, &window_to);
  std::unique_ptr<std::ofstream> trial_log;
  if (std::getenv("WINDOW_DUMP_TRIAL")) trial_log = std::make_unique<std::ofstream>(std::getenv("WINDOW_DUMP_TRIAL"));
  ro.on_window = [&](const imgiv::estimator::Estimator& est, const imgiv::estimator::EpochResult& r) {
    if (!r.keyframe || !est.initialized()) return;
    Row row;
    row.t = r.t_s;
    const Values& now = est.values();
    solveMotion(last, now, row);
    priorDistance(est.graph(), now, row);
    if (const auto* prior = findPrior(est.graph())) {
      row.prior_cost_before = priorCost(*prior, last);
      row.prior_cost_after = priorCost(*prior, now);
    }
    row.graph_cost = est.graph().error(now);
    char line[640];
    std::snprintf(line, sizeof line, "%.3f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g,%d,%d,%.5g,%.5g,%.4g\n",
                  row.t, row.shared, row.dpsi_oldest, row.dpsi_newest, row.dpsi_min, row.dpsi_max, row.dp_oldest,
                  row.dp_newest, row.priors, row.prior_q, row.prior_p, row.prior_l, row.prior_other,
                  row.prior_rot_max, row.prior_psi_max, row.prior_p_max, row.prior_cost_before,
                  row.prior_cost_after, row.graph_cost, row.prior_rows, row.prior_cols, row.prior_yaw_sigma_deg,
                  row.prior_yaw_sigma_given_y_deg, row.dbias_z_oldest);
    out << line;
    last = now;
    if (trial_log) trialMarginalization(est.graph(), now, *trial_log, r.t_s);
    if (trial_log && r.t_s >= window_from && r.t_s < window_to) windowMarginals(est.graph(), now, *trial_log, r.t_s);
  };
  imgiv::app::runDataset(ro);
  return 0;
}
