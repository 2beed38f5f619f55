// Same data, same estimates (issue 14), without ROS: one simulated drive
// (warehouse_loop, seed 1, 20 s, from its sightings) replayed through the
// online loop (dataset_replay.h: OnlineLocalizer, odometry at its stamps)
// under several arrival models of the images: at their stamps, 20 ms and
// 60 ms late, one camera 40 ms later than the other (out of order), and the
// CLI's default (40 ms + 15 ms per camera). With output_delay_s = 0.1 s
// (LocalizerOptions::online) every estimate must agree with the
// at-their-stamps replay within 1 mm RMS (5 mm worst: measured 0.06 mm RMS,
// 0.42 mm worst; what is left comes from the first evaluation of an image
// against the filter as it was when it arrived: the joint solve's prior, the
// first fix), and be accurate against the simulator's ground truth. A latency
// beyond the delay is reported (status: images_after_output), and without
// the delay the estimates do depend on the latency (what the rule is for).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

struct Drive {
  SimulatedRun run;
  Dataset dataset;
};

const Drive& drive() {
  static const Drive d = [] {
    Drive out;
    const Scenario s = parseScenario("extends: warehouse_loop\n", "arrival_model_test", builtinScenarioDirs().front());
    SimulationOptions so;
    so.seed = 1;
    so.duration_s = 20.0;
    out.run = simulate(s, so);
    out.dataset = datasetOf(out.run);
    return out;
  }();
  return d;
}

ReplayResult replay(double latency_ms, double skew_ms, double output_delay_s) {
  LocalizerOptions o;
  o.online.output_delay_s = output_delay_s;
  ReplayOptions r;
  r.use_images = false;
  r.image_latency_ms = latency_ms;
  r.camera_latency_skew_ms = skew_ms;
  return replayDataset(drive().dataset, o, r);
}

struct Difference {
  long common = 0;
  double rms_m = 0.0, worst_m = 0.0;
};

// Position difference at the stamps both have.
Difference compare(const ReplayResult& a, const ReplayResult& b) {
  std::map<TimeNs, Eigen::Vector3d> by_stamp;
  for (const StampedPose& e : a.estimates) by_stamp[e.stamp_ns] = e.pose.translation();
  Difference d;
  double sum2 = 0.0;
  for (const StampedPose& e : b.estimates) {
    const auto it = by_stamp.find(e.stamp_ns);
    if (it == by_stamp.end()) continue;
    const double m = (e.pose.translation() - it->second).head<2>().norm();
    sum2 += m * m;
    d.worst_m = std::max(d.worst_m, m);
    ++d.common;
  }
  d.rms_m = d.common > 0 ? std::sqrt(sum2 / d.common) : 1e9;
  return d;
}

TEST(ArrivalModel, EstimatesDoNotDependOnTheImagesLatencyWithinTheOutputDelay) {
  const ReplayResult ref = replay(0.0, 0.0, 0.1);
  ASSERT_GT(ref.estimates.size(), 700u);
  const TrajectoryMetrics m = evaluateTrajectory(drive().run.groundtruth, ref.estimates);
  std::printf("at their stamps: %zu estimates, RMSE %.2f mm against the ground truth\n", ref.estimates.size(),
              1e3 * m.pos_rmse_m);
  EXPECT_LT(m.pos_rmse_m, 0.010);
  EXPECT_EQ(ref.status.images_after_output, 0);
  struct Model {
    double latency_ms, skew_ms;
  };
  for (const Model model : {Model{20, 0}, Model{60, 0}, Model{0, 40}, Model{40, 15}}) {
    const ReplayResult r = replay(model.latency_ms, model.skew_ms, 0.1);
    const Difference d = compare(ref, r);
    std::printf("latency %.0f ms, skew %.0f ms: %ld common estimates, %.3f mm RMS, %.3f mm worst\n", model.latency_ms,
                model.skew_ms, d.common, 1e3 * d.rms_m, 1e3 * d.worst_m);
    EXPECT_GE(d.common, static_cast<long>(ref.estimates.size()) - 2) << model.latency_ms << " ms";
    EXPECT_LT(d.rms_m, 0.001) << model.latency_ms << " ms, skew " << model.skew_ms;
    EXPECT_LT(d.worst_m, 0.005) << model.latency_ms << " ms, skew " << model.skew_ms;
    EXPECT_EQ(r.status.images_after_output, 0);
    EXPECT_EQ(r.status.measurements_applied, ref.status.measurements_applied);
    EXPECT_EQ(r.detected.size(), ref.detected.size());
  }
}

TEST(ArrivalModel, ALatencyBeyondTheOutputDelayIsReported) {
  // 150 ms late, 0.1 s delay: every image comes after the estimates at its
  // stamp went out. It is fused all the same and counted, not silently lost.
  const ReplayResult ref = replay(0.0, 0.0, 0.1);
  const ReplayResult late = replay(150.0, 0.0, 0.1);
  EXPECT_GT(late.status.images_after_output, late.status.images_with_tags / 2);
  EXPECT_EQ(late.status.measurements_applied, ref.status.measurements_applied);
  const Difference d = compare(ref, late);
  std::printf("150 ms late: %ld images after their estimates, %.3f mm RMS off\n", late.status.images_after_output,
              1e3 * d.rms_m);
}

TEST(ArrivalModel, WithoutTheDelayTheEstimatesDependOnTheLatency) {
  // The rule at work: published at once, an estimate lacks the images still
  // in flight (measured 2.8 mm RMS between 0 and 60 ms).
  const Difference d = compare(replay(0.0, 0.0, 0.0), replay(60.0, 0.0, 0.0));
  std::printf("no output delay, 0 vs 60 ms: %.3f mm RMS\n", 1e3 * d.rms_m);
  EXPECT_GT(d.rms_m, 0.001);
}

}  // namespace
}  // namespace visualloc
