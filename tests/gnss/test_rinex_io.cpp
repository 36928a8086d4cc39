// RINEX reading and writing: malformed input gives a RinexError naming file and line (or a
// counted skip), and read(write(x)) == x for observations and navigation data.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <imgiv/gnss/rinex_navigation_reader.h>
#include <imgiv/gnss/rinex_navigation_writer.h>
#include <imgiv/gnss/rinex_observation_reader.h>
#include <imgiv/gnss/rinex_observation_writer.h>
#include <imgiv/gnss/satellite_state.h>

#include "gnss_test_support.h"

namespace imgiv::gnss {
namespace {

std::string header3(const std::string& version = "3.04") {
  std::string h;
  h += rinexHeaderLine("     " + version + "           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
  h += rinexHeaderLine("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  h += rinexHeaderLine("E    2 C1C S1C", "SYS / # / OBS TYPES");
  h += rinexHeaderLine(" -3817680.9841  3562840.0688  3650158.4543", "APPROX POSITION XYZ");
  return h;
}
const std::string kEnd = rinexHeaderLine("", "END OF HEADER");
const std::string kEpoch = "> 2024 06 24 08 20  0.0000000  0  2\n";
const std::string kG05 = "G05  20000000.123 7 105000000.25611     -1234.567          45.000\n";
const std::string kE11 = "E11  21000000.456 5        40.250\n";

ObservationData readObs(const std::string& text) {
  std::istringstream is(text);
  return readRinexObservation(is, "test.obs");
}

/// The message of the RinexError thrown by f, or "" when none.
template <class F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const RinexError& e) {
    return e.what();
  }
  return "";
}

TEST(RinexObservationReader, ReadsValuesLliSsi) {
  const ObservationData d = readObs(header3() + kEnd + kEpoch + kG05 + kE11);
  ASSERT_EQ(d.epochs.size(), 1u);
  const auto* g = d.epochs[0].find({GnssSystem::kGps, 5});
  ASSERT_NE(g, nullptr);
  EXPECT_DOUBLE_EQ(g->find("C1C")->value, 20000000.123);
  EXPECT_EQ(g->find("C1C")->lli, 0);
  EXPECT_EQ(g->find("C1C")->ssi, 7);
  EXPECT_EQ(g->find("L1C")->lli, 1);
  EXPECT_EQ(g->find("L1C")->ssi, 1);
  EXPECT_DOUBLE_EQ(g->find("D1C")->value, -1234.567);
  EXPECT_DOUBLE_EQ(g->find("S1C")->value, 45.0);
  EXPECT_DOUBLE_EQ(d.epochs[0].find({GnssSystem::kGalileo, 11})->find("S1C")->value, 40.25);
  EXPECT_NEAR(d.header.approx_position_m.x(), -3817680.9841, 1e-9);
}

TEST(RinexObservationReader, EmptyFile) {
  const std::string msg = errorOf([] { readObs(""); });
  EXPECT_NE(msg.find("test.obs"), std::string::npos) << msg;
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
}

TEST(RinexObservationReader, WrongVersion) {
  const std::string msg = errorOf([] { readObs(header3("4.00") + kEnd); });
  EXPECT_NE(msg.find("test.obs:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unsupported RINEX version"), std::string::npos) << msg;
  const std::string msg2 = errorOf([] { readObs("this is not a RINEX file\n"); });
  EXPECT_NE(msg2.find("RINEX VERSION / TYPE"), std::string::npos) << msg2;
}

TEST(RinexObservationReader, MissingEndOfHeader) {
  const std::string msg = errorOf([] { readObs(header3()); });
  EXPECT_NE(msg.find("END OF HEADER"), std::string::npos) << msg;
  EXPECT_NE(msg.find("test.obs:4:"), std::string::npos) << msg;
}

TEST(RinexObservationReader, TruncatedEpoch) {
  // Two satellites announced, one present.
  const std::string msg = errorOf([] { readObs(header3() + kEnd + kEpoch + kG05); });
  EXPECT_NE(msg.find("truncated epoch"), std::string::npos) << msg;
  EXPECT_NE(msg.find("test.obs:"), std::string::npos) << msg;
  // A truncated epoch line (no satellite count).
  const std::string msg2 = errorOf([] { readObs(header3() + kEnd + "> 2024 06 24 08 20\n"); });
  EXPECT_NE(msg2.find("test.obs:6:"), std::string::npos) << msg2;
}

TEST(RinexObservationReader, NonNumericField) {
  std::string bad = kG05;
  bad.replace(10, 3, "1x3");
  const std::string msg = errorOf([&] { readObs(header3() + kEnd + kEpoch + bad + kE11); });
  EXPECT_NE(msg.find("test.obs:7:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
}

TEST(RinexObservationReader, EventFlagsAndUnknownSystemsAreCountedSkips) {
  const std::string event = "> 2024 06 24 08 20  0.5000000  4  2\n" + rinexHeaderLine("a comment", "COMMENT") +
                            rinexHeaderLine("another", "COMMENT");
  const std::string unknown = "> 2024 06 24 08 20  1.0000000  0  2\nX07  20000000.000\n" + kG05;
  const ObservationData d = readObs(header3() + kEnd + kEpoch + kG05 + kE11 + event + unknown);
  ASSERT_EQ(d.epochs.size(), 2u);
  EXPECT_EQ(d.skipped_event_records, 1);
  EXPECT_EQ(d.skipped_unknown_system, 1);
  EXPECT_EQ(d.epochs[1].satellites.size(), 1u);
  EXPECT_NEAR(d.epochs[1].time - d.epochs[0].time, 1.0, 1e-9);
}

TEST(RinexObservationReader, Rinex2GeonetFile) {
  const auto path = testing::dataDir() / "geonet-static" / "07590920.05o";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data set absent: " << path;
  const ObservationData d = readRinexObservation(path.string());
  EXPECT_EQ(d.header.version, 2.10);
  EXPECT_EQ(d.epochs.size(), 120u);  // as its README says
  const auto& types = d.header.obs_types.at(GnssSystem::kGps);
  EXPECT_EQ(types, (std::vector<std::string>{"L1C", "C1C", "L2W", "C2W"}));
  const auto* g3 = d.epochs[0].find({GnssSystem::kGps, 3});
  ASSERT_NE(g3, nullptr);
  EXPECT_DOUBLE_EQ(g3->find("C1C")->value, 24767686.375);
  EXPECT_EQ(g3->find("C2W")->lli, 4);  // LLI bit 2: under anti-spoofing
  EXPECT_EQ(g3->find("C2W")->ssi, 0);
}

TEST(RinexNavigationReader, BadInput) {
  auto read = [](const std::string& text) {
    std::istringstream is(text);
    return readRinexNavigation(is, "test.nav");
  };
  const std::string head = rinexHeaderLine("     3.04           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
  const std::string rec = "G05 2024 06 24 10 00 00-1.774230040610E-04-1.364242052659E-12 0.000000000000E+00\n";
  const std::string orbit = "     7.200000000000E+01-9.821875000000E+01 4.293035965037E-09 1.714815412488E+00\n";
  EXPECT_NE(errorOf([&] { read(""); }).find("empty"), std::string::npos);
  EXPECT_NE(errorOf([&] { read(head); }).find("END OF HEADER"), std::string::npos);
  const std::string trunc = errorOf([&] { read(head + kEnd + rec + orbit + orbit); });
  EXPECT_NE(trunc.find("truncated navigation record"), std::string::npos) << trunc;
  EXPECT_NE(trunc.find("test.nav:"), std::string::npos) << trunc;
  std::string bad = orbit;
  bad.replace(8, 3, "abc");
  const std::string nonnum = errorOf([&] { read(head + kEnd + rec + bad); });
  EXPECT_NE(nonnum.find("test.nav:4:"), std::string::npos) << nonnum;
  EXPECT_NE(nonnum.find("expected a number"), std::string::npos) << nonnum;
  // SBAS records (3 orbit lines) are skipped and counted.
  NavigationReadStats stats;
  std::istringstream is(head + kEnd + "S20 2024 06 24 10 00 00 0.0 0.0 0.0\n" + orbit + orbit + orbit);
  const NavigationData nav = readRinexNavigation(is, "test.nav", &stats);
  EXPECT_EQ(stats.skipped_unknown_system, 1);
  EXPECT_EQ(nav.size(), 0u);
}

TEST(RinexObservationWriter, RoundTripIsLossless) {
  ObservationHeader h;
  h.program = "imgiv sim";
  h.marker_name = "SIM";
  h.receiver_type = "SIMULATED";
  h.approx_position_m = {-2418078.8488, 5386070.4273, 2405174.1501};
  h.obs_types[GnssSystem::kGps] = {"C1C", "L1C", "D1C", "S1C"};
  h.obs_types[GnssSystem::kGlonass] = {"C1C", "L1C", "D1C", "S1C"};
  h.obs_types[GnssSystem::kGalileo] = {"C1C", "L1C", "D1C", "S1C", "C7Q", "L7Q", "D7Q", "S7Q", "C5Q", "L5Q", "D5Q", "S5Q", "C6C", "S6C"};
  h.obs_types[GnssSystem::kBeidou] = {"C2I", "L2I", "D2I", "S2I"};
  h.obs_types[GnssSystem::kQzss] = {"C1C", "S1C"};
  h.glonass_slots = {{1, 1}, {2, -4}, {3, 5}, {11, 0}, {12, -1}, {17, 4}, {18, -3}, {24, 2}, {7, 5}};
  h.interval_s = 1.0;
  h.leap_seconds = 18;
  h.time_of_first_obs = GnssTime::fromCalendar(2020, 6, 3, 3, 2, 27.004);
  std::vector<ObservationEpoch> epochs;
  for (int k = 0; k < 3; ++k) {
    ObservationEpoch e;
    e.time = GnssTime::fromCalendar(2020, 6, 3, 3, 2, 27.004 + k);
    e.receiver_clock_offset_s = k == 1 ? 1.23456789e-4 : 0.0;  // F15.12
    for (auto [sys, prn] : std::vector<std::pair<GnssSystem, int>>{{GnssSystem::kGps, 5}, {GnssSystem::kGlonass, 24},
                                                                  {GnssSystem::kGalileo, 11}, {GnssSystem::kBeidou, 59},
                                                                  {GnssSystem::kQzss, 2}}) {
      SatelliteObservation so;
      so.sat = {sys, prn};
      int i = 0;
      for (const auto& code : h.obs_types[sys]) {
        if ((i++ + k) % 5 == 4) continue;  // some values missing
        ObservationValue v;
        v.value = std::round((2.1e7 + 1234.5678 * (i + 3 * k)) * (code[0] == 'S' ? 1e-6 : 1.0) * 1000.0) / 1000.0;
        if (code[0] == 'D') v.value = -1234.567 + i;
        v.lli = (i + k) % 3;
        v.ssi = (i + k) % 10;
        so.values[code] = v;
      }
      e.satellites.push_back(so);
    }
    epochs.push_back(e);
  }
  std::ostringstream os;
  RinexObservationWriter w(os);
  w.writeHeader(h);
  for (const auto& e : epochs) w.writeEpoch(e);
  const ObservationData d = readObs(os.str());
  EXPECT_EQ(d.header.obs_types, h.obs_types);
  EXPECT_EQ(d.header.glonass_slots, h.glonass_slots);
  EXPECT_EQ(d.header.leap_seconds, h.leap_seconds);
  EXPECT_EQ(d.header.marker_name, h.marker_name);
  EXPECT_NEAR((d.header.approx_position_m - h.approx_position_m).norm(), 0.0, 1e-9);
  EXPECT_NEAR(*d.header.time_of_first_obs - *h.time_of_first_obs, 0.0, 1e-9);
  ASSERT_EQ(d.epochs.size(), epochs.size());
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    EXPECT_NEAR(d.epochs[k].time - epochs[k].time, 0.0, 1e-9);
    EXPECT_NEAR(d.epochs[k].receiver_clock_offset_s, epochs[k].receiver_clock_offset_s, 1e-15);
    ASSERT_EQ(d.epochs[k].satellites.size(), epochs[k].satellites.size());
    for (std::size_t s = 0; s < epochs[k].satellites.size(); ++s) {
      const auto& a = epochs[k].satellites[s];
      const auto& b = d.epochs[k].satellites[s];
      EXPECT_EQ(a.sat, b.sat);
      ASSERT_EQ(a.values.size(), b.values.size()) << a.sat.toString();
      for (const auto& [code, v] : a.values) {
        const ObservationValue* r = b.find(code);
        ASSERT_NE(r, nullptr) << code;
        EXPECT_NEAR(r->value, v.value, 1e-9);
        EXPECT_EQ(r->lli, v.lli);
        EXPECT_EQ(r->ssi, v.ssi);
      }
    }
  }
  // Writing what was read gives the same text.
  std::ostringstream os2;
  RinexObservationWriter w2(os2);
  w2.writeHeader(d.header);
  for (const auto& e : d.epochs) w2.writeEpoch(e);
  EXPECT_EQ(os2.str(), os.str());
}

TEST(RinexNavigationWriter, RoundTripOfRealMixedFile) {
  const auto path = testing::dataDir() / "mosaic-x5-static" / "base.nav";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data set absent: " << path;
  const NavigationData nav = readRinexNavigation(path.string());
  ASSERT_GT(nav.size(), 50u);
  std::ostringstream os;
  writeRinexNavigation(os, nav);
  std::istringstream is(os.str());
  const NavigationData back = readRinexNavigation(is, "written.nav");
  ASSERT_EQ(back.size(), nav.size());
  ASSERT_TRUE(back.gps_klobuchar.has_value());
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(back.gps_klobuchar->alpha[i], nav.gps_klobuchar->alpha[i]);
    EXPECT_DOUBLE_EQ(back.gps_klobuchar->beta[i], nav.gps_klobuchar->beta[i]);
  }
  EXPECT_EQ(back.leap_seconds, nav.leap_seconds);
  auto rel = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(1.0, std::fabs(b)) + 1e-24; };
  for (const auto& [sat, list] : nav.kepler()) {
    const auto& other = back.kepler().at(sat);
    ASSERT_EQ(other.size(), list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const KeplerEphemeris &a = list[i], &b = other[i];
      EXPECT_EQ(a.toe, b.toe) << sat.toString();
      EXPECT_EQ(a.toc, b.toc) << sat.toString();
      for (auto [x, y] : {std::pair{a.sqrt_a, b.sqrt_a}, {a.e, b.e}, {a.i0, b.i0}, {a.omega0, b.omega0}, {a.omega, b.omega},
                          {a.m0, b.m0}, {a.delta_n, b.delta_n}, {a.idot, b.idot}, {a.omega_dot, b.omega_dot},
                          {a.cuc, b.cuc}, {a.cus, b.cus}, {a.crc, b.crc}, {a.crs, b.crs}, {a.cic, b.cic}, {a.cis, b.cis},
                          {a.af0, b.af0}, {a.af1, b.af1}, {a.af2, b.af2}, {a.tgd[0], b.tgd[0]}, {a.tgd[1], b.tgd[1]},
                          {a.ura_m, b.ura_m}})
        EXPECT_TRUE(rel(x, y)) << sat.toString() << " " << x << " vs " << y;
      EXPECT_EQ(a.iode, b.iode);
      EXPECT_EQ(a.health, b.health);
      EXPECT_EQ(a.data_source, b.data_source);
      EXPECT_EQ(a.week, b.week);
    }
  }
  for (const auto& [sat, list] : nav.glonass()) {
    const auto& other = back.glonass().at(sat);
    ASSERT_EQ(other.size(), list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      EXPECT_EQ(list[i].toe, other[i].toe) << sat.toString();
      EXPECT_NEAR((list[i].position_m - other[i].position_m).norm(), 0.0, 1e-6);
      EXPECT_NEAR((list[i].velocity_mps - other[i].velocity_mps).norm(), 0.0, 1e-9);
      EXPECT_TRUE(rel(list[i].tau_n, other[i].tau_n));
      EXPECT_EQ(list[i].frequency_channel, other[i].frequency_channel);
      EXPECT_NEAR(list[i].frame_time - other[i].frame_time, 0.0, 1e-6);
    }
  }
  std::ostringstream os2;
  writeRinexNavigation(os2, back);
  EXPECT_EQ(os2.str(), os.str());
}

TEST(RinexNavigationReader, MergesPerSystemFiles) {
  const auto dir = testing::dataDir() / "f9p-static-hongkong";
  if (!std::filesystem::exists(dir / "hksc155c.20n")) GTEST_SKIP() << "data set absent: " << dir;
  std::vector<std::string> files;
  for (const char* f : {"hksc155c.20n", "hksc155c.20g", "hksc155c.20l", "hksc155c.20b", "hksc155d.20n", "hksc155d.20g",
                        "hksc155d.20l", "hksc155d.20b"})
    files.push_back((dir / f).string());
  const NavigationData nav = readRinexNavigationFiles(files);
  std::set<GnssSystem> systems;
  for (const auto& [sat, l] : nav.kepler()) systems.insert(sat.system);
  for (const auto& [sat, l] : nav.glonass()) systems.insert(sat.system);
  EXPECT_EQ(systems, (std::set<GnssSystem>{GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo, GnssSystem::kBeidou}));
  EXPECT_TRUE(nav.gps_klobuchar.has_value());
  EXPECT_TRUE(nav.beidou_klobuchar.has_value());
  EXPECT_EQ(nav.leap_seconds, 18);
  // The hour-03 file repeats some hour-02 records: merged without duplicates.
  for (const auto& [sat, l] : nav.kepler())
    for (std::size_t i = 1; i < l.size(); ++i)
      EXPECT_FALSE(l[i].toe == l[i - 1].toe && l[i].iode == l[i - 1].iode && l[i].data_source == l[i - 1].data_source);
  // BeiDou toe is BDT on the air: in GPST it is 14 s later than the BDT seconds of week.
  const auto& c01 = nav.kepler().at({GnssSystem::kBeidou, 1}).front();
  EXPECT_NEAR(c01.toe.tow() - c01.toe_sow, 14.0, 1e-9);
}


// RINEX 4.00 navigation: tests/gnss/data/mixed_v400.nav holds the ephemerides of
// mixed_v305.nav (GPS and QZSS LNAV, Galileo INAV, BeiDou D2 GEO and D1, GLONASS FDMA, from a
// mosaic-X5 base file) under '> EPH' lines, the 3.05 header's Klobuchar and NeQuick
// coefficients as '> ION' records, and records to skip (STO, a GPS CNAV ephemeris, EOP). Every
// satellite's position and clock from the two files agree to 1 mm over ±1 h of its toe.
TEST(RinexNavigationReader, Version400EphemeridesEqualTheVersion305Ones) {
  const std::string dir = std::string(IMGIV_SOURCE_DIR) + "/tests/gnss/data/";
  NavigationReadStats s3, s4;
  const NavigationData v3 = readRinexNavigation(dir + "mixed_v305.nav", &s3);
  const NavigationData v4 = readRinexNavigation(dir + "mixed_v400.nav", &s4);
  EXPECT_EQ(s3.records, 6);
  EXPECT_EQ(s4.records, 6);
  EXPECT_EQ(s4.skipped_unknown_system, 3);  // STO, CNAV, EOP
  ASSERT_EQ(v3.size(), 6u);
  ASSERT_EQ(v4.size(), v3.size());
  ASSERT_TRUE(v3.gps_klobuchar && v4.gps_klobuchar);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(v4.gps_klobuchar->alpha[i], v3.gps_klobuchar->alpha[i], 1e-4 * std::fabs(v3.gps_klobuchar->alpha[i]));
    EXPECT_NEAR(v4.gps_klobuchar->beta[i], v3.gps_klobuchar->beta[i], 1e-4 * std::fabs(v3.gps_klobuchar->beta[i]));
  }
  ASSERT_TRUE(v3.galileo_nequick && v4.galileo_nequick);
  EXPECT_NEAR((*v4.galileo_nequick)[0], 161.75, 1e-9);
  int compared = 0;
  for (const auto& [sat, ephs] : v3.kepler()) {
    ASSERT_EQ(v4.kepler().count(sat), 1u) << sat.toString();
    const KeplerEphemeris& a = ephs.front();
    const KeplerEphemeris& b = v4.kepler().at(sat).front();
    EXPECT_EQ(a.source, b.source) << sat.toString();
    for (double dt = -3600.0; dt <= 3600.0; dt += 600.0) {
      const SatelliteState pa = computeSatelliteState(a, a.toe + dt), pb = computeSatelliteState(b, a.toe + dt);
      EXPECT_LT((pa.position_m - pb.position_m).norm(), 1e-3) << sat.toString() << " " << dt;
      EXPECT_NEAR(pa.clock_bias_s, pb.clock_bias_s, 1e-12);
      ++compared;
    }
  }
  EXPECT_EQ(v4.kepler().at({GnssSystem::kBeidou, 1}).front().source, EphemerisSource::kBeidouD2);
  EXPECT_EQ(v4.kepler().at({GnssSystem::kBeidou, 6}).front().source, EphemerisSource::kBeidouD1);
  for (const auto& [sat, ephs] : v3.glonass()) {
    ASSERT_EQ(v4.glonass().count(sat), 1u) << sat.toString();
    const GlonassEphemeris& a = ephs.front();
    for (double dt = -900.0; dt <= 900.0; dt += 300.0) {
      const SatelliteState pa = computeSatelliteState(a, a.toe + dt);
      const SatelliteState pb = computeSatelliteState(v4.glonass().at(sat).front(), a.toe + dt);
      EXPECT_LT((pa.position_m - pb.position_m).norm(), 1e-3) << sat.toString() << " " << dt;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 5 * 13 + 7);
}

// A RINEX 4.00 body line that is not a '>' record line is an error naming the file and line.
TEST(RinexNavigationReader, Version400RecordWithoutItsLineIsAnError) {
  const std::string head = rinexHeaderLine("     4.00           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
  std::istringstream is(head + kEnd + "G05 2024 06 24 10 00 00-1.774230040610E-04-1.364242052659E-12 0.0\n");
  const std::string err = errorOf([&] { readRinexNavigation(is, "v4.nav"); });
  EXPECT_NE(err.find("v4.nav:3:"), std::string::npos) << err;
  EXPECT_NE(err.find("'> EPH G05 LNAV'"), std::string::npos) << err;
}
}  // namespace
}  // namespace imgiv::gnss
