#pragma once
// Klobuchar broadcast ionosphere model (IS-GPS-200 20.3.3.5.2.5, Figure 20-4) as RTKLIB's
// ionmodel(): the L1 group delay, scaled to another frequency f by (f_L1 / f)^2.
// BeiDou's coefficients (BDS-SIS-ICD-B1I 5.2.4.7) are used in the same form when chosen.
#include "imgiv/gnss/gnss_time.h"
#include "imgiv/gnss/line_of_sight.h"
#include "imgiv/gnss/navigation_data.h"

namespace imgiv::gnss {

inline constexpr double kFrequencyL1 = 1575.42e6;  // Hz

/// L1 slant delay (m). Coefficients all zero are replaced by RTKLIB's default set.
double klobucharDelay(const KlobucharCoefficients& coefficients, const GnssTime& t,
                      const geodesy::Geodetic& rx, const ElevationAzimuth& azel);

/// Delay at frequency_hz (m).
double klobucharDelay(const KlobucharCoefficients& coefficients, const GnssTime& t,
                      const geodesy::Geodetic& rx, const ElevationAzimuth& azel, double frequency_hz);

/// Variance of the broadcast model error: (0.5 * delay)^2 (RTKLIB's ERR_BRDCI).
double klobucharVariance(double delay_m);

}  // namespace imgiv::gnss
