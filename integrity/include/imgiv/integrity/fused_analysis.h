#pragma once
// The fused quantities of docs/architecture.md, "Integrity", from the smoother's
// factorization (no dense inverse): with A the whitened Jacobian, H = AᵀA and G the 3 × n
// map from a state increment to the ENU position error of the newest epoch,
//   P = G H⁻¹ Gᵀ                      position covariance (ξ_q = √P_qq, eq. 30),
//   K = G H⁻¹ Aᵀ                      hat rows in whitened units (B_s of eqs. 23, 33: a
//                                     block's columns of K),
//   h_m = a_mᵀ H⁻¹ a_m, r_m = 1 − h_m leverages and redundancies,
//   e = S̃ b, S̃ = I − A H⁻¹ Aᵀ          post-fit whitened residuals (eqs. 9–13),
// and, for a fault of whitened direction u (a unit vector e_m, or several rows: a satellite
// over the window, a bias step over several intervals), its position effect K u and the
// non-centrality it puts into its block's statistic, d_u = Σ_{i in test rows} (S̃ u)_i²
// (for u = e_m: d_m = Σ_i S̃_im²), so that slope_q = |(K u)_q| / √d_u (eq. 35 with d_u in
// place of τ_mm; in unwhitened units |K_qm| σ_m / √d_m).
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "imgiv/core/marginals.h"
#include "imgiv/core/row_info.h"
#include "imgiv/core/sparse_linear_system.h"

namespace imgiv::integrity {

/// A fault of shape `values` (whitened units: a bias β_i on row i is β_i / σ_i) on `rows`.
struct FaultDirection {
  std::vector<int> rows;
  Eigen::VectorXd values;
};

/// e_m.
FaultDirection unitRowFault(int row);
/// The same physical bias on every row (a satellite's pseudorange over the window):
/// whitened values 1/σ_i.
FaultDirection constantBiasFault(const SparseLinearSystem& system, std::vector<int> rows);

struct FaultSlope {
  Eigen::Vector3d position_effect = Eigen::Vector3d::Zero();  // K u
  double noncentrality = 0.0;                                 // d_u
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();            // |K u|_q / √d_u (+∞ if d_u ≈ 0)
};

/// A fault's position effect and the non-centrality it puts into each of several statistics.
struct FaultEffect {
  Eigen::Vector3d position_effect = Eigen::Vector3d::Zero();  // K u
  std::vector<double> noncentrality;                          // d_u,t over the rows of test t
};

struct FaultGram {
  Eigen::MatrixXd effects;        // 3 × p: K u_a
  Eigen::MatrixXd noncentrality;  // p × p: D_ab = (S̃ u_a)ᵀ (S̃ u_b) over the test rows
};

/// Per-axis max of slopes (the Max(Slope_mq) of eqs. 36, 38, 40); 0 for an empty list.
Eigen::Vector3d maxSlope(const std::vector<FaultSlope>& slopes);

using RowFilter = std::function<bool(int row, const RowInfo& info)>;

class FusedAnalysis {
 public:
  /// marginals: of the linearized system at the solution (it and its factorization must
  /// outlive this object). G: 3 × dimension(), rows E, N, U.
  FusedAnalysis(const Marginals& marginals, const Eigen::MatrixXd& G);

  const SparseLinearSystem& system() const { return marginals_->system(); }
  const Marginals& marginals() const { return *marginals_; }
  const Eigen::Matrix3d& positionCovariance() const { return P_; }
  /// G (3 × dimension()).
  const Eigen::MatrixXd& positionMap() const { return G_; }
  /// ξ_q = √P_qq.
  Eigen::Vector3d positionSigma() const { return P_.diagonal().cwiseSqrt(); }
  /// K (3 × rows), whitened.
  const Eigen::MatrixXd& hatRows() const { return K_; }
  const Eigen::VectorXd& leverages() const { return h_; }
  const Eigen::VectorXd& redundancies() const { return r_; }
  /// e = b − A H⁻¹ Aᵀ b for the system's whitened errors b (at a converged solution, b).
  const Eigen::VectorXd& residuals() const { return e_; }
  /// S̃ y for any whitened row vector y (one solve).
  Eigen::VectorXd postFitResiduals(const Eigen::VectorXd& y) const;
  /// K y: the position change the whitened row perturbation y causes.
  Eigen::Vector3d positionChange(const Eigen::VectorXd& y) const { return K_ * y; }

  /// Rows of a sensor block, optionally filtered (e.g. the last M epochs by id or row).
  std::vector<int> rowsOf(SensorBlock block, const RowFilter& filter = {}) const;

