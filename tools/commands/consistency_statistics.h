#pragma once
// The statistics of `imgiv consistency`: per run (seed) the sums that the pooled figures are
// made of, and the figures of an ensemble of runs with intervals over runs.
//
// Within one run the slow GNSS errors (τ 1800 s) hardly change, so a run is about one draw of
// them and its epochs are far from independent: every interval here counts runs, not epochs.
// The pooled figures are ratios of sums over all epochs of all runs,
//   mean NEES   = Σ eᵀP⁻¹e / N                     (χ²(3) has mean 3)
//   ratio_q     = sqrt(Σ e_q² / Σ σ_q²)            (1 for a consistent estimator)
//   beyond_q    = #{|e_q| > 3 σ_q} / N             (0.27 % for a Gaussian)
// and their 95 % intervals come from the cluster bootstrap: resample the runs with replacement,
// recompute the ratios of the resampled sums, take the 2.5 and 97.5 percentiles.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace imgiv::tools::consistency {

/// A histogram of equal bins over [lo, hi) with the values below and above counted apart.
struct Histogram {
  double lo = 0, hi = 1;
  std::vector<long long> counts;
  long long below = 0, above = 0;

  Histogram() = default;
  Histogram(double lo_, double hi_, int bins) : lo(lo_), hi(hi_), counts(static_cast<std::size_t>(bins), 0) {}
  void add(double x) {
    if (!(x >= lo)) { ++below; return; }
    if (!(x < hi)) { ++above; return; }
    const auto i = static_cast<std::size_t>((x - lo) / (hi - lo) * static_cast<double>(counts.size()));
    ++counts[std::min(i, counts.size() - 1)];
  }
  void merge(const Histogram& o) {
    for (std::size_t i = 0; i < counts.size(); ++i) counts[i] += o.counts[i];
    below += o.below;
    above += o.above;
  }
};

/// What one run contributes: sums over its epochs with an estimate, a covariance and a truth.
struct RunSums {
  long long epochs = 0;
  double nees = 0;                       // Σ eᵀP⁻¹e
  std::array<double, 3> error2{};        // Σ e_q²  (E, N, U)
  std::array<double, 3> variance{};      // Σ σ_q²
  std::array<long long, 3> beyond3{};    // #{|e_q| > 3 σ_q}
  double nees_max = 0;
  long long rejected = 0;                // epochs whose covariance is not positive definite
  Histogram nees_hist{0.0, 20.0, 80};
  std::array<Histogram, 3> normalized{Histogram{-6.0, 6.0, 60}, Histogram{-6.0, 6.0, 60}, Histogram{-6.0, 6.0, 60}};

  /// One epoch: ENU error (estimate − truth) and the estimate's ENU covariance.
  void add(const Eigen::Vector3d& e, const Eigen::Matrix3d& P) {
    const Eigen::LLT<Eigen::Matrix3d> llt(P);
    if (llt.info() != Eigen::Success || !P.allFinite() || !e.allFinite()) {
      ++rejected;
      return;
    }
    const double q = e.dot(llt.solve(e));
    ++epochs;
    nees += q;
    nees_max = std::max(nees_max, q);
    nees_hist.add(q);
    for (int a = 0; a < 3; ++a) {
      const double s = std::sqrt(P(a, a));
      error2[a] += e(a) * e(a);
      variance[a] += P(a, a);
      if (std::fabs(e(a)) > 3.0 * s) ++beyond3[a];
      normalized[a].add(e(a) / s);
    }
  }

  void merge(const RunSums& o) {
    epochs += o.epochs;
    nees += o.nees;
    nees_max = std::max(nees_max, o.nees_max);
    rejected += o.rejected;
    nees_hist.merge(o.nees_hist);
    for (int a = 0; a < 3; ++a) {
      error2[a] += o.error2[a];
      variance[a] += o.variance[a];
      beyond3[a] += o.beyond3[a];
      normalized[a].merge(o.normalized[a]);
    }
  }
};

/// The pooled figures of a set of runs.
struct Figures {
  double nees_mean = NAN;
  std::array<double, 3> ratio{NAN, NAN, NAN};
  std::array<double, 3> beyond3{NAN, NAN, NAN};
};

inline Figures figuresOf(const RunSums& s) {
  Figures f;
  if (s.epochs == 0) return f;
  const double n = static_cast<double>(s.epochs);
  f.nees_mean = s.nees / n;
  for (int a = 0; a < 3; ++a) {
    f.ratio[a] = s.variance[a] > 0 ? std::sqrt(s.error2[a] / s.variance[a]) : NAN;
    f.beyond3[a] = static_cast<double>(s.beyond3[a]) / n;
  }
  return f;
}

struct Interval {
  double lo = NAN, hi = NAN;
};

/// 95 % (or `confidence`) percentile intervals of the pooled figures by the cluster bootstrap
/// over runs: `resamples` draws of runs.size() runs with replacement; deterministic (fixed seed).
struct FigureIntervals {
  Interval nees_mean;
  std::array<Interval, 3> ratio, beyond3;
};

inline FigureIntervals bootstrapIntervals(const std::vector<RunSums>& runs, int resamples = 2000,
                                          double confidence = 0.95, std::uint64_t seed = 20261223) {
  FigureIntervals out;
  if (runs.size() < 2) return out;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, runs.size() - 1);
  std::vector<double> nees;
  std::array<std::vector<double>, 3> ratio, beyond;
  for (int b = 0; b < resamples; ++b) {
    // Only the sums are needed (not the histograms): accumulate them directly.
    double n = 0, q = 0;
    std::array<double, 3> e2{}, v{}, k{};
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const RunSums& r = runs[pick(rng)];
      n += static_cast<double>(r.epochs);
      q += r.nees;
      for (int a = 0; a < 3; ++a) {
        e2[a] += r.error2[a];
        v[a] += r.variance[a];
        k[a] += static_cast<double>(r.beyond3[a]);
      }
    }
    if (n <= 0) continue;
    nees.push_back(q / n);
    for (int a = 0; a < 3; ++a) {
      ratio[a].push_back(v[a] > 0 ? std::sqrt(e2[a] / v[a]) : NAN);
      beyond[a].push_back(k[a] / n);
    }
  }
  auto percentiles = [&](std::vector<double> x) {
    Interval iv;
    x.erase(std::remove_if(x.begin(), x.end(), [](double y) { return !std::isfinite(y); }), x.end());
    if (x.empty()) return iv;
    std::sort(x.begin(), x.end());
    auto at = [&](double p) {
      const double pos = p * static_cast<double>(x.size() - 1);
      const auto i = static_cast<std::size_t>(std::floor(pos));
      const std::size_t j = std::min(i + 1, x.size() - 1);
      return x[i] + (pos - static_cast<double>(i)) * (x[j] - x[i]);
    };
    iv.lo = at(0.5 * (1.0 - confidence));
    iv.hi = at(1.0 - 0.5 * (1.0 - confidence));
    return iv;
  };
  out.nees_mean = percentiles(nees);
  for (int a = 0; a < 3; ++a) {
    out.ratio[a] = percentiles(ratio[a]);
    out.beyond3[a] = percentiles(beyond[a]);
  }
  return out;
}

}  // namespace imgiv::tools::consistency
