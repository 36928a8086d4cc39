// imgiv against Ceres 2.1 on the same reference window (the targets of benchmarks/README.md),
// in one run:
//  * solve: 4 Gauss-Newton iterations from the same initial values; imgiv (CHOLMOD LDLᵀ,
//    symbolic analysis reused, landmarks eliminated first) against Ceres' Levenberg-Marquardt
//    with a 1e16 trust region (an undamped GN step to 1e-16) and DENSE_SCHUR or
//    SPARSE_NORMAL_CHOLESKY, 1 and 2 threads, on two ceres::Problems of the same window: the
//    native one as a Ceres user writes it (fixed-size SizedCostFunctions with analytic
//    Jacobians, ceres::EigenQuaternionManifold: native_cost_functions.h), the fair line, and
//    the same factor code wrapped as ceres::CostFunctions (imgiv_ceres_adapter.h);
//  * integrity: imgiv's selected inverse, newest-position covariance, hat rows, all
//    leverages, block tests and PEB (integrity/ API), against what a Ceres user has:
//    ceres::Covariance of the newest position (SPARSE_QR, DENSE_SVD) plus the hat rows and
//    leverages from Ceres' Jacobian (Problem::Evaluate → CRS) with Eigen (SimplicialLDLT on
//    JᵀJ, or dense LLT) — without the tests and PEB, which Ceres has no counterpart for;
//  * before any timing, the native cost functions must give the factors' residuals at the
//    start (1e-9) and Jacobians equal to central differences (1e-5), every Ceres solve must
//    reach imgiv's solution (cost and every variable to 1e-6 relative), the Ceres-side
//    covariance and leverages must match imgiv's; otherwise the program exits with code 2.
// The ratios Ceres / imgiv are taken from Google Benchmark medians of this run, and again from
// rounds that run the compared stages in turn (robust to load that comes and goes).
// Then the solve and integrity stages of both as keyframes and features grow (--no-scaling skips).
// Options: --markdown=FILE appends the table to FILE; --check-only runs the checks and exits.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include "bench_report.h"
#include "estimator_window.h"
#include "imgiv/core/linear_prior_factor.h"
#include "imgiv_ceres_adapter.h"
#include "imgiv_stages.h"
#include "reference_window.h"

using namespace imgiv;
using namespace imgiv::bench;

namespace {

using SpMat = Eigen::SparseMatrix<double>;

struct Fixture {
  explicit Fixture(const WindowSpec& spec = {}) : Fixture(buildReferenceWindow(spec)) {}
  explicit Fixture(ReferenceWindow w)
      : window(std::move(w)), imgiv(window), ceres(window), native(window, CeresCosts::kNative) {}
  ReferenceWindow window;
  ImgivStages imgiv;
  CeresWindow ceres;   // the adapter: imgiv's factors as ceres::CostFunctions
  CeresWindow native;  // native SizedCostFunctions, ceres::EigenQuaternionManifold
  CeresWindow& of(CeresCosts costs) { return costs == CeresCosts::kNative ? native : ceres; }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}
// The estimator's own window (estimator_window.h: GNSS error states on).
Fixture& estimatorFixture() {
  static Fixture f(recordEstimatorWindow());
  return f;
}

ceres::Solver::Options solverOptions(Fixture& f, ceres::LinearSolverType type, int threads, CeresCosts costs) {
  ceres::Solver::Options o;
  o.linear_solver_type = type;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.initial_trust_region_radius = 1e16;
  o.max_trust_region_radius = 1e16;
  o.max_num_iterations = f.imgiv.iterations();
  o.function_tolerance = 0.0;
  o.gradient_tolerance = 0.0;
  o.parameter_tolerance = 0.0;
  o.num_threads = threads;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  if (type == ceres::DENSE_SCHUR) o.linear_solver_ordering = f.of(costs).schurOrdering();
  return o;
}

ceres::Solver::Summary ceresSolve(Fixture& f, ceres::LinearSolverType type, int threads,
                                  CeresCosts costs = CeresCosts::kAdapter) {
  CeresWindow& cw = f.of(costs);
  cw.reset();
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(f, type, threads, costs), &cw.problem(), &summary);
  return summary;
}

Eigen::Matrix3d ceresCovariance(Fixture& f, ceres::CovarianceAlgorithmType type, int threads) {
  ceres::Covariance::Options o;
  o.algorithm_type = type;
  o.num_threads = threads;
  ceres::Covariance cov(o);
  double* p = f.ceres.block(f.window.newest_position);
  std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
  if (!cov.Compute(blocks, &f.ceres.problem())) throw std::runtime_error("ceres::Covariance::Compute failed");
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> P;
  cov.GetCovarianceBlockInTangentSpace(p, p, P.data());
  return P;
}

// What a Ceres user computes for integrity with Eigen: the Jacobian from Problem::Evaluate,
// H = JᵀJ, the newest position's covariance, the 3 hat rows K = G H⁻¹ Jᵀ and all leverages
// h_m = a_mᵀ H⁻¹ a_m (from the dense inverse Σ = H⁻¹ by n solves).
struct EigenIntegrity {
  Eigen::Matrix3d P;
  Eigen::MatrixXd K;
  Eigen::VectorXd h;
};
enum class EigenAlgebra { kSimplicialLDLT, kDenseLLT };

