#include "imgiv/vision/gyro_integration.h"

#include <algorithm>

#include <Eigen/Geometry>

#include "imgiv/csv/csv_table.h"

namespace imgiv::vision {

namespace {
Eigen::Vector3d rateAt(const std::vector<GyroSample>& s, std::int64_t t) {
  if (t <= s.front().t_ns) return s.front().w;
  if (t >= s.back().t_ns) return s.back().w;
  const auto it = std::lower_bound(s.begin(), s.end(), t,
                                   [](const GyroSample& g, std::int64_t x) { return g.t_ns < x; });
  const GyroSample& b = *it;
  const GyroSample& a = *(it - 1);
  if (b.t_ns == t) return b.w;
  const double alpha = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return (1.0 - alpha) * a.w + alpha * b.w;
}
}  // namespace

Eigen::Matrix3d integrateGyro(const std::vector<GyroSample>& samples, std::int64_t t0_ns,
                              std::int64_t t1_ns, const Eigen::Vector3d& bias) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (samples.empty() || t1_ns <= t0_ns) return R;
  std::vector<std::int64_t> knots{t0_ns};
  for (const GyroSample& g : samples)
    if (g.t_ns > t0_ns && g.t_ns < t1_ns) knots.push_back(g.t_ns);
  knots.push_back(t1_ns);
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    const double dt = 1e-9 * static_cast<double>(knots[k + 1] - knots[k]);
    const Eigen::Vector3d w = 0.5 * (rateAt(samples, knots[k]) + rateAt(samples, knots[k + 1])) - bias;
    const double angle = w.norm() * dt;
    if (angle > 0.0) R = R * Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
  }
  return R;
}

std::vector<GyroSample> readGyroCsv(const std::string& path) {
  static const csv::TableFormat format{{"t_ns", "w_x", "w_y", "w_z", "a_x", "a_y", "a_z"}};
  std::vector<GyroSample> out;
  csv::forEachRow(path, format, [&](const csv::Row& r) {
    const GyroSample g{r.integer(0), Eigen::Vector3d(r.real(1), r.real(2), r.real(3))};
    if (!out.empty() && g.t_ns <= out.back().t_ns) r.fail(0, "time stamps must increase");
    out.push_back(g);
  });
  return out;
}

}  // namespace imgiv::vision