  /// Position effects, non-centralities and slopes of faults; the non-centrality is taken
  /// over test_rows (the rows of the statistic the fault must be detected by).
  std::vector<FaultSlope> slopes(const std::vector<FaultDirection>& faults, const std::vector<int>& test_rows) const;
  /// K u and d_u,t = Σ_{i in tests[t]} (S̃ u)_i² for every test t (at most 8; one solve per fault
  /// for all of them): what a fault puts into every block's statistic, not only its own.
  std::vector<FaultEffect> faultEffects(const std::vector<FaultDirection>& faults,
                                        const std::vector<std::vector<int>>& tests) const;
  /// For at most kGramFaults faults: their K u (3 × p) and the Gram matrix of their test
  /// residuals, D_ab = Σ_{i in test_rows} (S̃ u_a)_i (S̃ u_b)_i (p × p; d_u of Σ c_a u_a is cᵀ D c),
  /// from one chunk of interleaved solves: what a fault subspace's slope needs (fault_subspace.h).
  FaultGram faultGram(const std::vector<FaultDirection>& faults, const std::vector<int>& test_rows) const;
  static constexpr std::size_t kGramFaults = 32;
  /// Whether a fault's position effect |K_q u| on axis q is more than round-off: > 1e-8 ξ_q ‖u‖
  /// (the largest it can be is ξ_q ‖u‖). An undetectable fault (d_u ≈ 0) that moves the position
  /// has an infinite slope; one that does not, slope 0 (e.g. an IMU step that the interval's bias
  /// absorbs entirely after the neighbouring interval was excluded).
  bool movesPosition(double effect, int q, const FaultDirection& fault) const;
  /// The slope of a fault against test t of its faultEffects: |K u|_q / √d_u,t, and for
  /// d_u,t ≈ 0 (≤ 1e-12 ‖u‖²) ∞ on an axis the fault moves, 0 on the others.
  FaultSlope slopeOf(const FaultEffect& effect, std::size_t test, const FaultDirection& fault) const;
  /// The same for the single-row faults e_m of every row in rows.
  std::vector<FaultSlope> rowSlopes(const std::vector<int>& rows, const std::vector<int>& test_rows) const;
  /// A conservative shortcut without solves: d_m ≥ S̃_mm² = r_m² when m is a test row, so
  /// slope_q ≤ |K_qm| / r_m (noncentrality reported: r_m²). For large windows where the
  /// exact d_m of every row (two sparse products and a solve per row) is too slow.
  std::vector<FaultSlope> rowSlopeBounds(const std::vector<int>& rows) const;
  /// maxSlope(rowSlopes(rows, test_rows)) exactly, computing d_m only for the rows whose bound
  /// |K_qm| / √(lower bound of d_m) can still beat the running maximum on that axis (the lower
  /// bound: r_m², or withinFactorNoncentrality where larger; rows of rows that are not test
  /// rows are always computed), the axes taking turns; rows whose bound is below the floor
  /// max_m |K_qm| / √r_m (d_m ≤ r_m) are never computed, and a row of a factor of one or two
  /// rows that reaches the top of a heap first has its bound tightened by sameIdNoncentrality
  /// (computed only if it still ranks). Where the factors outside the test are less than half
  /// the work of the test's own (a block of most rows: vision), d_m is 1 − h_m minus what the
  /// fault puts outside the test, except where that cancels (then from the test rows).
  /// counts, if given, receives how the rows went.
  struct MaxRowSlopeCounts {
    int exact_rows = 0;       // rows whose d_m was computed
    int from_other_rows = 0;  // of them, from the rows outside the test
    int recomputed = 0;       // of those, computed again from the test rows (cancellation)
    int tightened = 0;        // rows whose bound sameIdNoncentrality lowered before any solve
    int settled = 0;          // of those, rows never computed
  };
  Eigen::Vector3d maxRowSlope(const std::vector<int>& rows, const std::vector<int>& test_rows,
                              MaxRowSlopeCounts* counts = nullptr) const;

