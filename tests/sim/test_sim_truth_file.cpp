// The replay's truth readers (imgiv/sim/truth_file.h) against hand-written files: the values
// they give (ECEF of simple geodetic points, worked out by hand: on the equator at longitude 0
// the ECEF is (a + h, 0, 0), at longitude 90° (0, a + h, 0)), the TOW-only CSV resolved to the
// reference's week, and malformed lines named by file and line.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "imgiv/sim/handheld_carrier.h"
#include "imgiv/sim/replay_trajectory.h"
#include "imgiv/sim/truth_file.h"
#include "sim_test_support.h"

namespace {
namespace fs = std::filesystem;
using imgiv::gnss::GnssTime;
using namespace imgiv::sim;
constexpr double kA = 6378137.0;  // WGS-84 semi-major axis

fs::path writeFile(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}

// The message of what f throws (empty when it does not throw).
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

TEST(TruthFile, WeekTowCsvGivesTheGeodeticPointsInEcef) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_csv");
  const fs::path p = writeFile(dir, "gt.csv", "2109,270149,0,0,0\n2109,270150,0,90,100\n");
  const auto f = readWeekTowCsv(p.string(), GnssTime::fromWeekTow(2109, 270000));
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].time, GnssTime::fromWeekTow(2109, 270149));
  EXPECT_NEAR((f[0].p_ecef - Eigen::Vector3d(kA, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((f[1].p_ecef - Eigen::Vector3d(0, kA + 100, 0)).norm(), 0.0, 1e-6);
}

TEST(TruthFile, TowWrittenTwiceTakesTheReferenceWeek) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_tow");
  // GraphGNSSLib's groundTruth_TST.csv writes the TOW in both first columns.
  const fs::path p = writeFile(dir, "gt.csv", "270149,270149,22.299915404,114.177707462,4.89\n");
  EXPECT_EQ(readWeekTowCsv(p.string(), GnssTime::fromWeekTow(2109, 270000)).front().time, GnssTime::fromWeekTow(2109, 270149));
  // Near the end of a week, a small TOW is the next week's; near its start, a large one the last's.
  const fs::path q = writeFile(dir, "gt2.csv", "10,10,0,0,0\n");
  EXPECT_EQ(readWeekTowCsv(q.string(), GnssTime::fromWeekTow(2109, 604790)).front().time, GnssTime::fromWeekTow(2110, 10));
  const fs::path r = writeFile(dir, "gt3.csv", "604790,604790,0,0,0\n");
  EXPECT_EQ(readWeekTowCsv(r.string(), GnssTime::fromWeekTow(2109, 10)).front().time, GnssTime::fromWeekTow(2108, 604790));
}

TEST(TruthFile, MalformedCsvLinesNameFileLineAndField) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_bad");
  const GnssTime ref = GnssTime::fromWeekTow(2109, 270000);
  const fs::path a = writeFile(dir, "a.csv", "2109,270149,0,0,0\n# comment\n2109,270150,north,0,0\n");
  std::string e = errorOf([&] { readWeekTowCsv(a.string(), ref); });
  EXPECT_NE(e.find("a.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("lat"), std::string::npos) << e;
  const fs::path b = writeFile(dir, "b.csv", "2109,270149,0,0\n");
  e = errorOf([&] { readWeekTowCsv(b.string(), ref); });
  EXPECT_NE(e.find("b.csv:1:"), std::string::npos) << e;
  const fs::path c = writeFile(dir, "c.csv", "2109,270149,95,0,0\n");
  e = errorOf([&] { readWeekTowCsv(c.string(), ref); });
  EXPECT_NE(e.find("c.csv:1: lat"), std::string::npos) << e;
  const fs::path d = writeFile(dir, "d.csv", "2109,270150,0,0,0\n2109,270149,0,0,0\n");
  e = errorOf([&] { readWeekTowCsv(d.string(), ref); });
  EXPECT_NE(e.find("d.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("does not increase"), std::string::npos) << e;
}

TEST(TruthFile, RtklibPosGeodeticAndEcef) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_pos");
  const fs::path llh = writeFile(dir, "llh.pos",
                                 "% program   : RTKLIB ver.2.4.3\n"
                                 "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns\n"
                                 "2020/06/03 03:02:27.000    0.000000000    0.000000000     0.0000   1  10\n"
                                 "2020/06/03 03:02:28.000    0.000000000   90.000000000   100.0000   1  10\n");
  auto f = readRtklibPos(llh.string());
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].time, GnssTime::fromCalendar(2020, 6, 3, 3, 2, 27.0));
  EXPECT_NEAR((f[0].p_ecef - Eigen::Vector3d(kA, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((f[1].p_ecef - Eigen::Vector3d(0, kA + 100, 0)).norm(), 0.0, 1e-6);
  const fs::path xyz = writeFile(dir, "xyz.pos",
                                 "%  GPST          x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns\n"
                                 "2109 270149.000  -2418077.271  5386069.687  2405174.125   5  12\n");
  f = readRtklibPos(xyz.string());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].time, GnssTime::fromWeekTow(2109, 270149));
  EXPECT_NEAR((f[0].p_ecef - Eigen::Vector3d(-2418077.271, 5386069.687, 2405174.125)).norm(), 0.0, 1e-9);
}

TEST(TruthFile, MalformedPosLinesNameFileAndLine) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_pos_bad");
  const std::string header = "%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns\n";
  const fs::path a = writeFile(dir, "a.pos", header + "2020/06/03 03:02:27.000 0 0 0 1 10\n2020/06/03 03:02:28.000 0 x 0 1 10\n");
  std::string e = errorOf([&] { readRtklibPos(a.string()); });
  EXPECT_NE(e.find("a.pos:3: longitude"), std::string::npos) << e;
  const fs::path b = writeFile(dir, "b.pos", header + "2020/13/03 03:02:27.000 0 0 0 1 10\n");
  e = errorOf([&] { readRtklibPos(b.string()); });
  EXPECT_NE(e.find("b.pos:2: GPST"), std::string::npos) << e;
  const fs::path c = writeFile(dir, "c.pos", "2020/06/03 03:02:27.000 0 0 0 1 10\n");
  e = errorOf([&] { readRtklibPos(c.string()); });
  EXPECT_NE(e.find("c.pos:1: header"), std::string::npos) << e;
  const fs::path d = writeFile(dir, "d.pos", "%  UTC                  latitude(deg) longitude(deg)  height(m)\n");
  e = errorOf([&] { readRtklibPos(d.string()); });
  EXPECT_NE(e.find("d.pos:1: time"), std::string::npos) << e;
  const fs::path g = writeFile(dir, "g.pos", header + "2020/06/03 03:02:27.000 0 0\n");
  e = errorOf([&] { readRtklibPos(g.string()); });
  EXPECT_NE(e.find("g.pos:2: columns"), std::string::npos) << e;
}

TEST(TruthFile, DatasetGroundTruthUsesTheOriginBesideIt) {
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_gt");
  // Origin on the equator at longitude 0: east is ECEF +y, north +z, up +x.
  writeFile(dir, "config.yaml", "truth:\n  origin_ecef_m: [6378137, 0, 0]\n  yaw_w_to_enu_rad: 0\n");
  const fs::path gt = writeFile(dir, "groundtruth.csv",
                                "t_ns,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,b_g_x,b_g_y,b_g_z,b_a_x,b_a_y,b_a_z\n"
                                "1275188547004000000,1,2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const auto f = readDatasetGroundTruth(gt.string());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].time.nanoseconds(), 1275188547004000000);
  EXPECT_NEAR((f[0].p_ecef - Eigen::Vector3d(kA + 3, 1, 2)).norm(), 0.0, 1e-6);
  fs::remove(dir / "config.yaml");
  const std::string e = errorOf([&] { readDatasetGroundTruth(gt.string()); });
  EXPECT_NE(e.find("config.yaml"), std::string::npos) << e;
}

TEST(TruthFile, ReplayTruthSpecs) {
  const GnssTime ref = GnssTime::fromWeekTow(2109, 270000);
  const ReplayTruth s = readReplayTruth("static:0,90,100", ref);
  EXPECT_TRUE(s.is_static);
  EXPECT_NEAR((s.fixes.front().p_ecef - Eigen::Vector3d(0, kA + 100, 0)).norm(), 0.0, 1e-6);
  EXPECT_TRUE(readReplayTruth("static-ecef:-2418077.271,5386069.687,2405174.125", ref).is_static);
  EXPECT_NE(errorOf([&] { readReplayTruth("static:1,2", ref); }).find("three"), std::string::npos);
  EXPECT_NE(errorOf([&] { readReplayTruth("static:1,2,x", ref); }).find("value 3"), std::string::npos);
  EXPECT_NE(errorOf([&] { readReplayTruth("/no/such/truth.csv", ref); }).find("no such file"), std::string::npos);
  // A file whose rows all hold one point is a static truth.
  const fs::path dir = imgiv::sim::testing::scratchDir("truth_spec");
  const fs::path p = writeFile(dir, "gt.csv", "270149,270149,0,0,0\n270150,270150,0,0,0\n");
  EXPECT_TRUE(readReplayTruth(p.string(), ref).is_static);
  const fs::path q = writeFile(dir, "gt2.csv", "270149,270149,0,0,0\n270150,270150,0,0.001,0\n");
  const ReplayTruth m = readReplayTruth(q.string(), ref);
  EXPECT_FALSE(m.is_static);
  EXPECT_EQ(m.fixes.size(), 2u);
}

TEST(ReplayTrajectory, StaticRigidStandsStillAndSwayStaysWithinMillimetres) {
  const Eigen::Vector3d p(1, 2, 1.3);
  const auto rigid = ReplayTrajectory::standing(p, 0.3, StaticMotion::kRigid, 60, Eigen::Matrix3d::Identity(), 1);
  const auto sway = ReplayTrajectory::standing(p, 0.3, StaticMotion::kSway, 60, Eigen::Matrix3d::Identity(), 1);
  double max_sway = 0;
  for (double t = 0; t <= 60; t += 0.37) {
    const TrajectoryState a = rigid.evaluate(t);
    EXPECT_EQ(a.p_w, p);
    EXPECT_EQ(a.v_w.norm(), 0.0);
    EXPECT_EQ(a.omega_b.norm(), 0.0);
    max_sway = std::max(max_sway, (sway.evaluate(t).p_w - p).norm());
  }
  EXPECT_GT(max_sway, 1e-4);
  EXPECT_LT(max_sway, 0.01);
}

TEST(ReplayTrajectory, FittedFollowsAStraightWalkWithItsHeading) {
  // North-east at 1 m/s for 30 s: the spline reproduces a straight line (B-splines reproduce
  // linear functions) and the heading is 45°.
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 1, 0).normalized();
  for (int k = -2; k <= 32; ++k) {
    t.push_back(k);
    p.push_back(Eigen::Vector3d(0, 0, 1.3) + k * dir);
  }
  const auto tr = ReplayTrajectory::fitted(t, p, 30, Eigen::Matrix3d::Identity());
  for (double s : {5.0, 12.3, 25.0}) {
    const TrajectoryState st = tr.evaluate(s);
    EXPECT_NEAR((st.p_w - (Eigen::Vector3d(0, 0, 1.3) + s * dir)).norm(), 0.0, 1e-9) << s;
    EXPECT_NEAR((st.v_w - dir).norm(), 0.0, 1e-9) << s;
    // The carrier's x axis (forward) along the walk: R_wc = R_wb R_cbᵀ.
    const Eigen::Matrix3d R_wc = st.R_wb * handheldMounting(Eigen::Matrix3d::Identity()).transpose();
    EXPECT_NEAR((R_wc.col(0) - dir).norm(), 0.0, 1e-9) << s;
  }
}

}  // namespace
