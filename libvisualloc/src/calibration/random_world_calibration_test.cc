// The calibration on randomized worlds (sim/random_world.h): rigs of 1-4
// pinhole / plumb_bob / equidistant cameras, any mount, any rate, odometry
// with all four noise terms and systematic errors drawn within what real
// AGVs show. Each world is driven as the README tells a user to drive for a
// calibration (sim/calibration_drive.h: every side of the loop up and down,
// turns on the spot at both ends and at the corners, 0.5 m/s), and
// calibrated against the simulator's truth:
//   - none fixed, every camera started 5 cm / 5 deg off (a tape-measured mount);
//   - the most-seen camera fixed, the others started 5 cm / 5 deg off;
//   - none fixed, every camera started 20 cm / 10 deg off (a wrong mount).
// Issue #13's bar: every camera the drive observes within 3 mm / 0.1 deg of
// the truth AND within 3 reported sigma per DOF; the wrong start converges
// to the same rig (within 0.2 mm / 0.005 deg) or stops with an error
// (CalibrationResult::errors, what `visualloc calibrate` exits 1 on), never
// a wrong camera without one. A camera the data do not observe must be
// reported so (CameraCalibration::observable false, and a warning naming it),
// and is counted, never passed silently.
//
// CI runs worlds 1-8 (EightWorlds...: scripts/benchmark --only
// calibration_worlds measures its figures); the 24-world sweep (Sweep...)
// runs only when its figures are measured (scripts/benchmark --only
// calibration_sweep) or with VISUALLOC_CALIBRATION_SWEEP=1. They bind the
// README's table and doc/sweeps.md's (doc/figures.yaml calibration_worlds.*).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "calibration/calibration_test_scene.h"
#include "testing/figures.h"
#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/sim/calibration_drive.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMaxPosM = 0.003, kMaxRotRad = 0.1 * kDeg, kSigmas = 3.0;
// The wrong start's run must end where the near start's did, or stop.
constexpr double kSamePosM = 0.0002, kSameRotRad = 0.005 * kDeg;

// What one world gave, over its calibrations (the figures of a group add these).
struct WorldTally {
  int cameras = 0;          // camera results judged (none fixed + one fixed)
  int observed = 0;         // reported observable
  int within_bar = 0;       // observed and within 3 mm / 0.1 deg of the truth
  int within_sigma = 0;     // observed and within 3 reported sigma on every DOF
  int not_observable = 0;   // reported not observable (with a warning)
  int stopped = 0;          // runs with the near start that stopped with an error
  int wrong_start_same = 0;     // wrong-start runs that ended at the near start's rig
  int wrong_start_stopped = 0;  // wrong-start runs that stopped with an error
  double worst_pos_m = 0.0, worst_rot_deg = 0.0, worst_sigma = 0.0;
};

Rig startedOff(const Rig& truth, const std::vector<std::string>& fixed, double dist_m, double angle_rad,
               unsigned seed) {
  Rig initial = truth;
  for (std::size_t c = 0; c < initial.cameras.size(); ++c) {
    if (std::find(fixed.begin(), fixed.end(), initial.cameras[c].name) != fixed.end()) continue;
    initial.cameras[c].T_base_camera =
        calib_test::perturbed(truth.cameras[c].T_base_camera, dist_m, angle_rad, seed + static_cast<unsigned>(c));
  }
  return initial;
}

// What the drive shows a camera: its sightings and their median tag edge [px].
std::string cameraSightings(const SimulatedRun& run, const std::string& camera) {
  std::vector<double> edges;
  for (const Sighting& s : run.sightings) {
    if (s.camera != camera) continue;
    double e = 0.0;
    for (int k = 0; k < 4; ++k) e += (s.corners_px[k] - s.corners_px[(k + 1) % 4]).norm() / 4.0;
    edges.push_back(e);
  }
  if (edges.empty()) return "0 sightings";
  std::sort(edges.begin(), edges.end());
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%zu sightings, tag edge median %.0f px (10 %%: %.0f px)", edges.size(),
                edges[edges.size() / 2], edges[edges.size() / 10]);
  return buf;
}