  /// For each of rows, a lower bound of d_m = ‖(S̃ e_m)_T‖² (T: the rows flagged in is_test, one
  /// flag per row of the system; m a test row) from the rows of m's own factor:
  /// Σ_{i ∈ F(m) ∩ T} S̃_im², S̃_F = I − A_F Σ_FF A_Fᵀ with Σ_FF from the selected inverse;
  /// r_m² (the diagonal term alone) for factors of fewer than three rows, where the other terms
  /// are not worth their gather.
  std::vector<double> withinFactorNoncentrality(const std::vector<int>& rows, const std::vector<char>& is_test) const;
  /// For each of rows, a lower bound of d_m from the test rows with m's block and RowInfo::id
  /// (the same satellite, feature or interval; m's own factor only for id −1):
  /// Σ_i S̃_im², S̃_im = δ_im − a_iᵀ Σ_gf a_m over the factors g of those rows whose blocks all pair
  /// with those of m's factor f in the selected inverse (the others are left out). A fault
  /// mostly moves its own satellite's or feature's rows (through its own states), so this is
  /// often close to d_m.
  std::vector<double> sameIdNoncentrality(const std::vector<int>& rows, const std::vector<char>& is_test) const;
  /// S̃ on a group J of rows, read from the selected inverse without a solve: the rows i ∈ J whose
  /// factor's blocks pair in the selected inverse with those of every row of J (their rows, in J's
  /// order, into kept), all of J's columns: S̃_im = δ_im − a_iᵀ Σ a_m. Its Gram matrix is a lower
  /// bound of (S̃_TJ)ᵀ S̃_TJ for any rows T ⊇ kept (row_group_subspace.h).
  Eigen::MatrixXd groupResiduals(std::span<const int> group, std::vector<int>* kept = nullptr) const;

 private:
  // Bit t of mask[r]: row r is a row of test t; factors: the factors holding test rows, sorted.
  struct TestSet {
    std::vector<std::uint8_t> mask;
    std::vector<int> factors;
    std::size_t count = 0;
    // The first elimination position that K u and the test rows' A x read: the solves for
    // the faults need H⁻¹ Aᵀu only from there on.
    int first_position = 0;
  };
  /// The test rows by (block, RowInfo::id ≥ 0): chains of rows with the same key through an
  /// open hash of the keys (built in one pass, no sort).
  struct IdGroups {
    std::vector<int> head;        // per hash slot: the first row with a key hashed there, or −1
    std::vector<int> next;        // per row: the next test row of the same slot, or −1
    std::vector<std::int64_t> key;  // per row: its key (−1: not a test row with an id)
    /// The test rows with this key, in row order, into out.
    void of(std::int64_t k, std::vector<int>& out) const;
  };
  IdGroups idGroups(const std::vector<char>& is_test) const;
  /// sameIdNoncentrality of one row, given its group (IdGroups::of).
  struct GroupScratch {
    Eigen::VectorXd am, y;  // a_m and Σ a_m in the system's columns (zero outside what is in use)
    Eigen::VectorXd column;  // S̃_im over the group
  };
  /// S̃_im for every i of group into column (NaN where i's factor does not pair with m's in the
  /// selected inverse).
  void residualColumnOf(int m, std::span<const int> group, GroupScratch& scratch, double* column) const;
  double sameIdNoncentralityOf(int m, std::span<const int> group, GroupScratch& scratch) const;
  /// complement (one test only): the rows outside the test instead (see maxRowSlope).
  TestSet testSet(const std::vector<std::vector<int>>& tests, bool complement = false) const;
  /// The work of a chunk's A X pass: Σ rows × columns over the factors of the test set's rows
  /// (of_the_others: over those of the rows outside test 0).
  long jacobianWork(const TestSet& ts, bool of_the_others) const;
  /// S̃ y = y − A H⁻¹ (Aᵀ y), given Aᵀ y.
  Eigen::VectorXd projectResiduals(const Eigen::VectorXd& y, const Eigen::VectorXd& At_y) const;
  /// faultEffects of faults[0, count) into out[0, count), in chunks of interleaved solves.
  /// With gram (count ≤ kChunk faults): also Σ over test 0's rows of (S̃u_a)(S̃u_b) into it.
  void effectsInto(const FaultDirection* faults, std::size_t count, const TestSet& tests, FaultEffect* out,
                   Eigen::MatrixXd* gram = nullptr) const;
  void addInvalidRowsToGram(const FaultDirection* faults, int count, const TestSet& tests, Eigen::MatrixXd& gram) const;

  const Marginals* marginals_;
  Eigen::MatrixXd G_;
  Eigen::Matrix3d P_;
  Eigen::MatrixXd K_;
  Eigen::VectorXd h_, r_, e_;
  std::vector<int> row_factor_;  // factor index of each row (−1: a row of an invalid factor)
  std::vector<long> factor_work_;  // rows × columns of each factor's Jacobian (0: invalid)
  std::vector<int> block_first_position_;  // per block, the first elimination position of its columns
  // Per factor: its rows (0: invalid) and the first elimination position of the blocks it reads.
  std::vector<int> factor_rows_, factor_first_position_;
  int g_first_position_ = 0;     // the first elimination position of a column G reads
  std::vector<int> g_columns_;   // the columns G reads (not all zero)
};

}  // namespace imgiv::integrity