EigenIntegrity eigenIntegrity(Fixture& f, EigenAlgebra algebra, int threads) {
  ceres::Problem::EvaluateOptions eo;
  for (Key k : f.ceres.keys()) eo.parameter_blocks.push_back(f.ceres.block(k));
  eo.residual_blocks = f.ceres.residualBlocks();
  eo.num_threads = threads;
  ceres::CRSMatrix crs;
  double cost = 0;
  f.ceres.problem().Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> J(crs.num_rows, crs.num_cols,
                                                                   static_cast<Eigen::Index>(crs.values.size()),
                                                                   crs.rows.data(), crs.cols.data(), crs.values.data());
  // Column of the newest position in the tangent order of the parameter blocks.
  int col = 0, pcol = -1;
  for (Key k : f.ceres.keys()) {
    if (k == f.window.newest_position) pcol = col;
    col += tangentSize(f.window.kinds.at(k));
  }
  const int n = crs.num_cols;
  Eigen::MatrixXd Sigma;
  if (algebra == EigenAlgebra::kSimplicialLDLT) {
    const SpMat Js = J;
    const SpMat H = (Js.transpose() * Js).pruned();
    Eigen::SimplicialLDLT<SpMat> ldlt(H);
    if (ldlt.info() != Eigen::Success) throw std::runtime_error("SimplicialLDLT failed");
    Sigma = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
  } else {
    const Eigen::MatrixXd Jd = J;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    H.selfadjointView<Eigen::Lower>().rankUpdate(Jd.transpose());
    Eigen::LLT<Eigen::MatrixXd> llt(H);
    if (llt.info() != Eigen::Success) throw std::runtime_error("dense LLT failed");
    Sigma = llt.solve(Eigen::MatrixXd::Identity(n, n));
  }
  EigenIntegrity out;
  out.P = Sigma.block(pcol, pcol, 3, 3);
  out.K = (J * Sigma.middleCols(pcol, 3)).transpose();
  out.h.resize(crs.num_rows);
  for (int m = 0; m < crs.num_rows; ++m) {
    double s = 0;
    for (int a = crs.rows[m]; a < crs.rows[m + 1]; ++a)
      for (int b = crs.rows[m]; b < crs.rows[m + 1]; ++b)
        s += crs.values[a] * Sigma(crs.cols[a], crs.cols[b]) * crs.values[b];
    out.h[m] = s;
  }
  return out;
}

[[noreturn]] void fail(const std::string& what) {
  std::cerr << "\n*** CERES / IMGIV AGREEMENT CHECK FAILED: " << what << "\n*** no timing is reported.\n";
  std::exit(2);
}

// The tangent Jacobian Ceres forms from a residual block (ambient Jacobian × PlusJacobian),
// and the same by central differences along the manifold's Plus.
struct TangentJacobians {
  Eigen::MatrixXd analytic, numeric;
};
TangentJacobians tangentJacobians(ceres::Problem& problem, ceres::ResidualBlockId id) {
  const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
  std::vector<double*> blocks;
  problem.GetParameterBlocksForResidualBlock(id, &blocks);
  const int m = cost->num_residuals();
  int n = 0;
  for (double* b : blocks) n += problem.ParameterBlockTangentSize(b);
  TangentJacobians out{Eigen::MatrixXd(m, n), Eigen::MatrixXd(m, n)};
  std::vector<std::vector<double>> ambient(blocks.size());
  std::vector<double*> jac(blocks.size());
  Eigen::VectorXd r(m), rp(m), rm(m);
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    ambient[i].resize(static_cast<std::size_t>(m) * problem.ParameterBlockSize(blocks[i]));
    jac[i] = ambient[i].data();
  }
  if (!cost->Evaluate(blocks.data(), r.data(), jac.data())) fail("a native cost function failed at the start");
  for (std::size_t i = 0, col = 0; i < blocks.size(); ++i) {
    const int na = problem.ParameterBlockSize(blocks[i]), nt = problem.ParameterBlockTangentSize(blocks[i]);
    const ceres::Manifold* manifold = problem.GetManifold(blocks[i]);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus = Eigen::MatrixXd::Identity(na, nt);
    if (manifold) manifold->PlusJacobian(blocks[i], plus.data());
    out.analytic.middleCols(col, nt) =
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jac[i], m, na) * plus;
    const std::vector<double> x0(blocks[i], blocks[i] + na);
    for (int t = 0; t < nt; ++t, ++col) {
      const double h = 1e-6 * std::max(1.0, Eigen::Map<const Eigen::VectorXd>(x0.data(), na).norm());
      for (double sign : {1.0, -1.0}) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(nt);
        delta[t] = sign * h;
        if (manifold)
          manifold->Plus(x0.data(), delta.data(), blocks[i]);
        else
          for (int a = 0; a < na; ++a) blocks[i][a] = x0[a] + delta[a];
        cost->Evaluate(blocks.data(), (sign > 0 ? rp : rm).data(), nullptr);
      }
      std::copy(x0.begin(), x0.end(), blocks[i]);
      out.numeric.col(col) = (rp - rm) / (2 * h);
    }
  }
  return out;
}

