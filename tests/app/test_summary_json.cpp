// The JSON numbers (app/json_numbers.h) and summary.json (app::toJson): finite doubles read back
// bit for bit, a non-finite value is written null and read back as NaN, and the summary has the
// keys and nesting that tools/ and the tests read.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "imgiv/app/dataset_runner.h"
#include "imgiv/app/json_numbers.h"

namespace imgiv::app {
namespace {

using nlohmann::json;

TEST(JsonNumbers, FiniteDoublesRoundTripAndNonFiniteAreNull) {
  const double finite[] = {0.1, 1.0 / 3.0, -2.5e-3, 1403636579.758, 6.02214076e23, 1e-300,
                           std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()};
  for (double x : finite) {
    const json back = json::parse(nlohmann::ordered_json{{"v", jsonNumber(x)}}.dump());
    EXPECT_EQ(back.at("v").get<double>(), x);
    EXPECT_EQ(numberOrNaN(back, "v"), x);
  }
  const double non_finite[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  for (double x : non_finite) {
    const std::string text = nlohmann::ordered_json{{"v", jsonNumber(x)}}.dump();
    EXPECT_EQ(text, "{\"v\":null}");
    EXPECT_TRUE(std::isnan(numberOrNaN(json::parse(text), "v")));
  }
  EXPECT_THROW(numberOrNaN(json::parse("{\"v\":\"1.5\"}"), "v"), json::exception);
  EXPECT_THROW(numberOrNaN(json::parse("{}"), "v"), json::exception);
}

TEST(SummaryJson, KeysNestingAndUndefinedValues) {
  RunSummary s;
  s.gnss_epochs = 7;
  s.ok = 5;
  s.has_truth = true;
  s.smoother.epochs = 5;
  s.smoother.h_rms = 0.1234567890123456;
  s.nees_mean = std::numeric_limits<double>::quiet_NaN();
  s.integrity_enabled = true;
  s.integrity.paper_alongside = true;
  s.integrity.hpeb_paper_mean = std::numeric_limits<double>::infinity();
  s.integrity.mode_hpeb_mean["gnss"] = 3.25;
  FaultDetectionReport f;
  f.fault = {"gnss", "pseudorange", {"G05"}, 1403636579.25, 1403636599.25};
  f.excluded = {"gnss:G05"};
  s.integrity.faults.push_back(f);
  const json j = json::parse(toJson(s));
  EXPECT_EQ(j.at("gnss_epochs").get<int>(), 7);
  EXPECT_EQ(j.at("status").at("ok").get<int>(), 5);
  EXPECT_TRUE(j.at("has_truth").get<bool>());
  EXPECT_EQ(j.at("smoother").at("horizontal").at("rms").get<double>(), 0.1234567890123456);
  EXPECT_TRUE(j.at("nees_mean_3d").is_null());
  const json& in = j.at("integrity");
  EXPECT_TRUE(std::isnan(numberOrNaN(in.at("paper_variant"), "hpeb_mean")));
  EXPECT_EQ(in.at("mode_hpeb_mean").at("gnss").get<double>(), 3.25);
  const json& fault = in.at("faults").at(0);
  EXPECT_EQ(fault.at("sensor").get<std::string>(), "gnss");
  EXPECT_EQ(fault.at("start_gps_s").get<double>(), 1403636579.25);
  EXPECT_EQ(fault.at("latency_s").get<double>(), -1.0);
  EXPECT_EQ(fault.at("excluded").at(0).get<std::string>(), "gnss:G05");
  for (const char* key : {"output_epochs", "evaluated_epochs", "init_time_s", "vision", "spp", "smoother_where_spp",
                          "fraction_beyond_3sigma", "solve_time_s", "marginalizations",
                          "measurements_dropped_at_marginalization", "keyframes", "wall_time_s"})
    EXPECT_TRUE(j.contains(key)) << key;
}

}  // namespace
}  // namespace imgiv::app
