#pragma once
// Saastamoinen zenith delays with a standard atmosphere (pressure 1013.25 hPa and 15 C at sea
// level, lapse rate 6.5 K/km, relative humidity 0.7), mapped by 1/cos(z): the model of
// RTKLIB's tropmodel(). Its error is taken as 0.3 m / (sin(el) + 0.1) (1 sigma).
#include "imgiv/core/geodesy.h"

namespace imgiv::gnss {

/// Slant tropospheric delay (m) at receiver position g for a satellite at elevation el (rad).
/// 0 outside -100 m .. 10 km height or for el <= 0.
double saastamoinenDelay(const geodesy::Geodetic& g, double elevation, double relative_humidity = 0.7);

/// Variance of the model error (m^2).
double saastamoinenVariance(double elevation);

}  // namespace imgiv::gnss
