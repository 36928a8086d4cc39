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
#include "imgiv/estimator/integrity_options.h"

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

// The risk budget and both risk readings in summary.json: every mode's line, the total equal to
// the sum of the lines' risks (added up here) and ≤ P_HMI.
TEST(SummaryJson, RiskBudgetAndReading) {
  RunSummary s;
  s.integrity_enabled = true;
  integrity::RiskConfig rc = integrity::RiskConfig::paper();
  rc.num_satellites = 20;
  s.integrity.budget = integrity::riskBudget(integrity::allocateRisk(rc));
  s.integrity.num_satellites_max = 20;
  s.integrity.risk = {"per_hour", 10.0, 360.0, false, 2.5e-10, 9e-8};
  const json in = json::parse(toJson(s)).at("integrity");
  const json& b = in.at("risk_budget");
  ASSERT_EQ(b.at("modes").size(), 9u);
  long double sum = 0;
  for (const json& l : b.at("modes")) {
    sum += l.at("risk").get<double>();
    if (l.at("monitored").get<bool>()) {
      EXPECT_LE(l.at("p_md_h").get<double>(), l.at("p_hmi_given_h").get<double>());
      EXPECT_TRUE(l.contains("k_h"));
    } else {
      EXPECT_TRUE(l.contains("note"));
    }
  }
  EXPECT_EQ(b.at("modes").back().at("mode").get<std::string>(), "GG");
  EXPECT_NEAR(static_cast<double>(sum), b.at("total").get<double>(), 1e-12 * b.at("total").get<double>());
  EXPECT_LE(sum, 1e-7L * (1 + 1e-12L));
  EXPECT_TRUE(b.at("closed").get<bool>());
  EXPECT_EQ(in.at("risk").at("unit").get<std::string>(), "per_hour");
  EXPECT_EQ(in.at("risk").at("samples_per_hour").get<double>(), 360.0);
}

// Per hour → per epoch over 3600 / error_correlation_s independent samples, closed form.
TEST(IntegrityOptions, PerHourRiskConvertsWithTheExposure) {
  estimator::IntegrityOptions io;
  EXPECT_EQ(io.perEpochRisk().p_hmi, 1e-7);  // default: the paper's values read per epoch
  io.risk_unit = estimator::RiskUnit::kPerHour;
  io.error_correlation_s = 10.0;
  EXPECT_EQ(io.samplesPerHour(), 360.0);
  const integrity::RiskConfig r = io.perEpochRisk();
  const long double expect = 1.0L - std::pow(1.0L - 1e-7L, 1.0L / 360.0L);
  EXPECT_NEAR(r.p_hmi, static_cast<double>(expect), 1e-9 * static_cast<double>(expect));
  EXPECT_EQ(r.p_imu, io.risk.p_imu);  // priors per epoch unless converted
  io.convert_priors = true;
  EXPECT_NEAR(io.perEpochRisk().p_imu, 1e-3 / 360.0, 1e-3 / 360.0 * 1e-3);
  io.p_md = 1e-4;
  EXPECT_EQ(io.perEpochRisk().p_md_limit, 1e-4);
}

}  // namespace
}  // namespace imgiv::app
