// core/geodesy.h against GeographicLib (Karney's Geocentric and LocalCartesian, an independent
// implementation of the same WGS-84 transformations) over a grid of latitudes, longitudes and
// heights from 6 km below the ellipsoid to beyond the GNSS orbits, the poles and the equator
// included, and the cases near the centre that geodesy.h documents.
//
// Tolerances: 1e-15 rad on the angles, 1e-15 |p| m on lengths (about 4 ulp of the coordinates:
// 6 nm on the ellipsoid, 42 nm at the geostationary radius).
#include <cmath>
#include <numbers>
#include <vector>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>

#include "imgiv/core/geodesy.h"

using namespace imgiv::geodesy;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kAngleTol = 1e-15;
double lengthTol(const Eigen::Vector3d& p) { return 1e-15 * std::max(p.norm(), 1.0); }

const std::vector<double> kLatitudesDeg = {-90.0, -89.9999999, -89.9, -60.0, -35.5, -1e-9, 0.0,
                                           1e-9,  12.3,        45.0,  67.8,  89.9,  89.9999999, 90.0};
const std::vector<double> kLongitudesDeg = {-180.0, -135.0, -90.0, -1e-7, 0.0, 47.3, 90.0, 179.9999};
// Below the ellipsoid (a mine, the Dead Sea at −430 m, deep inside), on it, aircraft, LEO,
// GPS (20,200 km), GEO (35,786 km) and beyond.
const std::vector<double> kHeightsM = {-3e6, -6000.0, -430.0, 0.0, 1.0, 1e4, 1e5, 5.5e5, 2.02e7, 3.5786e7, 1e8};

Eigen::Vector3d geographicForward(double lat_deg, double lon_deg, double h, std::vector<double>* M = nullptr) {
  Eigen::Vector3d p;
  if (M != nullptr) {
    M->resize(9);
    GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, h, p.x(), p.y(), p.z(), *M);
  } else {
    GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, h, p.x(), p.y(), p.z());
  }
  return p;
}

Geodetic geographicReverse(const Eigen::Vector3d& p) {
  double lat, lon, h;
  GeographicLib::Geocentric::WGS84().Reverse(p.x(), p.y(), p.z(), lat, lon, h);
  return {lat * kDeg, lon * kDeg, h};
}

double angleDifference(double a, double b) { return std::remainder(a - b, 2.0 * std::numbers::pi); }

}  // namespace

TEST(Geodesy, ConstantsAreWgs84) {
  // b and e² as GeographicLib derives them from a and f.
  const auto& wgs = GeographicLib::Geocentric::WGS84();
  EXPECT_EQ(kSemiMajorAxis, wgs.EquatorialRadius());
  EXPECT_EQ(kFlattening, wgs.Flattening());
  EXPECT_NEAR(kSemiMinorAxis, 6356752.314245179, 1e-9);  // NIMA TR8350.2 table 3.3
  EXPECT_NEAR(kEccentricitySquared, 6.69437999014e-3, 1e-14);
}

TEST(Geodesy, GeodeticToEcefMatchesGeographicLib) {
  for (double h : kHeightsM)
    for (double lat : kLatitudesDeg)
      for (double lon : kLongitudesDeg) {
        const Eigen::Vector3d expected = geographicForward(lat, lon, h);
        const Eigen::Vector3d p = geodeticToEcef({lat * kDeg, lon * kDeg, h});
        EXPECT_LT((p - expected).norm(), lengthTol(expected)) << lat << " " << lon << " " << h;
      }
}

TEST(Geodesy, EcefToGeodeticMatchesGeographicLib) {
  double max_lat = 0.0, max_h = 0.0;
  for (double h : kHeightsM)
    for (double lat : kLatitudesDeg)
      for (double lon : kLongitudesDeg) {
        const Eigen::Vector3d p = geographicForward(lat, lon, h);
        const Geodetic expected = geographicReverse(p);
        const Geodetic g = ecefToGeodetic(p);
        EXPECT_NEAR(g.latitude_rad, expected.latitude_rad, kAngleTol) << lat << " " << lon << " " << h;
        EXPECT_NEAR(g.height_m, expected.height_m, lengthTol(p)) << lat << " " << lon << " " << h;
        // The longitude of a point a few nm off the axis is not defined to 1e-15.
        if (std::abs(lat) < 89.99) {
          EXPECT_NEAR(angleDifference(g.longitude_rad, expected.longitude_rad), 0.0, kAngleTol)
              << lat << " " << lon << " " << h;
        }
        max_lat = std::max(max_lat, std::abs(g.latitude_rad - expected.latitude_rad));
        max_h = std::max(max_h, std::abs(g.height_m - expected.height_m) / p.norm());
      }
  RecordProperty("max_latitude_error_rad", std::to_string(max_lat));
  RecordProperty("max_relative_height_error", std::to_string(max_h));
}

