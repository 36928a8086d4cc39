// Regression tests of the readers of untrusted input. Each file of inputs/ is an
// input that crashed a reader under the sanitizers (found by the fuzz/ targets, or by reading
// the code where noted); the fixed reader must reject it with a precise exception. Before the
// fix these inputs gave undefined behaviour (UBSan report, or a silent NaN/garbage result).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "imgiv/gnss/rinex_error.h"
#include "imgiv/gnss/rinex_navigation_reader.h"
#include "imgiv/gnss/rinex_observation_reader.h"
#include "imgiv/vision/camera_model.h"

namespace {

std::string input(const std::string& name) { return IMGIV_SOURCE_DIR "/tests/reliability/inputs/" + name; }

/// Runs f, which must throw E; returns the message.
template <typename E, typename F>
std::string thrownMessage(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw the wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "did not throw";
  return {};
}

using imgiv::gnss::RinexError;

// fuzz_rinex_navigation: a GPS record whose toe field reads 7.4e10 s went into
// GnssTime::fromWeekTow, whose int cast of the week count overflowed (UBSan float-cast-overflow
// at gnss_time.cpp:66). The reader now checks toe, the week and every integer-valued field.
TEST(ReaderRegressions, RinexNavigationToeOutOfRange) {
  const std::string path = input("rinex_navigation/toe_out_of_range.nav");
  const std::string msg = thrownMessage<RinexError>([&] { imgiv::gnss::readRinexNavigation(path); });
  EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("toe"), std::string::npos) << msg;
  EXPECT_NE(msg.find("is not a time of week"), std::string::npos) << msg;
}

// By reading (the fuzzer had not reached it yet): TIME OF FIRST OBS had no range check, a
// seconds field of 1e300 overflowed the same int cast.
TEST(ReaderRegressions, RinexObservationTimeOfFirstObsOutOfRange) {
  const std::string path = input("rinex_observation/time_of_first_obs_1e300.obs");
  const std::string msg = thrownMessage<RinexError>([&] { imgiv::gnss::readRinexObservation(path); });
  EXPECT_NE(msg.find(path + ":3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("TIME OF FIRST OBS date/time out of range"), std::string::npos) << msg;
}

// By reading: std::from_chars accepts "nan" and "inf", which no Fortran F14.3 field can hold;
// a NaN pseudorange went silently into the observations.
TEST(ReaderRegressions, RinexObservationNanValue) {
  const std::string path = input("rinex_observation/nan_observation.obs");
  const std::string msg = thrownMessage<RinexError>([&] { imgiv::gnss::readRinexObservation(path); });
  EXPECT_NE(msg.find(path + ":5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("got 'nan'"), std::string::npos) << msg;
}

// fuzz_camera_yaml: an imgiv config.yaml whose cam0 height is 4.2e130 passed the integer test
// of readInt and was cast to int (UBSan float-cast-overflow, camera_model_loader.cpp:85).
// Kalibr's resolution was cast without any check; both now go through positiveInt.
TEST(ReaderRegressions, CameraYamlHeightBeyondInt) {
  const std::string path = input("camera_yaml/height_beyond_int.yaml");
  const std::string msg =
      thrownMessage<std::runtime_error>([&] { imgiv::vision::loadCameraModel(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("field 'height' must be a positive integer"), std::string::npos) << msg;
}

}  // namespace