// The native cost functions at the initial values: the same residuals as the adapter's (the
// imgiv factors' whitened errors), and analytic tangent Jacobians equal to central differences
// and to the factors' own analytic Jacobians up to the tangent map of each rotation.
std::string checkNativeCostFunctions(Fixture& f) {
  f.ceres.reset();
  f.native.reset();
  double worst_r = 0, worst_j = 0, cost_a = 0, cost_n = 0;
  int priors_at_points = 0;
  const std::vector<FactorHandle> handles = f.window.graph.handles();  // the residual blocks' order
  const auto& ids_a = f.ceres.residualBlocks();
  const auto& ids_n = f.native.residualBlocks();
  for (std::size_t b = 0; b < ids_n.size(); ++b) {
    const ceres::CostFunction* ca = f.ceres.problem().GetCostFunctionForResidualBlock(ids_a[b]);
    const ceres::CostFunction* cn = f.native.problem().GetCostFunctionForResidualBlock(ids_n[b]);
    std::vector<double*> pa, pn;
    f.ceres.problem().GetParameterBlocksForResidualBlock(ids_a[b], &pa);
    f.native.problem().GetParameterBlocksForResidualBlock(ids_n[b], &pn);
    Eigen::VectorXd ra(ca->num_residuals()), rn(cn->num_residuals());
    if (rn.size() != ra.size() || !ca->Evaluate(pa.data(), ra.data(), nullptr) ||
        !cn->Evaluate(pn.data(), rn.data(), nullptr))
      fail("residual block " + std::to_string(b) + ": the native cost function does not evaluate as the factor");
    worst_r = std::max(worst_r, (ra - rn).cwiseAbs().maxCoeff() / std::max(1.0, ra.cwiseAbs().maxCoeff()));
    cost_a += 0.5 * ra.squaredNorm();
    cost_n += 0.5 * rn.squaredNorm();
    // The marginalization prior's first-estimate Jacobian is the derivative at its linearization
    // points only: it is checked there.
    const auto* prior = dynamic_cast<const LinearPriorFactor*>(f.window.graph.at(handles[b]).get());
    std::vector<std::vector<double>> saved;
    if (prior) {
      for (std::size_t i = 0; i < pn.size(); ++i) {
        const Key k = prior->keys()[i];
        saved.emplace_back(pn[i], pn[i] + f.native.problem().ParameterBlockSize(pn[i]));
        toParameters(prior->linearizationPoints(), k, f.window.kinds.at(k), pn[i]);
      }
      ++priors_at_points;
    }
    const TangentJacobians J = tangentJacobians(f.native.problem(), ids_n[b]);
    for (std::size_t i = 0; i < saved.size(); ++i) std::copy(saved[i].begin(), saved[i].end(), pn[i]);
    worst_j = std::max(worst_j, (J.analytic - J.numeric).cwiseAbs().maxCoeff() /
                                    std::max(1.0, J.analytic.cwiseAbs().maxCoeff()));
  }
  std::ostringstream log;
  log << std::setprecision(3) << "native cost functions at the start: cost " << std::setprecision(12) << cost_n
      << " (adapter " << cost_a << ")" << std::setprecision(3) << ", largest residual difference " << worst_r
      << " (relative to max(1, |r|)), largest analytic − central-difference tangent Jacobian " << worst_j
      << " (relative to max(1, |J|)), " << ids_n.size() << " residual blocks";
  if (priors_at_points > 0)
    log << " (the Jacobian of " << priors_at_points << " marginalization prior at its linearization points)";
  log << "\n";
  const double graph_cost = f.window.graph.error(f.window.initial);
  if (!(std::abs(cost_n - graph_cost) <= 1e-9 * graph_cost))
    fail("native cost at the start " + std::to_string(cost_n) + " differs from the graph's " + std::to_string(graph_cost));
  if (!(worst_r <= 1e-9)) fail("native residuals differ from the factors' by " + std::to_string(worst_r));
  if (!(worst_j <= 1e-5)) fail("native Jacobians differ from central differences by " + std::to_string(worst_j));
  return log.str();
}

// Both solvers from the same start must agree before anything is timed: the native cost
// functions at the start, then every Ceres solve against imgiv's.
std::string checkSolves(Fixture& f) {
  std::ostringstream log;
  log << std::setprecision(3);
  const double imgiv_cost = f.imgiv.gaussNewton();
  const Values& xi = f.imgiv.values();
  log << checkNativeCostFunctions(f);
  for (auto [costs, type] : {std::pair{CeresCosts::kAdapter, ceres::DENSE_SCHUR},
                             std::pair{CeresCosts::kAdapter, ceres::SPARSE_NORMAL_CHOLESKY},
                             std::pair{CeresCosts::kNative, ceres::DENSE_SCHUR},
                             std::pair{CeresCosts::kNative, ceres::SPARSE_NORMAL_CHOLESKY}}) {
    const ceres::Solver::Summary s = ceresSolve(f, type, 1, costs);
    CeresWindow& cw = f.of(costs);
    const std::string name = std::string(costs == CeresCosts::kNative ? "native " : "adapter ") +
                             (type == ceres::DENSE_SCHUR ? "DENSE_SCHUR" : "SPARSE_NORMAL_CHOLESKY");
    if (s.iterations.size() != static_cast<std::size_t>(f.imgiv.iterations()) + 1)
      fail(name + ": Ceres ran " + std::to_string(s.iterations.size() - 1) + " iterations (" +
           s.message + ")");
    for (const auto& it : s.iterations)
      if (!it.step_is_successful) fail(name + ": an unsuccessful Ceres step");
    const double ceres_cost = f.window.graph.error(cw.values());
    const double dcost = std::abs(ceres_cost - imgiv_cost) / imgiv_cost;
    const Values xc = cw.values();
    double worst = 0;
    Key worst_key = 0;
    for (Key k : f.window.graph.keys()) {
      const Eigen::VectorXd d = xi.localCoordinates(k, xc);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(d.size());
      if (f.window.kinds.at(k) != VariableKind::kRot3) {
        // x itself (a vector variable's coordinates) from the Ceres parameter storage.
        const double* p = cw.block(k);
        x = Eigen::Map<const Eigen::VectorXd>(p, d.size());
      }
      const double rel = d.norm() / std::max(1.0, x.norm());
      if (rel > worst) worst = rel, worst_key = k;
    }
    log << name << ": cost imgiv " << std::setprecision(10) << imgiv_cost << ", Ceres " << ceres_cost
        << std::setprecision(3) << " (relative difference " << dcost << "), largest variable difference "
        << worst << " (" << keyToString(worst_key) << ", relative to max(1, |x|)); Ceres' own final cost "
        << std::setprecision(10) << s.final_cost << "\n";
    if (!(dcost <= 1e-6)) fail(name + ": costs differ by " + std::to_string(dcost));
    if (!(worst <= 1e-6)) fail(name + ": " + keyToString(worst_key) + " differs by " + std::to_string(worst));
  }
  return log.str();
}

