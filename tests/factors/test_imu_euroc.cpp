// Real IMU: EuRoC MAV V1_02_medium (40 s of ADIS16448 at 200 Hz, Vicon ground truth of the
// IMU body frame at 40 Hz with the estimated biases). Pre-integrate windows of 0.5 s and
// 1.0 s between ground-truth epochs with the ground-truth biases at the window start, predict
// the state at its end from the ground truth at its start and compare with the ground truth.
// Reports medians and 95th percentiles of the position, velocity and rotation errors and the
// mean NEES of [δα, δβ, δθ] against the pre-integration covariance (9 d.o.f.).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "imgiv/core/key.h"
#include "imgiv/factors/imu_factor.h"
#include "imgiv/factors/imu_preintegration.h"

using namespace imgiv;
using namespace imgiv::factors;

namespace {

// The real recordings: $IMGIV_DATA, else their default location beside the source tree.
std::string dataFolder() {
  const char* env = std::getenv("IMGIV_DATA");
  const std::string root = env ? env : IMGIV_SOURCE_DIR "/../shared/data";
  return root + "/imu/euroc-v1_02-40s";
}

/// Rows of numbers of a EuRoC CSV (lines starting with '#' skipped); the first column is
/// kept as an integer nanosecond stamp.
bool readCsv(const std::string& path, std::vector<std::int64_t>* t_ns,
             std::vector<std::vector<double>>* rows) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');
    t_ns->push_back(std::stoll(cell));
    std::vector<double> r;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    rows->push_back(r);
  }
  return true;
}

struct GroundTruth {
  double t;
  Eigen::Vector3d p, v;
  Rot3 R;
  Vector6 bias;  // [b_a; b_g]
};

double percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double pos = q * (x.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (pos - lo) * (x[hi] - x[lo]);
}

struct WindowStats {
  int windows = 0;
  double p_med, p_95, v_med, v_95, r_med_deg, r_95_deg, mean_nees;
  double mean_nees_block[3];  // δα, δβ, δθ alone (3 d.o.f. each)
};