TEST(Geodesy, EnuRotationMatchesGeographicLib) {
  for (double lat : kLatitudesDeg)
    for (double lon : kLongitudesDeg) {
      std::vector<double> M;  // GeographicLib: v_ecef = M v_enu, row-major
      geographicForward(lat, lon, 100.0, &M);
      const Eigen::Matrix3d R_ne = rotationEnuToEcef({lat * kDeg, lon * kDeg, 100.0});
      const Eigen::Matrix3d R_en = rotationEcefToEnu({lat * kDeg, lon * kDeg, 100.0});
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          EXPECT_NEAR(R_ne(i, j), M[3 * i + j], kAngleTol) << lat << " " << lon;
          EXPECT_EQ(R_en(j, i), R_ne(i, j));
        }
    }
}

TEST(Geodesy, EcefToEnuMatchesGeographicLibLocalCartesian) {
  // Origins off the poles (at a pole the ENU frame's azimuth is not defined by the ECEF
  // origin alone); points up to GNSS orbit distances away in every direction.
  for (double lat0 : {-89.9, -33.0, 0.0, 30.52, 89.9})
    for (double lon0 : {-170.0, 0.0, 114.36}) {
      const GeographicLib::LocalCartesian local(lat0, lon0, 21.0);
      const Eigen::Vector3d origin = geographicForward(lat0, lon0, 21.0);
      for (double h : {-430.0, 0.0, 1e4, 2.02e7})
        for (double lat : {-80.0, 0.0, 30.5, 89.0})
          for (double lon : {-60.0, 114.4, 180.0}) {
            Eigen::Vector3d expected;
            local.Forward(lat, lon, h, expected.x(), expected.y(), expected.z());
            const Eigen::Vector3d p = geographicForward(lat, lon, h);
            const Eigen::Vector3d enu = ecefToEnu(p, origin);
            EXPECT_LT((enu - expected).norm(), lengthTol(p) + lengthTol(origin))
                << lat0 << " " << lon0 << " -> " << lat << " " << lon << " " << h;
          }
    }
}

TEST(Geodesy, PolarAxisAndCentreAreExact) {
  // GeographicLib returns latitude +90 deg, longitude 0 and height -b at the centre.
  for (double z : {0.0, 1.0, -1.0, 1e3, -4e4, 6e6, -6356752.314245179, 2.6e7}) {
    const Eigen::Vector3d p(0.0, 0.0, z);
    const Geodetic expected = geographicReverse(p);
    const Geodetic g = ecefToGeodetic(p);
    EXPECT_EQ(g.latitude_rad, z < 0.0 ? -std::numbers::pi / 2 : std::numbers::pi / 2) << z;
    EXPECT_EQ(g.longitude_rad, 0.0);
    EXPECT_EQ(g.height_m, std::abs(z) - kSemiMinorAxis) << z;
    EXPECT_NEAR(g.latitude_rad, expected.latitude_rad, kAngleTol) << z;
    EXPECT_NEAR(g.height_m, expected.height_m, 1e-9) << z;
  }
}

TEST(Geodesy, AccurateDownToTheEvoluteAndFiniteInsideIt) {
  // Within e²a ≈ 42.7 km of the centre a point lies on several normals of the ellipsoid and
  // the fixed-point steps need not converge (geodesy.h): the result is finite there. From
  // 50 km off the centre on, it agrees with GeographicLib.
  for (double r : {1.0, 1e3, 2e4, 4e4})
    for (double el : {1e-3, 0.3, 0.8, 1.4}) {
      const Geodetic g = ecefToGeodetic(Eigen::Vector3d(r * std::cos(el), 0.0, r * std::sin(el)));
      EXPECT_TRUE(std::isfinite(g.latitude_rad) && std::isfinite(g.height_m)) << r << " " << el;
    }
  for (double r : {5e4, 1e5, 1e6})
    for (double el : {1e-3, 0.3, 0.8, 1.4}) {
      const Eigen::Vector3d p(r * std::cos(el) * std::cos(0.7), r * std::cos(el) * std::sin(0.7), r * std::sin(el));
      const Geodetic expected = geographicReverse(p);
      const Geodetic g = ecefToGeodetic(p);
      EXPECT_NEAR(g.latitude_rad, expected.latitude_rad, 1e-12) << r << " " << el;
      EXPECT_NEAR(g.height_m, expected.height_m, 1e-8) << r << " " << el;
    }
}
