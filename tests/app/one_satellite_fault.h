#pragma once
// What a run with one injected satellite fault must report of it: one fault on one satellite,
// detected within 1 s, the right satellite named.
#include <gtest/gtest.h>

#include "imgiv/app/dataset_runner.h"

namespace imgiv::app::testing {

inline void expectTheSatelliteFaultDetected(const RunSummary& s) {
  ASSERT_EQ(s.integrity.faults.size(), 1u);
  const FaultDetectionReport& f = s.integrity.faults[0];
  ASSERT_EQ(f.fault.satellites.size(), 1u);
  EXPECT_TRUE(f.detected);
  EXPECT_LE(f.latency_s, 1.0);
  EXPECT_TRUE(f.right_satellite);
}

}  // namespace imgiv::app::testing
