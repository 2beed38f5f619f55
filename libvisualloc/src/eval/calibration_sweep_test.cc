// The honest standard deviations on randomized worlds with corner noise
// correlated within a tag (eval/calibration_sweep.h): a few seeds of
// the 40 that `visualloc bench calibration` sweeps. Against the simulator's
// truth: every observable camera within 3 honest sigma, on every DOF.
#include "visualloc/eval/calibration_sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

class CalibrationSweep : public ::testing::TestWithParam<int> {};

TEST_P(CalibrationSweep, HonestSigmaCoversTheTruthWithCorrelatedCornerNoise) {
  CalibrationSweepOptions o;
  o.corner_noise_per_tag_px = 0.2;
  o.bootstrap_replicates = 20;
  const CalibrationSweepRow r = runCalibrationWorld(static_cast<std::uint64_t>(GetParam()), o);
  ASSERT_FALSE(r.stopped) << r.message;
  int observable = 0;
  for (const CalibrationSweepCamera& c : r.results) {
    std::printf("[ world %d, %s ] %s: error %.2f/%.2f/%.2f mm %.4f/%.4f/%.4f deg; honest sigma %.2f/%.2f/%.2f mm "
                "%.4f/%.4f/%.4f deg: max %.2f sigma (formal %.2f)%s\n",
                GetParam(), r.rig.c_str(), c.name.c_str(), c.error[0] * 1e3, c.error[1] * 1e3, c.error[2] * 1e3,
                c.error[3] / kDeg, c.error[4] / kDeg, c.error[5] / kDeg, c.stddev[0] * 1e3, c.stddev[1] * 1e3,
                c.stddev[2] * 1e3, c.stddev[3] / kDeg, c.stddev[4] / kDeg, c.stddev[5] / kDeg, c.max_ratio,
                c.max_formal_ratio, c.observable ? "" : " (reported weak)");
    if (!c.observable) continue;
    ++observable;
    EXPECT_LE(c.max_ratio, 3.0) << c.name;
    // The honest sigma is never below the formal one (it contains it).
    for (int i = 0; i < 6; ++i) EXPECT_GE(c.stddev[i], c.formal_stddev[i] * (1.0 - 1e-12)) << c.name << " DOF " << i;
  }
  EXPECT_GT(observable, 0);
  EXPECT_TRUE(r.within);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibrationSweep, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace visualloc
