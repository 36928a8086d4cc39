#include "imgiv/gnss/troposphere.h"

#include <cmath>
#include <numbers>

namespace imgiv::gnss {

double saastamoinenDelay(const geodesy::Geodetic& g, double elevation, double relative_humidity) {
  if (g.height_m < -100.0 || g.height_m > 1e4 || elevation <= 0.0) return 0.0;
  const double hgt = g.height_m < 0.0 ? 0.0 : g.height_m;
  // Standard atmosphere at the receiver height.
  const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * hgt, 5.2568);
  const double temp_k = 15.0 - 6.5e-3 * hgt + 273.16;
  const double e_hpa = 6.108 * relative_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  // Saastamoinen (1972) hydrostatic and wet terms with 1/cos(z) mapping.
  const double z = std::numbers::pi / 2.0 - elevation;
  const double dry = 0.0022768 * pressure_hpa /
                     (1.0 - 0.00266 * std::cos(2.0 * g.latitude_rad) - 0.00028 * hgt / 1e3) / std::cos(z);
  const double wet = 0.002277 * (1255.0 / temp_k + 0.05) * e_hpa / std::cos(z);
  return dry + wet;
}

double saastamoinenVariance(double elevation) {
  const double s = 0.3 / (std::sin(elevation) + 0.1);
  return s * s;
}

}  // namespace imgiv::gnss
