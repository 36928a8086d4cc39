#include "imgiv/gnss/ionosphere.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace imgiv::gnss {

double klobucharDelay(const KlobucharCoefficients& c, const GnssTime& t, const geodesy::Geodetic& rx,
                      const ElevationAzimuth& azel) {
  if (rx.height_m < -1e3 || azel.elevation <= 0.0) return 0.0;
  KlobucharCoefficients k = c;
  double norm = 0.0;
  for (int i = 0; i < 4; ++i) norm += c.alpha[i] * c.alpha[i] + c.beta[i] * c.beta[i];
  if (norm <= 0.0)  // the 2004/1/1 set RTKLIB uses when none is broadcast
    k = {{0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06},
         {0.1167e+06, -0.2294e+06, -0.1311e+06, 0.1049e+07}};
  const double el_sc = azel.elevation / std::numbers::pi;  // semicircles
  // Earth-centred angle and ionospheric pierce point (semicircles).
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;
  double phi = rx.latitude_rad / std::numbers::pi + psi * std::cos(azel.azimuth);
  phi = std::clamp(phi, -0.416, 0.416);
  const double lam =
      rx.longitude_rad / std::numbers::pi + psi * std::sin(azel.azimuth) / std::cos(phi * std::numbers::pi);
  phi += 0.064 * std::cos((lam - 1.617) * std::numbers::pi);  // geomagnetic latitude
  double tt = 43200.0 * lam + t.tow();            // local time (s)
  tt -= std::floor(tt / 86400.0) * 86400.0;
  const double f = 1.0 + 16.0 * std::pow(0.53 - el_sc, 3.0);  // slant factor
  double amp = k.alpha[0] + phi * (k.alpha[1] + phi * (k.alpha[2] + phi * k.alpha[3]));
  double per = k.beta[0] + phi * (k.beta[1] + phi * (k.beta[2] + phi * k.beta[3]));
  amp = amp < 0.0 ? 0.0 : amp;
  per = per < 72000.0 ? 72000.0 : per;
  const double x = 2.0 * std::numbers::pi * (tt - 50400.0) / per;
  const double delay_s =
      f * (std::fabs(x) < 1.57 ? 5e-9 + amp * (1.0 + x * x * (-0.5 + x * x / 24.0)) : 5e-9);
  return geodesy::kSpeedOfLight * delay_s;
}

double klobucharDelay(const KlobucharCoefficients& c, const GnssTime& t, const geodesy::Geodetic& rx,
                      const ElevationAzimuth& azel, double frequency_hz) {
  const double s = kFrequencyL1 / frequency_hz;
  return klobucharDelay(c, t, rx, azel) * s * s;
}

double klobucharVariance(double delay_m) { return 0.25 * delay_m * delay_m; }

}  // namespace imgiv::gnss
