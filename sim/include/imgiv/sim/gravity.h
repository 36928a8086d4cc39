#pragma once
// Gravity model of the simulator: WGS-84 normal gravity (Somigliana's closed formula,
// NIMA TR8350.2 eq. 4-1) at the scenario origin's latitude, reduced to the height with the
// free-air gradient -3.086e-6 s⁻² (second-order terms below 1e-6 m/s² over 100 m).
// The w frame is the local ENU frame at the origin and is treated as non-rotating: g_w =
// (0, 0, -g), no Earth rate in the gyros, no Coriolis (Earth rate, 7.3e-5 rad/s, is 0.4 of one
// gyro white-noise σ per 200 Hz sample; the estimator uses the same flat model).
namespace imgiv::sim {

/// Normal gravity magnitude [m/s²] at geodetic latitude lat_rad and ellipsoidal height h_m.
double normalGravity(double lat_rad, double h_m);

}  // namespace imgiv::sim