// The solves, then the integrity quantities at the solution: Ceres' covariance, Eigen's
// leverages, imgiv's.
std::string checkAgreement(Fixture& f) {
  std::ostringstream log;
  log << checkSolves(f) << std::setprecision(3);
  f.imgiv.prepareIntegrity();
  integrity::EpochIntegrity ei;
  f.imgiv.integrity(&ei);
  Marginals marginals(f.imgiv.system(), f.imgiv.selectedInverse());
  const Eigen::MatrixXd P_imgiv = marginals.marginalCovariance(f.window.newest_position);
  const Eigen::VectorXd h_imgiv = marginals.leverages();
  const Eigen::Matrix3d P_qr = ceresCovariance(f, ceres::SPARSE_QR, 1);
  const Eigen::Matrix3d P_svd = ceresCovariance(f, ceres::DENSE_SVD, 1);
  const EigenIntegrity e = eigenIntegrity(f, EigenAlgebra::kSimplicialLDLT, 1);
  const EigenIntegrity ed = eigenIntegrity(f, EigenAlgebra::kDenseLLT, 1);
  auto relP = [&](const Eigen::Matrix3d& P) { return (P - P_imgiv).norm() / P_imgiv.norm(); };
  // The hat rows' rows order: imgiv's system rows are factor after factor in handle order, as
  // the Ceres residual blocks were added.
  integrity::FusedAnalysis fa(marginals, f.imgiv.G());
  const double dK = (fa.hatRows() - e.K).norm() / fa.hatRows().norm();
  const double dh = (h_imgiv - e.h).cwiseAbs().maxCoeff();
  const double dhd = (h_imgiv - ed.h).cwiseAbs().maxCoeff();
  log << "newest-position covariance vs imgiv: SPARSE_QR " << relP(P_qr) << ", DENSE_SVD " << relP(P_svd)
      << ", Eigen SimplicialLDLT " << relP(e.P) << ", dense LLT " << relP(ed.P) << " (relative, Frobenius)\n"
      << "hat rows vs imgiv " << dK << " (relative); leverages max |Δh| SimplicialLDLT " << dh << ", dense " << dhd
      << " (Σh = " << h_imgiv.sum() << " = unknowns " << f.imgiv.system().dimension() << ")\n"
      << "imgiv HPEB " << ei.levels.hpeb << " m, VPEB " << ei.levels.vpeb << " m, σ_E,N,U "
      << ei.covariance.diagonal().cwiseSqrt().transpose() << " m\n";
  // The shortcut's PEB: |K_qm| / r_m is unbounded for rows the states absorb almost entirely
  // (r_m ≈ 0, as some IMU rows here), and its PEB then is no bound at all.
  integrity::ProtectionLevels bounds_pl;
  f.imgiv.integrityWithSlopeBounds(&bounds_pl);
  log << "slope-bounds shortcut: HPEB " << bounds_pl.hpeb << " m, VPEB " << bounds_pl.vpeb << " m"
      << (std::isfinite(bounds_pl.hpeb) ? "" : " (not a usable PEB on this window: the targets are judged on the exact variant)")
      << "\n";
  for (std::size_t i = 0; i < ei.tests.size(); ++i)
    log << "  block " << toString(ei.tests[i].block) << ": " << ei.tests[i].rows.size() << " rows, dof "
        << ei.tests[i].dof << ", statistic " << ei.tests[i].statistic << " (threshold " << ei.tests[i].threshold
        << (ei.tests[i].failed ? ", FAILED" : ", passed") << "), max slope " << ei.terms[i].max_slope.transpose()
        << ", λ_a " << ei.terms[i].lambda_a << "\n";
  for (double d : {relP(P_qr), relP(P_svd), relP(e.P), relP(ed.P), dK})
    if (!(d <= 1e-6)) fail("covariance or hat rows differ by " + std::to_string(d));
  if (!(dh <= 1e-6) || !(dhd <= 1e-6)) fail("leverages differ by " + std::to_string(std::max(dh, dhd)));
  return log.str();
}

// --- Google Benchmarks ---
void BM_Imgiv_GaussNewton4(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.imgiv.gaussNewton());
}
void BM_Ceres_GaussNewton4(benchmark::State& state) {
  Fixture& f = fixture();
  const auto type = static_cast<ceres::LinearSolverType>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const auto costs = static_cast<CeresCosts>(state.range(2));
  for (auto _ : state) benchmark::DoNotOptimize(ceresSolve(f, type, threads, costs).final_cost);
}
void BM_Imgiv_Integrity(benchmark::State& state) {
  Fixture& f = fixture();
  f.imgiv.gaussNewton();
  f.imgiv.prepareIntegrity();
  for (auto _ : state) benchmark::DoNotOptimize(f.imgiv.integrity());
}
void BM_Imgiv_IntegrityWithRelinearization(benchmark::State& state) {
  Fixture& f = fixture();
  f.imgiv.gaussNewton();
  for (auto _ : state) {
    f.imgiv.prepareIntegrity();
    benchmark::DoNotOptimize(f.imgiv.integrity());
  }
}
void BM_Imgiv_IntegritySlopeBounds(benchmark::State& state) {
  Fixture& f = fixture();
  f.imgiv.gaussNewton();
  f.imgiv.prepareIntegrity();
  for (auto _ : state) benchmark::DoNotOptimize(f.imgiv.integrityWithSlopeBounds());
}
void solvedCeres(Fixture& f) { ceresSolve(f, ceres::DENSE_SCHUR, 1); }
void BM_Ceres_Covariance(benchmark::State& state) {
  Fixture& f = fixture();
  solvedCeres(f);
  const auto type = static_cast<ceres::CovarianceAlgorithmType>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ceresCovariance(f, type, static_cast<int>(state.range(1)))(0, 0));
}
void BM_Eigen_HatRowsLeverages(benchmark::State& state) {
  Fixture& f = fixture();
  solvedCeres(f);
  const auto algebra = static_cast<EigenAlgebra>(state.range(0));
  for (auto _ : state)
    benchmark::DoNotOptimize(eigenIntegrity(f, algebra, static_cast<int>(state.range(1))).h.data());
}

// The 4-iteration solves on the estimator's recorded window.
void BM_EstimatorWindow_Imgiv_GaussNewton4(benchmark::State& state) {
  Fixture& f = estimatorFixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.imgiv.gaussNewton());
}
void BM_EstimatorWindow_Ceres_GaussNewton4(benchmark::State& state) {
  Fixture& f = estimatorFixture();
  const auto type = static_cast<ceres::LinearSolverType>(state.range(0));
  const auto costs = static_cast<CeresCosts>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(ceresSolve(f, type, 1, costs).final_cost);
}

BENCHMARK(BM_Imgiv_GaussNewton4)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_EstimatorWindow_Imgiv_GaussNewton4)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_EstimatorWindow_Ceres_GaussNewton4)
    ->ArgsProduct({{ceres::DENSE_SCHUR, ceres::SPARSE_NORMAL_CHOLESKY},
                   {static_cast<int>(CeresCosts::kAdapter), static_cast<int>(CeresCosts::kNative)}})
    ->ArgNames({"solver", "native"})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Ceres_GaussNewton4)
    ->ArgsProduct({{ceres::DENSE_SCHUR, ceres::SPARSE_NORMAL_CHOLESKY},
                   {1, 2},
                   {static_cast<int>(CeresCosts::kAdapter), static_cast<int>(CeresCosts::kNative)}})
    ->ArgNames({"solver", "threads", "native"})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Imgiv_Integrity)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Imgiv_IntegrityWithRelinearization)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Imgiv_IntegritySlopeBounds)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();