// Checks every estimated camera of `r` against the truth; adds to `t`.
void judge(const SimulatedRun& run, const CalibrationResult& r, const std::string& label, WorldTally* t) {
  for (std::size_t c = 0; c < r.cameras.size(); ++c) {
    const CameraCalibration& cc = r.cameras[c];
    if (cc.fixed) continue;
    ++t->cameras;
    const Pose3& want = run.rig.cameras[c].T_base_camera;
    const Eigen::Vector3d e = cc.T_base_camera.translation() - want.translation();
    const Eigen::AngleAxisd d(cc.T_base_camera.linear() * want.linear().transpose());
    const Eigen::Vector3d e_rot = d.angle() * d.axis();  // about the base axes
    std::printf("[ %s ] %s (%s): off by %.2f/%.2f/%.2f mm, %.4f deg; std %.2f/%.2f/%.2f mm, %.4f/%.4f/%.4f deg%s\n",
                label.c_str(), cc.name.c_str(), cameraSightings(run, cc.name).c_str(), e.x() * 1e3, e.y() * 1e3,
                e.z() * 1e3, d.angle() / kDeg, cc.stddev[0] * 1e3, cc.stddev[1] * 1e3, cc.stddev[2] * 1e3,
                cc.stddev[3] / kDeg, cc.stddev[4] / kDeg, cc.stddev[5] / kDeg,
                cc.observable ? "" : " (reported NOT OBSERVABLE)");
    if (!cc.observable) {
      // Reported: the user is told (a warning naming the camera); not claimed.
      bool warned = false;
      for (const std::string& w : r.warnings) warned = warned || w.rfind("camera " + cc.name + ":", 0) == 0;
      EXPECT_TRUE(warned) << label << " " << cc.name << ": not observable but no warning says so";
      ++t->not_observable;
      continue;
    }
    ++t->observed;
    ASSERT_TRUE(cc.has_stddev) << label << " " << cc.name;
    double ratio = 0.0;
    for (int i = 0; i < 3; ++i) {
      ratio = std::max({ratio, std::abs(e[i]) / cc.stddev[i], std::abs(e_rot[i]) / cc.stddev[3 + i]});
      EXPECT_LT(std::abs(e[i]), kSigmas * cc.stddev[i]) << label << " " << cc.name << " axis " << i;
      EXPECT_LT(std::abs(e_rot[i]), kSigmas * cc.stddev[3 + i]) << label << " " << cc.name << " rotation axis " << i;
    }
    EXPECT_LT(e.norm(), kMaxPosM) << label << " " << cc.name;
    EXPECT_LT(d.angle(), kMaxRotRad) << label << " " << cc.name;
    t->within_bar += e.norm() < kMaxPosM && d.angle() < kMaxRotRad;
    t->within_sigma += ratio < kSigmas;
    t->worst_pos_m = std::max(t->worst_pos_m, e.norm());
    t->worst_rot_deg = std::max(t->worst_rot_deg, d.angle() / kDeg);
    t->worst_sigma = std::max(t->worst_sigma, ratio);
  }
}

CalibrationResult calibrate(const SimulatedRun& run, const Rig& initial, const std::vector<std::string>& fixed,
                            bool covariance = true) {
  CalibrationOptions opt;
  opt.fixed_cameras = fixed;
  opt.compute_covariance = covariance;
  const CalibrationResult r = calibrateExtrinsics(run.map, initial, run.sightings, run.odometry, opt);
  std::printf("  (solved in %.1f s)\n", r.solve_time_s);
  return r;
}

