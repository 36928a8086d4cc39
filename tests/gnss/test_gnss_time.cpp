// GPS time, time scales, satellite identifiers and WGS-84 geodesy against published values.
#include <gtest/gtest.h>

#include <numbers>
#include <unordered_set>

#include <imgiv/core/geodesy.h>
#include <imgiv/gnss/gnss_time.h>
#include <imgiv/gnss/line_of_sight.h>
#include <imgiv/gnss/satellite_id.h>

namespace imgiv::gnss {
namespace {

TEST(GnssTime, CalendarToWeekTow) {
  // Values printed by RTKLIB for the three data sets, and the GPS epoch.
  const GnssTime a = GnssTime::fromCalendar(2005, 4, 2, 0, 0, 0.0);
  EXPECT_EQ(a.week(), 1316);
  EXPECT_DOUBLE_EQ(a.tow(), 518400.0);
  const GnssTime b = GnssTime::fromCalendar(2024, 6, 24, 8, 20, 0.0);
  EXPECT_EQ(b.week(), 2320);
  EXPECT_DOUBLE_EQ(b.tow(), 116400.0);
  const GnssTime c = GnssTime::fromCalendar(2020, 6, 3, 3, 2, 27.004);
  EXPECT_EQ(c.week(), 2108);
  EXPECT_NEAR(c.tow(), 270147.004, 1e-9);
  EXPECT_EQ(GnssTime::fromCalendar(1980, 1, 6, 0, 0, 0.0).gpsSeconds(), 0.0);
  // Week 1024 rollover: 1999-08-22 00:00:00 GPST.
  EXPECT_EQ(GnssTime::fromCalendar(1999, 8, 22, 0, 0, 0.0).week(), 1024);
  const CalendarTime back = c.toCalendar();
  EXPECT_EQ(back.year, 2020);
  EXPECT_EQ(back.month, 6);
  EXPECT_EQ(back.day, 3);
  EXPECT_EQ(back.hour, 3);
  EXPECT_EQ(back.minute, 2);
  EXPECT_NEAR(back.second, 27.004, 1e-9);
  EXPECT_EQ(c.dayOfYear(), 155);  // the Hong Kong nav files are hksc155*
}

TEST(GnssTime, ArithmeticAndNanoseconds) {
  const GnssTime t = GnssTime::fromWeekTow(2000, 604799.5);
  const GnssTime u = t + 1.0;
  EXPECT_EQ(u.week(), 2001);
  EXPECT_NEAR(u.tow(), 0.5, 1e-12);
  EXPECT_NEAR(u - t, 1.0, 1e-12);
  const std::int64_t ns = 1275000000123456789LL;
  EXPECT_EQ(GnssTime::fromNanoseconds(ns).nanoseconds(), ns);
  EXPECT_LT(t, u);
  EXPECT_EQ(GnssTime::fromWeekTow(5, -1.0).week(), 4);
}

TEST(GnssTime, LeapSecondsAndTimeScales) {
  EXPECT_EQ(leapSecondsAtUtc({2005, 4, 2, 0, 0, 0.0}), 13);  // GEONET nav header: 13
  EXPECT_EQ(leapSecondsAtUtc({2016, 12, 31, 23, 59, 59.0}), 17);
  EXPECT_EQ(leapSecondsAtUtc({2017, 1, 1, 0, 0, 0.0}), 18);
  EXPECT_EQ(leapSecondsAt(GnssTime::fromCalendar(2024, 6, 24, 0, 0, 0.0)), 18);
  const GnssTime t = GnssTime::fromUtc({2020, 6, 3, 1, 45, 0.0});
  EXPECT_NEAR(t - GnssTime::fromCalendar(2020, 6, 3, 1, 45, 18.0), 0.0, 1e-9);
  const CalendarTime utc = t.toUtc();
  EXPECT_EQ(utc.hour, 1);
  EXPECT_EQ(utc.minute, 45);
  EXPECT_NEAR(utc.second, 0.0, 1e-9);
  // BDT epoch: 2006-01-01 00:00:00 UTC = GPST + 14 s (BDS-SIS-ICD 5.1.3).
  const GnssTime bdt0 = GnssTime::fromBdtWeekTow(0, 0.0);
  EXPECT_NEAR(bdt0 - GnssTime::fromCalendar(2006, 1, 1, 0, 0, 14.0), 0.0, 1e-9);
  EXPECT_EQ(bdt0.bdtWeek(), 0);
  EXPECT_NEAR(bdt0.bdtTow(), 0.0, 1e-9);
  // GLONASS time = UTC + 3 h.
  const CalendarTime glo = t.toGlonassTime();
  EXPECT_EQ(glo.hour, 4);
  EXPECT_NEAR(GnssTime::fromGlonassTime(glo) - t, 0.0, 1e-9);
}

TEST(SatelliteId, ParsePrintOrderHash) {
  EXPECT_EQ(SatelliteId::parse("G05")->toString(), "G05");
  EXPECT_EQ(SatelliteId::parse(" 5")->toString(), "G05");  // RINEX 2
  EXPECT_EQ(SatelliteId::parse("G 5")->toString(), "G05");
  EXPECT_EQ(SatelliteId::parse("R24")->system, GnssSystem::kGlonass);
  EXPECT_EQ(SatelliteId::parse("C59")->prn, 59);
  EXPECT_EQ(SatelliteId::parse("J01")->system, GnssSystem::kQzss);
  EXPECT_FALSE(SatelliteId::parse("X05"));
  EXPECT_FALSE(SatelliteId::parse("G0A"));
  EXPECT_FALSE(SatelliteId::parse(""));
  std::unordered_set<std::int64_t> seen;
  for (GnssSystem s : {GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo, GnssSystem::kBeidou, GnssSystem::kQzss})
    for (int prn = 1; prn <= 63; ++prn) {
      const SatelliteId id{s, prn};
      EXPECT_TRUE(seen.insert(id.toIndex()).second);
      EXPECT_EQ(SatelliteId::fromIndex(id.toIndex()), id);
      EXPECT_EQ(SatelliteId::parse(id.toString()), id);
    }
  EXPECT_LT((SatelliteId{GnssSystem::kGps, 32}), (SatelliteId{GnssSystem::kGlonass, 1}));
  EXPECT_EQ(std::hash<SatelliteId>{}(SatelliteId{GnssSystem::kBeidou, 3}), std::hash<std::int64_t>{}(3003));
}

TEST(Geodesy, RoundTripAndEnu) {
  // Mosaic rover: lat/lon/h given in its README; round trip to 0.1 mm.
  const geodesy::Geodetic g{35.13469901 * std::numbers::pi / 180.0, 136.97757549 * std::numbers::pi / 180.0, 104.8626};
  const Eigen::Vector3d p = geodesy::geodeticToEcef(g);
  const geodesy::Geodetic back = geodesy::ecefToGeodetic(p);
  EXPECT_NEAR(back.latitude_rad, g.latitude_rad, 1e-11);
  EXPECT_NEAR(back.longitude_rad, g.longitude_rad, 1e-11);
  EXPECT_NEAR(back.height_m, g.height_m, 1e-4);
  // The equator/prime meridian point is (a, 0, 0).
  EXPECT_NEAR((geodesy::geodeticToEcef({0, 0, 0}) - Eigen::Vector3d(geodesy::kSemiMajorAxis, 0, 0)).norm(), 0.0, 1e-6);
  // A satellite straight up is at 90 deg; one due north on the horizon plane at azimuth 0.
  const Eigen::Matrix3d R = geodesy::rotationEcefToEnu(g);
  const ElevationAzimuth up = elevationAzimuth(p, p + 2e7 * R.row(2).transpose());
  EXPECT_NEAR(up.elevation, std::numbers::pi / 2.0, 1e-9);
  const ElevationAzimuth north = elevationAzimuth(p, p + 2e7 * R.row(1).transpose());
  EXPECT_NEAR(north.elevation, 0.0, 1e-9);
  EXPECT_NEAR(north.azimuth, 0.0, 1e-9);
  const ElevationAzimuth east = elevationAzimuth(p, p + 2e7 * R.row(0).transpose());
  EXPECT_NEAR(east.azimuth, std::numbers::pi / 2.0, 1e-9);
  EXPECT_TRUE(R.isUnitary(1e-12));
}

TEST(Geodesy, SagnacMatchesRotatedFrame) {
  // The range measured in ECEF at reception equals the inertial distance to the satellite
  // rotated by omega_e * tau: |R_z(omega tau) r_s - r_r| (first order in omega tau).
  const Eigen::Vector3d rx(-3817680.9841, 3562840.0688, 3650158.4543);
  const Eigen::Vector3d sat(-17381764.628, 7667642.562, 18413972.102);
  const double tau = (sat - rx).norm() / geodesy::kSpeedOfLight;
  const double a = geodesy::kEarthRotationRate * tau;
  Eigen::Matrix3d Rz;
  Rz << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
  const double exact = (Rz * sat - rx).norm();
  EXPECT_NEAR(geometricRange(sat, rx), exact, 2e-3);
  EXPECT_GT(std::fabs(sagnacCorrection(rx, sat)), 1.0);
}

}  // namespace
}  // namespace imgiv::gnss