class EurocImu : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = dataFolder();
    std::vector<std::int64_t> t_imu, t_gt;
    std::vector<std::vector<double>> imu_rows, gt_rows;
    if (!readCsv(dir + "/imu0.csv", &t_imu, &imu_rows) ||
        !readCsv(dir + "/groundtruth.csv", &t_gt, &gt_rows))
      GTEST_SKIP() << "EuRoC data not found in " << dir << " (set IMGIV_DATA)";
    t0_ns_ = t_imu.front();
    for (std::size_t k = 0; k < t_imu.size(); ++k) {
      const auto& r = imu_rows[k];
      imu_.push_back(ImuSample{(t_imu[k] - t0_ns_) * 1e-9, Eigen::Vector3d(r[3], r[4], r[5]),
                               Eigen::Vector3d(r[0], r[1], r[2])});
    }
    for (std::size_t k = 0; k < t_gt.size(); ++k) {
      const auto& r = gt_rows[k];
      GroundTruth g;
      g.t = (t_gt[k] - t0_ns_) * 1e-9;
      g.p << r[0], r[1], r[2];
      g.R = Rot3(Eigen::Quaterniond(r[3], r[4], r[5], r[6]));
      g.v << r[7], r[8], r[9];
      g.bias << r[13], r[14], r[15], r[10], r[11], r[12];  // file: b_w then b_a
      gt_.push_back(g);
    }
  }

  WindowStats evaluate(double window_s) const {
    auto params = std::make_shared<ImuParams>(ImuParams::withGravity(9.81));  // EuRoC, z up
    std::vector<double> ep, ev, er, nees;
    double nees_block[3] = {0.0, 0.0, 0.0};
    const int span = static_cast<int>(std::lround(window_s * 40.0));  // ground truth at 40 Hz
    for (std::size_t i = 0; i + span < gt_.size(); i += 4) {           // a window every 0.1 s
      const GroundTruth& a = gt_[i];
      const GroundTruth& b = gt_[i + span];
      if (std::abs(b.t - a.t - window_s) > 1e-3) continue;  // a gap in the ground truth
      if (a.t < imu_.front().t_s || b.t > imu_.back().t_s) continue;
      ImuPreintegration pim(params, a.bias);
      pim.addSamplesBetween(imu_, a.t, b.t);

      Eigen::Vector3d p, v;
      Rot3 R;
      pim.predict(a.p, a.R, a.v, a.bias, &p, &R, &v);
      ep.push_back((p - b.p).norm());
      ev.push_back((v - b.v).norm());
      er.push_back(Rot3::Log(R.between(b.R)).norm() * 180.0 / M_PI);

      using namespace symbol_shorthand;
      const ImuFactor f(P(0), Q(0), V(0), B(0), P(1), Q(1), V(1), B(1), pim, 0);
      Values x;
      x.insert(P(0), a.p);
      x.insert(Q(0), a.R);
      x.insert(V(0), a.v);
      x.insert(B(0), a.bias);
      x.insert(P(1), b.p);
      x.insert(Q(1), b.R);
      x.insert(V(1), b.v);
      x.insert(B(1), b.bias);
      Eigen::VectorXd e(15);
      f.evaluateError(x, e, nullptr);
      const Eigen::Matrix<double, 9, 9> S = pim.covariance().topLeftCorner<9, 9>();
      const Eigen::Matrix<double, 9, 1> r9 = e.head<9>();
      nees.push_back(r9.dot(S.ldlt().solve(r9)));
      for (int blk = 0; blk < 3; ++blk) {
        const Eigen::Matrix3d Sb = S.block<3, 3>(3 * blk, 3 * blk);
        const Eigen::Vector3d rb = r9.segment<3>(3 * blk);
        nees_block[blk] += rb.dot(Sb.ldlt().solve(rb));
      }
    }
    WindowStats s;
    s.windows = static_cast<int>(ep.size());
    if (s.windows == 0) return s;
    s.p_med = percentile(ep, 0.5);
    s.p_95 = percentile(ep, 0.95);
    s.v_med = percentile(ev, 0.5);
    s.v_95 = percentile(ev, 0.95);
    s.r_med_deg = percentile(er, 0.5);
    s.r_95_deg = percentile(er, 0.95);
    double sum = 0.0;
    for (double n : nees) sum += n;
    s.mean_nees = sum / nees.size();
    for (int blk = 0; blk < 3; ++blk) s.mean_nees_block[blk] = nees_block[blk] / nees.size();
    return s;
  }

  void report(const std::string& name, const WindowStats& s) {
    std::cout << "EuRoC V1_02 " << name << " windows (" << s.windows << "): position median "
              << s.p_med * 100 << " cm, p95 " << s.p_95 * 100 << " cm; velocity median "
              << s.v_med * 100 << " cm/s, p95 " << s.v_95 * 100 << " cm/s; rotation median "
              << s.r_med_deg << " deg, p95 " << s.r_95_deg << " deg; mean NEES (9 dof) "
              << s.mean_nees << " (position " << s.mean_nees_block[0] << ", velocity "
              << s.mean_nees_block[1] << ", rotation " << s.mean_nees_block[2] << ", 3 dof each)\n";
    RecordProperty(name + "_windows", s.windows);
    RecordProperty(name + "_pos_median_m", std::to_string(s.p_med));
    RecordProperty(name + "_pos_p95_m", std::to_string(s.p_95));
    RecordProperty(name + "_vel_median_mps", std::to_string(s.v_med));
    RecordProperty(name + "_vel_p95_mps", std::to_string(s.v_95));
    RecordProperty(name + "_rot_median_deg", std::to_string(s.r_med_deg));
    RecordProperty(name + "_rot_p95_deg", std::to_string(s.r_95_deg));
    RecordProperty(name + "_mean_nees", std::to_string(s.mean_nees));
    RecordProperty(name + "_mean_nees_pos", std::to_string(s.mean_nees_block[0]));
    RecordProperty(name + "_mean_nees_vel", std::to_string(s.mean_nees_block[1]));
    RecordProperty(name + "_mean_nees_rot", std::to_string(s.mean_nees_block[2]));
  }

  std::int64_t t0_ns_ = 0;
  std::vector<ImuSample> imu_;
  std::vector<GroundTruth> gt_;
};

}  // namespace

TEST_F(EurocImu, HalfSecondWindows) {
  const WindowStats s = evaluate(0.5);
  ASSERT_GT(s.windows, 100);
  report("0.5s", s);
  // Half the 1 s bounds: the errors grow at least linearly with the window.
  EXPECT_LT(s.p_med, 0.025);
  EXPECT_LT(s.v_med, 0.08);
  EXPECT_LT(s.r_med_deg, 0.1);
}

TEST_F(EurocImu, OneSecondWindows) {
  const WindowStats s = evaluate(1.0);
  ASSERT_GT(s.windows, 100);
  report("1.0s", s);
  EXPECT_LT(s.p_med, 0.05);     // 5 cm
  EXPECT_LT(s.v_med, 0.08);     // 8 cm/s
  EXPECT_LT(s.r_med_deg, 0.1);  // 0.1°
}