// The three calibrations of world `seed` on its calibration drive.
WorldTally calibrateWorld(int seed, std::string* group) {
  WorldTally t;
  const Scenario world = calibrationDriveOf(randomWorldScenario(static_cast<std::uint64_t>(seed)));
  *group = rigModelsLabel(world);
  if (group->find('+') != std::string::npos) *group = "mixed";
  SimulationOptions so;
  so.seed = static_cast<std::uint64_t>(seed);
  const SimulatedRun run = simulate(world, so);
  std::printf("world %d (%s): %zu sightings, %.0f m driven\n%s", seed, group->c_str(), run.sightings.size(),
              run.driven_m, describeWorld(world).c_str());
  const std::string w = "world " + std::to_string(seed);

  // None fixed, near start.
  const CalibrationResult near = calibrate(run, startedOff(run.rig, {}, 0.05, 5 * kDeg, 300), {});
  for (const std::string& m : near.warnings) std::printf("  warning: %s\n", m.c_str());
  {
    const OdometryNoiseSpec& n = world.noise.odometry;
    const OdometryNoiseModel& e = near.odometry_noise;
    std::printf("  used: frames %d of %d (%d dropped, %d uninformative), sightings %d of %d (%d rejected), %d odometry "
                "links; corner noise %.2f px (truth %.2f); odometry noise a1 %.4f (%.4f) a2 %.4f (%.4f) m, a3 %.4f "
                "(%.4f) a4 %.4f (%.4f) rad\n",
                near.frames_used, near.frames_total, near.frames_dropped, near.frames_uninformative,
                near.sightings_used, near.sightings_total, near.sightings_rejected, near.odometry_links,
                near.pixel_sigma_px, world.noise.pixel_noise_px, e.distance_m_per_sqrt_m,
                n.distance_noise_m_per_sqrt_m, e.distance_m_per_sqrt_rad, n.distance_noise_m_per_sqrt_rad,
                e.heading_rad_per_sqrt_rad, n.yaw_noise_deg_per_sqrt_rad * kDeg, e.heading_rad_per_sqrt_m,
                n.yaw_noise_deg_per_sqrt_m * kDeg);
  }
  if (!near.errors.empty()) {
    ++t.stopped;
    ADD_FAILURE() << w << ", none fixed, start 5 cm / 5 deg off: stopped: " << near.errors.front();
  } else {
    judge(run, near, w + ", none fixed", &t);
  }

  // The most-seen camera fixed (a fixed camera that sees nothing fixes nothing).
  if (run.rig.cameras.size() >= 2) {
    std::vector<int> seen(run.rig.cameras.size(), 0);
    for (const Sighting& sg : run.sightings) ++seen[run.rig.indexOf(sg.camera)];
    const std::string most = run.rig.cameras[std::max_element(seen.begin(), seen.end()) - seen.begin()].name;
    const CalibrationResult r = calibrate(run, startedOff(run.rig, {most}, 0.05, 5 * kDeg, 400), {most});
    if (!r.errors.empty()) {
      ++t.stopped;
      ADD_FAILURE() << w << ", " << most << " fixed: stopped: " << r.errors.front();
    } else {
      judge(run, r, w + ", " + most + " fixed", &t);
    }
  }

  // None fixed, the wrong start: the same rig as from the near start, or an
  // error (the guards do not need the covariance: skipped, to save CI time).
  const CalibrationResult wrong = calibrate(run, startedOff(run.rig, {}, 0.20, 10 * kDeg, 500), {}, false);
  if (!wrong.errors.empty()) {
    ++t.wrong_start_stopped;
    std::printf("[ %s, start 20 cm / 10 deg off ] stopped: %s\n", w.c_str(), wrong.errors.front().c_str());
  } else if (near.errors.empty()) {
    bool same = true;
    for (std::size_t c = 0; c < wrong.cameras.size(); ++c) {
      const double dp = (wrong.cameras[c].T_base_camera.translation() - near.cameras[c].T_base_camera.translation()).norm();
      const double dr = rotationAngleBetween(wrong.cameras[c].T_base_camera.linear(), near.cameras[c].T_base_camera.linear());
      std::printf("[ %s, start 20 cm / 10 deg off ] %s: %.3f mm / %.4f deg from the near start's%s\n", w.c_str(),
                  wrong.cameras[c].name.c_str(), dp * 1e3, dr / kDeg,
                  near.cameras[c].observable ? "" : " (not observable)");
      if (!near.cameras[c].observable) continue;
      EXPECT_LT(dp, kSamePosM) << w << " " << wrong.cameras[c].name << ": the wrong start ended elsewhere, no error";
      EXPECT_LT(dr, kSameRotRad) << w << " " << wrong.cameras[c].name << ": the wrong start ended elsewhere, no error";
      same = same && dp < kSamePosM && dr < kSameRotRad;
    }
    t.wrong_start_same += same;
  }
  std::printf("world %d: %d cameras, %d observed: %d within 3 mm / 0.1 deg, %d within 3 sigma; %d not observable; "
              "worst %.2f mm / %.4f deg / %.2f sigma; wrong start: %s\n",
              seed, t.cameras, t.observed, t.within_bar, t.within_sigma, t.not_observable, t.worst_pos_m * 1e3,
              t.worst_rot_deg, t.worst_sigma, t.wrong_start_stopped ? "stopped" : t.wrong_start_same ? "same" : "ELSEWHERE");
  return t;
}

