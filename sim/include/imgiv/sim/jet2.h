#pragma once
// Jet2: a scalar with its first and second time derivatives, propagated exactly by the chain
// rule (forward-mode automatic differentiation of order two). The trajectory is written once
// in terms of Jet2 and yields position, velocity and acceleration (and attitude with its rate)
// analytically, so the synthesized IMU is exact up to floating point.
#include <cmath>

namespace imgiv::sim {

struct Jet2 {
  double v = 0.0;   // value
  double d = 0.0;   // first derivative
  double dd = 0.0;  // second derivative

  constexpr Jet2() = default;
  constexpr Jet2(double value) : v(value) {}  // NOLINT: a constant is a jet with zero derivatives
  constexpr Jet2(double value, double d1, double d2) : v(value), d(d1), dd(d2) {}

  /// The independent variable t itself: (t, 1, 0).
  static constexpr Jet2 variable(double t) { return {t, 1.0, 0.0}; }
};

inline Jet2 operator+(const Jet2& a, const Jet2& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet2 operator-(const Jet2& a, const Jet2& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet2 operator-(const Jet2& a) { return {-a.v, -a.d, -a.dd}; }
inline Jet2 operator*(const Jet2& a, const Jet2& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
inline Jet2 operator*(double s, const Jet2& a) { return {s * a.v, s * a.d, s * a.dd}; }
inline Jet2 operator*(const Jet2& a, double s) { return s * a; }
inline Jet2 operator/(const Jet2& a, const Jet2& b) {
  // q = a/b:  q' = (a' - q b')/b,  q'' = (a'' - 2 q' b' - q b'')/b
  const double q = a.v / b.v;
  const double q1 = (a.d - q * b.d) / b.v;
  const double q2 = (a.dd - 2.0 * q1 * b.d - q * b.dd) / b.v;
  return {q, q1, q2};
}
inline Jet2& operator+=(Jet2& a, const Jet2& b) { return a = a + b; }
inline Jet2& operator-=(Jet2& a, const Jet2& b) { return a = a - b; }
inline Jet2& operator*=(Jet2& a, const Jet2& b) { return a = a * b; }

inline Jet2 sin(const Jet2& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {s, c * a.d, c * a.dd - s * a.d * a.d};
}
inline Jet2 cos(const Jet2& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return {c, -s * a.d, -s * a.dd - c * a.d * a.d};
}
inline Jet2 sqrt(const Jet2& a) {
  // s² = a:  s' = a'/(2s),  s'' = (a'' - 2 s'²)/(2s)
  const double s = std::sqrt(a.v);
  const double s1 = a.d / (2.0 * s);
  return {s, s1, (a.dd - 2.0 * s1 * s1) / (2.0 * s)};
}
inline Jet2 atan2(const Jet2& y, const Jet2& x) {
  // θ' = N/D with N = x y' - y x', D = x² + y²;  θ'' = (N' D - N D')/D²
  const double D = x.v * x.v + y.v * y.v;
  const double N = x.v * y.d - y.v * x.d;
  const double N1 = x.v * y.dd - y.v * x.dd;
  const double D1 = 2.0 * (x.v * x.d + y.v * y.d);
  return {std::atan2(y.v, x.v), N / D, (N1 * D - N * D1) / (D * D)};
}

}  // namespace imgiv::sim
