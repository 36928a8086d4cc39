// imgiv against Ceres 2.1 on the same reference window (issue 9), in one run:
//  * solve: 4 Gauss-Newton iterations from the same initial values; imgiv (CHOLMOD LDLᵀ,
//    symbolic analysis reused, landmarks eliminated first) against Ceres' Levenberg-Marquardt
//    with a 1e16 trust region (an undamped GN step to 1e-16) and DENSE_SCHUR or
//    SPARSE_NORMAL_CHOLESKY, the same factor code wrapped as ceres::CostFunctions
//    (imgiv_ceres_adapter.h), 1 and 2 threads;
//  * integrity: imgiv's selected inverse, newest-position covariance, hat rows, all
//    leverages, block tests and PEB (integrity/ API), against what a Ceres user has:
//    ceres::Covariance of the newest position (SPARSE_QR, DENSE_SVD) plus the hat rows and
//    leverages from Ceres' Jacobian (Problem::Evaluate → CRS) with Eigen (SimplicialLDLT on
//    JᵀJ, or dense LLT) — without the tests and PEB, which Ceres has no counterpart for;
//  * before any timing, both must reach the same solution (cost and every variable to
//    1e-6 relative), the Ceres-side covariance and leverages must match imgiv's; otherwise
//    the program aborts with exit code 2.
// The ratios Ceres / imgiv are taken from Google Benchmark medians of this run, and again from
// rounds that run the compared stages in turn (robust to load that comes and goes).
// Options: --markdown=FILE appends the table to FILE; --check-only runs the checks and exits.
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include "bench_report.h"
#include "imgiv_ceres_adapter.h"
#include "imgiv_stages.h"
#include "reference_window.h"

using namespace imgiv;
using namespace imgiv::bench;