// The README's table: per group of rigs (and "all") the counts exactly,
// the worst errors within 1.3x (testing::Band).
void checkFigures(const std::string& prefix, const std::map<std::string, std::vector<WorldTally>>& groups) {
  using testing::Band;
  std::map<std::string, std::vector<WorldTally>> with_all = groups;
  for (const auto& [g, v] : groups) with_all["all"].insert(with_all["all"].end(), v.begin(), v.end());
  for (const auto& [g, v] : with_all) {
    WorldTally s;
    for (const WorldTally& t : v) {
      s.cameras += t.cameras;
      s.observed += t.observed;
      s.within_bar += t.within_bar;
      s.within_sigma += t.within_sigma;
      s.not_observable += t.not_observable;
      s.stopped += t.stopped;
      s.wrong_start_same += t.wrong_start_same;
      s.wrong_start_stopped += t.wrong_start_stopped;
      s.worst_pos_m = std::max(s.worst_pos_m, t.worst_pos_m);
      s.worst_rot_deg = std::max(s.worst_rot_deg, t.worst_rot_deg);
      s.worst_sigma = std::max(s.worst_sigma, t.worst_sigma);
    }
    const std::string k = prefix + "." + g + ".";
    testing::checkFigure(k + "worlds", static_cast<double>(v.size()), Band::kCount);
    testing::checkFigure(k + "cameras", s.cameras, Band::kCount);
    testing::checkFigure(k + "observed", s.observed, Band::kCount);
    testing::checkFigure(k + "within_bar", s.within_bar, Band::kCount);
    testing::checkFigure(k + "within_sigma", s.within_sigma, Band::kCount);
    testing::checkFigure(k + "not_observable", s.not_observable, Band::kCount);
    testing::checkFigure(k + "stopped", s.stopped, Band::kCount);
    testing::checkFigure(k + "wrong_start_same", s.wrong_start_same, Band::kCount);
    testing::checkFigure(k + "wrong_start_stopped", s.wrong_start_stopped, Band::kCount);
    testing::checkFigure(k + "worst_pos_m", s.worst_pos_m, Band::kError);
    testing::checkFigure(k + "worst_rot_deg", s.worst_rot_deg, Band::kError);
    testing::checkFigure(k + "worst_sigma", s.worst_sigma, Band::kRatio);
  }
}

void runWorlds(int first, int last, const std::string& prefix) {
  std::map<std::string, std::vector<WorldTally>> groups;
  for (int seed = first; seed <= last; ++seed) {
    std::string group;
    const WorldTally t = calibrateWorld(seed, &group);
    groups[group].push_back(t);
  }
  groups.erase("");
  checkFigures(prefix, groups);
}

TEST(RandomWorldCalibration, EightWorldsOnACalibrationDrive) { runWorlds(1, 8, "calibration_worlds.ci"); }

TEST(RandomWorldCalibration, SweepOf24Worlds) {
  const char* env = std::getenv("VISUALLOC_CALIBRATION_SWEEP");
  if (!testing::measuringFigures() && !(env && *env))
    GTEST_SKIP() << "the 24-world sweep (about 15 min of CPU) is a benchmark producer: scripts/benchmark --only "
                    "calibration_sweep, or VISUALLOC_CALIBRATION_SWEEP=1";
  runWorlds(1, 24, "calibration_worlds.sweep");
}

}  // namespace
}  // namespace visualloc