BENCHMARK(BM_Ceres_Covariance)
    ->Args({ceres::SPARSE_QR, 1})
    ->Args({ceres::SPARSE_QR, 2})
    ->Args({ceres::DENSE_SVD, 1})
    ->ArgNames({"algorithm", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Eigen_HatRowsLeverages)
    ->ArgsProduct({{static_cast<int>(EigenAlgebra::kSimplicialLDLT), static_cast<int>(EigenAlgebra::kDenseLLT)}, {1}})
    ->ArgNames({"dense", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();

std::string ms(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3) << 1e3 * s;
  return o.str();
}
std::string ratio(double r) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << r << "×";
  return o.str();
}

// The compared stages in turn, round after round; process CPU time (robust to other jobs on a
// shared machine) and wall-clock time.
std::string interleaved(Fixture& f, int rounds) {
  using Clock = std::chrono::steady_clock;
  enum { kGn, kRelin, kInteg, kBounds, kDenseSchur, kNativeDenseSchur, kNativeSparse, kCov, kLev, kStages };
  std::vector<double> cpu[kStages], wall[kStages];
  std::vector<double> ceres_jac, ceres_lin, native_jac, native_lin, native_pre, native_res, native_total;
  for (int r = 0; r < rounds; ++r) {
    double c0 = cpuSeconds();
    auto w0 = Clock::now();
    auto lap = [&](int stage) {
      const double c1 = cpuSeconds();
      const auto w1 = Clock::now();
      cpu[stage].push_back(c1 - c0);
      wall[stage].push_back(seconds(w0, w1));
      c0 = c1;
      w0 = w1;
    };
    f.imgiv.gaussNewton();
    lap(kGn);
    f.imgiv.prepareIntegrity();
    lap(kRelin);
    benchmark::DoNotOptimize(f.imgiv.integrity());
    lap(kInteg);
    benchmark::DoNotOptimize(f.imgiv.integrityWithSlopeBounds());
    lap(kBounds);
    const ceres::Solver::Summary s = ceresSolve(f, ceres::DENSE_SCHUR, 1);
    lap(kDenseSchur);
    const ceres::Solver::Summary sn = ceresSolve(f, ceres::DENSE_SCHUR, 1, CeresCosts::kNative);
    lap(kNativeDenseSchur);
    benchmark::DoNotOptimize(ceresSolve(f, ceres::SPARSE_NORMAL_CHOLESKY, 1, CeresCosts::kNative).final_cost);
    lap(kNativeSparse);
    benchmark::DoNotOptimize(ceresCovariance(f, ceres::SPARSE_QR, 1)(0, 0));
    lap(kCov);
    benchmark::DoNotOptimize(eigenIntegrity(f, EigenAlgebra::kSimplicialLDLT, 1).h.data());
    lap(kLev);
    ceres_jac.push_back(s.jacobian_evaluation_time_in_seconds);
    ceres_lin.push_back(s.linear_solver_time_in_seconds);
    native_jac.push_back(sn.jacobian_evaluation_time_in_seconds);
    native_lin.push_back(sn.linear_solver_time_in_seconds);
    native_pre.push_back(sn.preprocessor_time_in_seconds);
    native_res.push_back(sn.residual_evaluation_time_in_seconds);
    native_total.push_back(sn.total_time_in_seconds);
  }
  std::ostringstream o;
  o << "\n#### Interleaved rounds (" << rounds << " rounds running the compared stages in turn, 1 thread, medians)\n\n"
    << "| stage | CPU [ms] | wall [ms] |\n|---|---|---|\n";
  const char* names[kStages] = {"imgiv: Gauss-Newton 4 it.",
                                "imgiv: relinearization + factorization at the solution",
                                "imgiv: integrity (exact max slopes, evaluateFused)",
                                "imgiv: integrity (slope bounds, no solves)",
                                "Ceres, adapter: DENSE_SCHUR 4 it.",
                                "Ceres, native cost functions: DENSE_SCHUR 4 it.",
                                "Ceres, native cost functions: SPARSE_NORMAL_CHOLESKY 4 it.",
                                "Ceres: Covariance SPARSE_QR (newest position)",
                                "Eigen on Ceres' Jacobian: hat rows + leverages (SimplicialLDLT)"};
  double mc[kStages], mw[kStages];
  for (int i = 0; i < kStages; ++i) {
    mc[i] = median(cpu[i]);
    mw[i] = median(wall[i]);
    o << "| " << names[i] << " | " << ms(mc[i]) << " | " << ms(mw[i]) << " |\n";
  }
  const double solve_ratio = mc[kNativeDenseSchur] / mc[kGn];
  const double ceres_int = mc[kCov] + mc[kLev];
  const double int_exact = mc[kRelin] + mc[kInteg], int_bounds = mc[kRelin] + mc[kBounds];
  o << "\nCeres' Summary (wall-clock medians per 4-iteration DENSE_SCHUR solve): Jacobian evaluation "
    << ms(median(native_jac)) << " ms native, " << ms(median(ceres_jac)) << " ms adapter; linear solver "
    << ms(median(native_lin)) << " ms native, " << ms(median(ceres_lin)) << " ms adapter; native: preprocessor "
    << ms(median(native_pre)) << " ms, residual evaluation " << ms(median(native_res)) << " ms, total "
    << ms(median(native_total)) << " ms.\n\n"
    << "Targets (CPU medians of these rounds):\n\n"
    << "* solve: Ceres DENSE_SCHUR with native cost functions / imgiv = " << ratio(solve_ratio)
    << (solve_ratio >= 2 ? " (target ≥ 2×: **met**)" : " (target ≥ 2×: **missed**)")
    << "; native SPARSE_NORMAL_CHOLESKY / imgiv = " << ratio(mc[kNativeSparse] / mc[kGn])
    << "; the adapter's DENSE_SCHUR / imgiv = " << ratio(mc[kDenseSchur] / mc[kGn])
    << " (not the fair line: its cost functions copy into imgiv Values at every evaluation)\n"
    << "* integrity: (Covariance SPARSE_QR + Eigen hat rows/leverages) / imgiv (relinearization + factorization + "
       "integrity, exact max slopes) = "
    << ratio(ceres_int / int_exact) << "; reusing the solver's last factorization: " << ratio(ceres_int / mc[kInteg])
    << " (target ≥ 20×: " << (ceres_int / mc[kInteg] >= 20 ? "**met**" : "**missed**")
    << "). The slope-bounds shortcut: " << ratio(ceres_int / int_bounds) << ", " << ratio(ceres_int / mc[kBounds])
    << " without the relinearization, but its PEB is only informative where every test row keeps some redundancy "
       "(see the agreement log above)\n"
    << "* integrity / own solve = " << std::setprecision(3) << mc[kInteg] / mc[kGn]
    << " with the exact max slopes (without relinearization; target ≤ 0.30: "
    << (mc[kInteg] / mc[kGn] <= 0.3 ? "**met**" : "**missed**") << "); the shortcut " << mc[kBounds] / mc[kGn] << "\n";
  return o.str();
}

// The columns of DENSE_SCHUR's reduced system: the tangent sizes of every variable but the landmarks.
int schurColumns(const Fixture& f) {
  int n = 0;
  for (const auto& [k, kind] : f.window.kinds)
    if (f.window.ordering.groupOf(k) != 0) n += tangentSize(kind);
  return n;
}

// The estimator's window: the 4-iteration solves from Google Benchmark's medians and from
// interleaved rounds, with the check's log.
std::string estimatorWindowSection(Fixture& f, const std::string& check, const MedianCollector& reporter,
                                   int rounds) {
  auto key = [](ceres::LinearSolverType type, CeresCosts costs) {
    return "BM_EstimatorWindow_Ceres_GaussNewton4/solver:" + std::to_string(type) +
           "/native:" + std::to_string(static_cast<int>(costs));
  };
  auto at = [](const std::map<std::string, double>& m, const std::string& k) { return m.count(k) ? m.at(k) : 0.0; };
  const std::string gn = "BM_EstimatorWindow_Imgiv_GaussNewton4";
  std::ostringstream o;
  o << "\n### imgiv vs Ceres " << CERES_VERSION_STRING << " on the estimator's recorded window (GNSS error states on)\n\n"
    << "Window (benchmarks/window/estimator_window.h: the estimator's 40th steady keyframe on the sports field, "
    << "seed 1, integrity off): " << f.window.describe() << ".\n\n```\n" << check << "```\n\n"
    << "Google Benchmark medians of 11, 1 thread (imgiv's 4 Gauss-Newton iterations against Ceres' 4):\n\n"
    << "| Ceres solve | imgiv CPU [ms] | Ceres CPU [ms] | Ceres / imgiv CPU | imgiv wall [ms] | Ceres wall [ms] | "
       "Ceres / imgiv wall |\n|---|---|---|---|---|---|---|\n";
  const double ic = at(reporter.cpu_medians, gn), iw = at(reporter.medians, gn);
  for (auto [costs, type] : {std::pair{CeresCosts::kNative, ceres::DENSE_SCHUR},
                             std::pair{CeresCosts::kNative, ceres::SPARSE_NORMAL_CHOLESKY},
                             std::pair{CeresCosts::kAdapter, ceres::DENSE_SCHUR},
                             std::pair{CeresCosts::kAdapter, ceres::SPARSE_NORMAL_CHOLESKY}}) {
    const double cc = at(reporter.cpu_medians, key(type, costs)), cw = at(reporter.medians, key(type, costs));
    o << "| " << (costs == CeresCosts::kNative ? "native " : "adapter ")
      << (type == ceres::DENSE_SCHUR ? "DENSE_SCHUR" : "SPARSE_NORMAL_CHOLESKY") << " | " << ms(ic) << " | " << ms(cc)
      << " | " << (ic > 0 && cc > 0 ? ratio(cc / ic) : "") << " | " << ms(iw) << " | " << ms(cw) << " | "
      << (iw > 0 && cw > 0 ? ratio(cw / iw) : "") << " |\n";
  }
  // Interleaved rounds: the same solves in turn, CPU medians (robust to load that comes and goes).
  std::vector<double> t[5], native_jac, native_lin;
  for (int r = 0; r < rounds; ++r) {
    double c0 = cpuSeconds();
    auto lap = [&](int i) {
      const double c1 = cpuSeconds();
      t[i].push_back(c1 - c0);
      c0 = c1;
    };
    f.imgiv.gaussNewton();
    lap(0);
    const ceres::Solver::Summary sn = ceresSolve(f, ceres::DENSE_SCHUR, 1, CeresCosts::kNative);
    lap(1);
    native_jac.push_back(sn.jacobian_evaluation_time_in_seconds);
    native_lin.push_back(sn.linear_solver_time_in_seconds);
    ceresSolve(f, ceres::SPARSE_NORMAL_CHOLESKY, 1, CeresCosts::kNative);
    lap(2);
    ceresSolve(f, ceres::DENSE_SCHUR, 1, CeresCosts::kAdapter);
    lap(3);
    ceresSolve(f, ceres::SPARSE_NORMAL_CHOLESKY, 1, CeresCosts::kAdapter);
    lap(4);
  }
  double m[5];
  for (int i = 0; i < 5; ++i) m[i] = median(t[i]);
  o << "\nInterleaved rounds (" << rounds << ", CPU medians, ms): imgiv " << ms(m[0]) << "; native DENSE_SCHUR "
    << ms(m[1]) << " (" << ratio(m[1] / m[0]) << "), native SPARSE_NORMAL_CHOLESKY " << ms(m[2]) << " ("
    << ratio(m[2] / m[0]) << "); adapter DENSE_SCHUR " << ms(m[3]) << " (" << ratio(m[3] / m[0])
    << "), adapter SPARSE_NORMAL_CHOLESKY " << ms(m[4]) << " (" << ratio(m[4] / m[0]) << "). Ceres' Summary of the "
    << "native DENSE_SCHUR solve (wall medians): Jacobian evaluation " << ms(median(native_jac)) << " ms, linear solver "
    << ms(median(native_lin)) << " ms (its reduced system, dense, has the " << schurColumns(f)
    << " tangent columns left after the landmarks).\n\n"
    << "Target (4-iteration solve ≥ 2× native DENSE_SCHUR on the estimator's window): "
    << ratio(m[1] / m[0]) << " in the interleaved rounds, "
    << (ic > 0 ? ratio(at(reporter.cpu_medians, key(ceres::DENSE_SCHUR, CeresCosts::kNative)) / ic) : "?")
    << " in the Google Benchmark medians → " << (m[1] / m[0] >= 2 ? "**met**" : "**missed**") << ".\n";
  return o.str();
}

// The compared stages as the window grows: CPU medians of interleaved rounds, with the
// fitted exponents, after checking that both solvers still agree.
std::string scaling() {
  struct Sweep {
    const char* name;
    std::vector<int> sizes;
    void (*set)(WindowSpec&, int);
  };
  const std::vector<Sweep> sweeps = {
      {"keyframes", {5, 10, 20, 40}, [](WindowSpec& s, int n) { s.keyframes = n; }},
      {"features", {50, 150, 600, 1000}, [](WindowSpec& s, int n) { s.features = n; }},
  };
  std::ostringstream o;
  for (const Sweep& sw : sweeps) {
    o << "\n#### imgiv and Ceres as " << sw.name
      << " grow (CPU medians of interleaved rounds, 1 thread, ms)\n\n| " << sw.name
      << " | unknowns | rows | imgiv GN 4 | Ceres native DENSE_SCHUR 4 | ratio | Ceres adapter DENSE_SCHUR 4 | ratio | "
         "imgiv integrity (bounds) | imgiv integrity (exact) | Ceres Covariance SPARSE_QR + Eigen | ratio to exact | "
         "ratio to bounds |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> x, a, b, c, d, e, nb;
    for (int n : sw.sizes) {
      WindowSpec spec;
      sw.set(spec, n);
      auto f = std::make_unique<Fixture>(spec);
      const double ci = f->imgiv.gaussNewton();
      ceresSolve(*f, ceres::DENSE_SCHUR, 1);
      const double cc = f->window.graph.error(f->ceres.values());
      if (!(std::abs(ci - cc) <= 1e-6 * ci)) fail(std::string(sw.name) + " " + std::to_string(n) + ": costs differ");
      ceresSolve(*f, ceres::DENSE_SCHUR, 1, CeresCosts::kNative);
      const double cn = f->window.graph.error(f->native.values());
      if (!(std::abs(ci - cn) <= 1e-6 * ci))
        fail(std::string(sw.name) + " " + std::to_string(n) + ": native costs differ");
      f->imgiv.prepareIntegrity();
      std::vector<double> gn, ds, nds, bounds, exact, cov;
      const double start = cpuSeconds();
      for (int r = 0; r < 31; ++r) {
        double t0 = cpuSeconds();
        f->imgiv.gaussNewton();
        double t1 = cpuSeconds();
        ceresSolve(*f, ceres::DENSE_SCHUR, 1);
        const double t1n = cpuSeconds();
        ceresSolve(*f, ceres::DENSE_SCHUR, 1, CeresCosts::kNative);
        double t2 = cpuSeconds();
        f->imgiv.prepareIntegrity();
        double t3 = cpuSeconds();
        benchmark::DoNotOptimize(f->imgiv.integrityWithSlopeBounds());
        double t4 = cpuSeconds();
        benchmark::DoNotOptimize(f->imgiv.integrity());
        double t5 = cpuSeconds();
        benchmark::DoNotOptimize(ceresCovariance(*f, ceres::SPARSE_QR, 1)(0, 0));
        benchmark::DoNotOptimize(eigenIntegrity(*f, EigenAlgebra::kSimplicialLDLT, 1).h.data());
        double t6 = cpuSeconds();
        gn.push_back(t1 - t0);
        ds.push_back(t1n - t1);
        nds.push_back(t2 - t1n);
        bounds.push_back(t4 - t3);
        exact.push_back(t5 - t4);
        cov.push_back(t6 - t5);
        if (r >= 4 && cpuSeconds() - start > 4.0) break;
      }
      x.push_back(n);
      a.push_back(median(gn));
      b.push_back(median(ds));
      nb.push_back(median(nds));
      c.push_back(median(bounds));
      d.push_back(median(exact));
      e.push_back(median(cov));
      o << "| " << n << " | " << f->window.unknowns() << " | " << f->window.rows() << " | " << ms(a.back()) << " | "
        << ms(nb.back()) << " | " << ratio(nb.back() / a.back()) << " | " << ms(b.back()) << " | "
        << ratio(b.back() / a.back()) << " | " << ms(c.back()) << " | " << ms(d.back())
        << " | " << ms(e.back()) << " | " << ratio(e.back() / d.back()) << " | " << ratio(e.back() / c.back()) << " |\n";
      std::cout << "ceres scaling " << sw.name << " = " << n << " done\n" << std::flush;
    }
    auto ex = [&](const std::vector<double>& y) {
      std::ostringstream t;
      t << std::fixed << std::setprecision(2) << growthExponent(x, y);
      return t.str();
    };
    o << "| **exponent** | | | " << ex(a) << " | " << ex(nb) << " | | " << ex(b) << " | | " << ex(c) << " | " << ex(d) << " | " << ex(e)
      << " | | |\n";
  }
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  const std::string markdown = takeOption(args, "markdown");
  const bool check_only = takeFlag(args, "check-only");
  const bool with_scaling = !takeFlag(args, "no-scaling");
  std::string reps = "--benchmark_repetitions=11", aggregates = "--benchmark_report_aggregates_only=true";
  args.push_back(reps.data());
  args.push_back(aggregates.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  Fixture& f = fixture();
  std::cout << "reference window: " << f.window.describe() << "\n";
  const std::string check = checkAgreement(f);
  std::cout << check << "agreement check passed (cost and estimates ≤ 1e-6 relative)\n" << std::flush;
  Fixture& est = estimatorFixture();
  std::cout << "estimator's window: " << est.window.describe() << "\n";
  const std::string est_check = checkSolves(est);
  std::cout << est_check << "estimator's window: agreement check passed (cost and estimates ≤ 1e-6 relative)\n"
            << std::flush;
  if (check_only) return 0;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& m = reporter.medians;
  auto get = [&](const std::string& k) { return m.count(k) ? m.at(k) : 0.0; };
  auto solveKey = [](ceres::LinearSolverType type, int threads, CeresCosts costs) {
    return "BM_Ceres_GaussNewton4/solver:" + std::to_string(type) + "/threads:" + std::to_string(threads) +
           "/native:" + std::to_string(static_cast<int>(costs));
  };
  const std::string ds1 = solveKey(ceres::DENSE_SCHUR, 1, CeresCosts::kAdapter);
  const std::string ds2 = solveKey(ceres::DENSE_SCHUR, 2, CeresCosts::kAdapter);
  const std::string sn1 = solveKey(ceres::SPARSE_NORMAL_CHOLESKY, 1, CeresCosts::kAdapter);
  const std::string sn2 = solveKey(ceres::SPARSE_NORMAL_CHOLESKY, 2, CeresCosts::kAdapter);
  const std::string nds1 = solveKey(ceres::DENSE_SCHUR, 1, CeresCosts::kNative);
  const std::string nds2 = solveKey(ceres::DENSE_SCHUR, 2, CeresCosts::kNative);
  const std::string nsn1 = solveKey(ceres::SPARSE_NORMAL_CHOLESKY, 1, CeresCosts::kNative);
  const std::string nsn2 = solveKey(ceres::SPARSE_NORMAL_CHOLESKY, 2, CeresCosts::kNative);
  const std::string qr1 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::SPARSE_QR) + "/threads:1";
  const std::string qr2 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::SPARSE_QR) + "/threads:2";
  const std::string svd1 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::DENSE_SVD) + "/threads:1";
  const std::string lev = "BM_Eigen_HatRowsLeverages/dense:0/threads:1";
  const std::string levd = "BM_Eigen_HatRowsLeverages/dense:1/threads:1";
  const auto& c = reporter.cpu_medians;
  auto getc = [&](const std::string& k) { return c.count(k) ? c.at(k) : 0.0; };
  std::ostringstream md;
  md << "\n### imgiv vs Ceres " << CERES_VERSION_STRING
     << " on the reference window (Google Benchmark medians of 11, one run)\n\n"
     << "Window: " << f.window.describe() << ".\n\n```\n" << check << "```\n\n"
     << "CPU = process CPU time (all threads), the figure to compare on a loaded machine; wall = elapsed.\n\n"
     << "| stage | imgiv CPU [ms] | imgiv wall [ms] | Ceres CPU [ms] | Ceres wall [ms] | Ceres / imgiv CPU | wall |\n"
     << "|---|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& label, std::vector<std::string> ik, std::vector<std::string> ck) {
    double ic = 0, iw = 0, cc = 0, cw = 0;
    for (const auto& k : ik) ic += getc(k), iw += get(k);
    for (const auto& k : ck) cc += getc(k), cw += get(k);
    md << "| " << label << " | " << ms(ic) << " | " << ms(iw) << " | " << ms(cc) << " | " << ms(cw) << " | "
       << (ic > 0 && cc > 0 ? ratio(cc / ic) : "") << " | " << (iw > 0 && cw > 0 ? ratio(cw / iw) : "") << " |\n";
  };
  const std::string gn = "BM_Imgiv_GaussNewton4", integ = "BM_Imgiv_Integrity",
                    integr = "BM_Imgiv_IntegrityWithRelinearization", bounds = "BM_Imgiv_IntegritySlopeBounds";
  row("solve, 4 GN it.: native DENSE_SCHUR, 1 thread", {gn}, {nds1});
  row("solve, 4 GN it.: native DENSE_SCHUR, 2 threads (imgiv 1)", {gn}, {nds2});
  row("solve, 4 GN it.: native SPARSE_NORMAL_CHOLESKY, 1 thread", {gn}, {nsn1});
  row("solve, 4 GN it.: native SPARSE_NORMAL_CHOLESKY, 2 threads (imgiv 1)", {gn}, {nsn2});
  row("solve, 4 GN it.: adapter DENSE_SCHUR, 1 thread", {gn}, {ds1});
  row("solve, 4 GN it.: adapter DENSE_SCHUR, 2 threads (imgiv 1)", {gn}, {ds2});
  row("solve, 4 GN it.: adapter SPARSE_NORMAL_CHOLESKY, 1 thread", {gn}, {sn1});
  row("solve, 4 GN it.: adapter SPARSE_NORMAL_CHOLESKY, 2 threads (imgiv 1)", {gn}, {sn2});
  row("newest-position covariance: imgiv whole integrity stage (exact slopes) vs Covariance SPARSE_QR, 1 thread",
      {integ}, {qr1});
  row("… vs Covariance SPARSE_QR, 2 threads", {integ}, {qr2});
  row("… vs Covariance DENSE_SVD, 1 thread", {integ}, {svd1});
  row("hat rows + leverages: imgiv whole integrity stage vs Eigen SimplicialLDLT on Ceres' Jacobian", {integ}, {lev});
  row("… vs Eigen dense LLT on Ceres' Jacobian", {integ}, {levd});
  row("integrity, imgiv exact slopes (+ tests, PEB) vs Covariance SPARSE_QR + Eigen SimplicialLDLT", {integ},
      {qr1, lev});
  row("integrity, imgiv slope bounds (+ tests, PEB) vs the same", {bounds}, {qr1, lev});
  row("integrity incl. imgiv's relinearization + factorization (exact slopes) vs the same", {integr}, {qr1, lev});
  row("total: solve + integrity incl. relin. (exact) vs native DENSE_SCHUR + SPARSE_QR + SimplicialLDLT",
      {gn, integr}, {nds1, qr1, lev});
  md << interleaved(f, 51);
  md << estimatorWindowSection(est, est_check, reporter, 21);
  if (with_scaling) md << scaling();
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream out(markdown, std::ios::app);
    out << md.str();
  }
  benchmark::Shutdown();
  return 0;
}