namespace {

using SpMat = Eigen::SparseMatrix<double>;

struct Fixture {
  ReferenceWindow window = buildReferenceWindow();
  ImgivStages imgiv{window};
  CeresWindow ceres{window};
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

ceres::Solver::Options solverOptions(const Fixture& f, ceres::LinearSolverType type, int threads) {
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
  if (type == ceres::DENSE_SCHUR) o.linear_solver_ordering = f.ceres.schurOrdering();
  return o;
}

ceres::Solver::Summary ceresSolve(Fixture& f, ceres::LinearSolverType type, int threads) {
  f.ceres.reset();
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(f, type, threads), &f.ceres.problem(), &summary);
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

// Both solvers from the same start must agree before anything is timed.
std::string checkAgreement(Fixture& f) {
  std::ostringstream log;
  log << std::setprecision(3);
  const double imgiv_cost = f.imgiv.gaussNewton();
  const Values& xi = f.imgiv.values();
  for (auto type : {ceres::DENSE_SCHUR, ceres::SPARSE_NORMAL_CHOLESKY}) {
    const ceres::Solver::Summary s = ceresSolve(f, type, 1);
    const char* name = type == ceres::DENSE_SCHUR ? "DENSE_SCHUR" : "SPARSE_NORMAL_CHOLESKY";
    if (s.iterations.size() != static_cast<std::size_t>(f.imgiv.iterations()) + 1)
      fail(std::string(name) + ": Ceres ran " + std::to_string(s.iterations.size() - 1) + " iterations (" +
           s.message + ")");
    for (const auto& it : s.iterations)
      if (!it.step_is_successful) fail(std::string(name) + ": an unsuccessful Ceres step");
    const double ceres_cost = f.window.graph.error(f.ceres.values());
    const double dcost = std::abs(ceres_cost - imgiv_cost) / imgiv_cost;
    const Values xc = f.ceres.values();
    double worst = 0;
    Key worst_key = 0;
    for (Key k : f.window.graph.keys()) {
      const Eigen::VectorXd d = xi.localCoordinates(k, xc);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(d.size());
      if (f.window.kinds.at(k) != VariableKind::kRot3) {
        // x itself (a vector variable's coordinates) from the Ceres parameter storage.
        const double* p = f.ceres.block(k);
        x = Eigen::Map<const Eigen::VectorXd>(p, d.size());
      }
      const double rel = d.norm() / std::max(1.0, x.norm());
      if (rel > worst) worst = rel, worst_key = k;
    }
    log << name << ": cost imgiv " << std::setprecision(10) << imgiv_cost << ", Ceres " << ceres_cost
        << std::setprecision(3) << " (relative difference " << dcost << "), largest variable difference "
        << worst << " (" << keyToString(worst_key) << ", relative to max(1, |x|)); Ceres' own final cost "
        << std::setprecision(10) << s.final_cost << "\n";
    if (!(dcost <= 1e-6)) fail(std::string(name) + ": costs differ by " + std::to_string(dcost));
    if (!(worst <= 1e-6)) fail(std::string(name) + ": " + keyToString(worst_key) + " differs by " + std::to_string(worst));
  }
  // Integrity quantities at the solution: Ceres' covariance, Eigen's leverages, imgiv's.
  f.imgiv.prepareIntegrity();
  integrity::EpochIntegrity ei;
  f.imgiv.integrity(&ei);
  Marginals marginals(f.imgiv.system(), f.imgiv.factorization());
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
  for (auto _ : state) benchmark::DoNotOptimize(ceresSolve(f, type, threads).final_cost);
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

BENCHMARK(BM_Imgiv_GaussNewton4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ceres_GaussNewton4)
    ->ArgsProduct({{ceres::DENSE_SCHUR, ceres::SPARSE_NORMAL_CHOLESKY}, {1, 2}})
    ->ArgNames({"solver", "threads"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Imgiv_Integrity)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Imgiv_IntegrityWithRelinearization)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Ceres_Covariance)
    ->ArgsProduct({{ceres::SPARSE_QR, ceres::DENSE_SVD}, {1, 2}})
    ->ArgNames({"algorithm", "threads"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Eigen_HatRowsLeverages)
    ->ArgsProduct({{static_cast<int>(EigenAlgebra::kSimplicialLDLT), static_cast<int>(EigenAlgebra::kDenseLLT)}, {1}})
    ->ArgNames({"dense", "threads"})
    ->Unit(benchmark::kMicrosecond);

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

// The compared stages in turn, round after round.
std::string interleaved(Fixture& f, int rounds) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> gn, ds, integ, integ_relin, cov, lev, ceres_jac, ceres_lin, ceres_total;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    f.imgiv.gaussNewton();
    const auto t1 = Clock::now();
    f.imgiv.prepareIntegrity();
    const auto t2 = Clock::now();
    benchmark::DoNotOptimize(f.imgiv.integrity());
    const auto t3 = Clock::now();
    const ceres::Solver::Summary s = ceresSolve(f, ceres::DENSE_SCHUR, 1);
    const auto t4 = Clock::now();
    benchmark::DoNotOptimize(ceresCovariance(f, ceres::SPARSE_QR, 1)(0, 0));
    const auto t5 = Clock::now();
    benchmark::DoNotOptimize(eigenIntegrity(f, EigenAlgebra::kSimplicialLDLT, 1).h.data());
    const auto t6 = Clock::now();
    gn.push_back(seconds(t0, t1));
    integ.push_back(seconds(t2, t3));
    integ_relin.push_back(seconds(t1, t3));
    ds.push_back(seconds(t3, t4));
    cov.push_back(seconds(t4, t5));
    lev.push_back(seconds(t5, t6));
    ceres_jac.push_back(s.jacobian_evaluation_time_in_seconds);
    ceres_lin.push_back(s.linear_solver_time_in_seconds);
    ceres_total.push_back(s.total_time_in_seconds);
  }
  std::ostringstream o;
  const double m_gn = median(gn), m_ds = median(ds), m_int = median(integ), m_intr = median(integ_relin);
  const double m_ceres_int = median(cov) + median(lev);
  o << "\nInterleaved rounds (" << rounds << ", 1 thread, medians): imgiv GN 4 it. " << ms(m_gn)
    << " ms, Ceres DENSE_SCHUR 4 it. " << ms(m_ds) << " ms (its Summary: Jacobian evaluation " << ms(median(ceres_jac))
    << " ms, linear solver " << ms(median(ceres_lin)) << " ms, total " << ms(median(ceres_total))
    << " ms) → ratio " << ratio(m_ds / m_gn) << (m_ds / m_gn >= 2 ? " (target ≥ 2×: met)" : " (target ≥ 2×: MISSED)")
    << ".\nimgiv integrity " << ms(m_int) << " ms (" << ms(m_intr)
    << " ms with relinearization + factorization at the solution), Ceres Covariance SPARSE_QR " << ms(median(cov))
    << " ms + Eigen hat rows/leverages " << ms(median(lev)) << " ms → ratio " << ratio(m_ceres_int / m_int) << " ("
    << ratio(m_ceres_int / m_intr) << " with relinearization)"
    << (m_ceres_int / m_int >= 20 ? " (target ≥ 20×: met)" : " (target ≥ 20×: MISSED)")
    << "; imgiv integrity / own solve = " << std::setprecision(3) << m_int / m_gn
    << (m_int / m_gn <= 0.3 ? " (target ≤ 0.30: met)" : " (target ≤ 0.30: MISSED)") << ".\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  const std::string markdown = takeOption(args, "markdown");
  const bool check_only = takeFlag(args, "check-only");
  std::string reps = "--benchmark_repetitions=11", aggregates = "--benchmark_report_aggregates_only=true";
  args.push_back(reps.data());
  args.push_back(aggregates.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  Fixture& f = fixture();
  std::cout << "reference window: " << f.window.describe() << "\n";
  const std::string check = checkAgreement(f);
  std::cout << check << "agreement check passed (cost and estimates ≤ 1e-6 relative)\n" << std::flush;
  if (check_only) return 0;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& m = reporter.medians;
  auto get = [&](const std::string& k) { return m.count(k) ? m.at(k) : 0.0; };
  const std::string ds1 = "BM_Ceres_GaussNewton4/solver:" + std::to_string(ceres::DENSE_SCHUR) + "/threads:1";
  const std::string ds2 = "BM_Ceres_GaussNewton4/solver:" + std::to_string(ceres::DENSE_SCHUR) + "/threads:2";
  const std::string sn1 =
      "BM_Ceres_GaussNewton4/solver:" + std::to_string(ceres::SPARSE_NORMAL_CHOLESKY) + "/threads:1";
  const std::string sn2 =
      "BM_Ceres_GaussNewton4/solver:" + std::to_string(ceres::SPARSE_NORMAL_CHOLESKY) + "/threads:2";
  const std::string qr1 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::SPARSE_QR) + "/threads:1";
  const std::string qr2 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::SPARSE_QR) + "/threads:2";
  const std::string svd1 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::DENSE_SVD) + "/threads:1";
  const std::string svd2 = "BM_Ceres_Covariance/algorithm:" + std::to_string(ceres::DENSE_SVD) + "/threads:2";
  const std::string lev = "BM_Eigen_HatRowsLeverages/dense:0/threads:1";
  const std::string levd = "BM_Eigen_HatRowsLeverages/dense:1/threads:1";
  const double gn = get("BM_Imgiv_GaussNewton4"), integ = get("BM_Imgiv_Integrity"),
               integr = get("BM_Imgiv_IntegrityWithRelinearization");
  std::ostringstream md;
  md << "\n### imgiv vs Ceres " << CERES_VERSION_STRING << " on the reference window (Google Benchmark medians of 11, one run)\n\n"
     << "Window: " << f.window.describe() << ".\n\n```\n" << check << "```\n\n"
     << "| stage | imgiv [ms] | Ceres [ms] | Ceres / imgiv |\n|---|---|---|---|\n";
  auto row = [&](const std::string& label, double a, double b) {
    md << "| " << label << " | " << ms(a) << " | " << ms(b) << " | " << (a > 0 && b > 0 ? ratio(b / a) : "") << " |\n";
  };
  row("solve, 4 GN it., DENSE_SCHUR, 1 thread", gn, get(ds1));
  row("solve, 4 GN it., DENSE_SCHUR, 2 threads (imgiv: 1)", gn, get(ds2));
  row("solve, 4 GN it., SPARSE_NORMAL_CHOLESKY, 1 thread", gn, get(sn1));
  row("solve, 4 GN it., SPARSE_NORMAL_CHOLESKY, 2 threads (imgiv: 1)", gn, get(sn2));
  row("newest-position covariance: Covariance SPARSE_QR, 1 thread (imgiv: whole integrity stage)", integ, get(qr1));
  row("newest-position covariance: Covariance SPARSE_QR, 2 threads", integ, get(qr2));
  row("newest-position covariance: Covariance DENSE_SVD, 1 thread", integ, get(svd1));
  row("newest-position covariance: Covariance DENSE_SVD, 2 threads", integ, get(svd2));
  row("hat rows + leverages: Eigen SimplicialLDLT on Ceres' Jacobian", integ, get(lev));
  row("hat rows + leverages: Eigen dense LLT on Ceres' Jacobian", integ, get(levd));
  row("integrity: Covariance SPARSE_QR + Eigen SimplicialLDLT (imgiv: + tests, PEB)", integ, get(qr1) + get(lev));
  row("integrity incl. imgiv's relinearization + factorization at the solution", integr, get(qr1) + get(lev));
  row("total: solve + integrity (DENSE_SCHUR, SPARSE_QR, SimplicialLDLT; imgiv incl. relin.)", gn + integr,
      get(ds1) + get(qr1) + get(lev));
  md << interleaved(f, 51);
  std::cout << md.str();
  if (!markdown.empty()) {
    std::ofstream out(markdown, std::ios::app);
    out << md.str();
  }
  benchmark::Shutdown();
  return 0;
}
