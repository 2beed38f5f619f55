// The calibration on randomized worlds (sim/random_world.h): rigs of 1-4
// pinhole / plumb_bob / equidistant cameras, any mount, any rate, odometry
// with all four noise terms and systematic errors drawn within what real
// AGVs show. Against the simulator's truth, from a start 5 cm / 5 deg off
// (a tape-measured mount):
//   - one camera held fixed, the world's own drive (one lap, corners on arcs);
//   - none fixed, the same world driven with its corners turned on the spot
//     (the drive the README asks for: it places base_link among the cameras).
// Every camera the data observe must come within 3 reported standard
// deviations of the truth (rotation: 5, see below), and within 3 mm / 0.1 deg wherever the data
// determine it to 1 mm / 0.033 deg (1 sigma); one they determine less well
// must carry a warning saying so, one they do not observe must be reported
// not observable (never silently wrong). A run may stop with an error
// (CalibrationResult::errors) but never return a wrong camera without one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calibration/calibration_test_scene.h"
#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/sim/random_world.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMaxPosM = 0.003, kMaxRotRad = 0.1 * kDeg;

struct Outcome {
  int checked = 0;     // cameras determined to 1 mm / 0.033 deg (1 sigma), within 3 mm / 0.1 deg
  int imprecise = 0;   // cameras the data determine less well (within 3 sigma, warned)
  int weak = 0;        // reported not observable
  int stopped = 0;     // runs that ended with an error
};

// Calibrates `run` from its rig perturbed (every non-fixed camera 5 cm /
// 5 deg) and checks every camera against the truth.
void calibrateAndCheck(const SimulatedRun& run, const std::vector<std::string>& fixed, const std::string& label,
                       Outcome* out) {
  Rig initial = run.rig;
  for (std::size_t c = 0; c < initial.cameras.size(); ++c) {
    if (std::find(fixed.begin(), fixed.end(), initial.cameras[c].name) != fixed.end()) continue;
    initial.cameras[c].T_base_camera =
        calib_test::perturbed(run.rig.cameras[c].T_base_camera, 0.05, 5 * kDeg, 300 + static_cast<unsigned>(c));
  }
  CalibrationOptions opt;
  opt.fixed_cameras = fixed;
  const CalibrationResult r = calibrateExtrinsics(run.map, initial, run.sightings, run.odometry, opt);
  if (!r.errors.empty()) {
    ++out->stopped;
    std::printf("[ %s ] stopped: %s\n", label.c_str(), r.errors.front().c_str());
    return;
  }
  for (std::size_t c = 0; c < r.cameras.size(); ++c) {
    const CameraCalibration& cc = r.cameras[c];
    if (cc.fixed) continue;
    const Pose3& want = run.rig.cameras[c].T_base_camera;
    const Eigen::Vector3d e = cc.T_base_camera.translation() - want.translation();
    const double rot = rotationAngleBetween(cc.T_base_camera.linear(), want.linear());
    std::printf("[ %s ] %s (%d sightings): off by %.2f/%.2f/%.2f mm, %.4f deg; std %.2f/%.2f/%.2f mm, "
                "%.4f/%.4f/%.4f deg%s\n",
                label.c_str(), cc.name.c_str(), cc.sightings_used, e.x() * 1e3, e.y() * 1e3, e.z() * 1e3, rot / kDeg,
                cc.stddev[0] * 1e3, cc.stddev[1] * 1e3, cc.stddev[2] * 1e3, cc.stddev[3] / kDeg, cc.stddev[4] / kDeg,
                cc.stddev[5] / kDeg, cc.observable ? "" : " (reported WEAK)");
    if (!cc.observable) {
      ++out->weak;  // reported: the user is told; its values are not claimed
      continue;
    }
    ASSERT_TRUE(cc.has_stddev) << label << " " << cc.name;
    // Always: the error within 3 reported sigma per axis of the position,
    // and per axis of the rotation (a small rotation about the base frame's
    // axes, core/covariance.h). (World 4's front3 was 4.6 sigma about z
    // while the rotation's covariance was read in Ceres' quaternion tangent,
    // half the rotation vector: calibration_covariance.cc.)
    constexpr double kRotSigmas = 3.0;
    const Eigen::AngleAxisd d(cc.T_base_camera.linear() * want.linear().transpose());
    const Eigen::Vector3d e_rot = d.angle() * d.axis();
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(e[i]), 3.0 * cc.stddev[i]) << label << " " << cc.name << " axis " << i;
      EXPECT_LT(std::abs(e_rot[i]), kRotSigmas * cc.stddev[3 + i]) << label << " " << cc.name << " rotation axis " << i;
    }
    // Where the data determine the camera to a rig's millimetres (1 sigma
    // <= 1 mm / 0.033 deg): within 3 mm / 0.1 deg. Where they do not
    // (sigma above the warning's 1.5 mm / 0.05 deg), the user is told.
    const double sd_pos = cc.stddev.head<3>().maxCoeff(), sd_rot = cc.stddev.tail<3>().maxCoeff();
    if (sd_pos <= 0.001 && sd_rot <= kMaxRotRad / 3.0) {
      EXPECT_LT(e.norm(), kMaxPosM) << label << " " << cc.name;
      EXPECT_LT(rot, kMaxRotRad) << label << " " << cc.name;
      ++out->checked;
    } else {
      ++out->imprecise;
      if (sd_pos > 0.0015 || sd_rot > 0.05 * kDeg) {
        bool warned = false;
        for (const std::string& w : r.warnings) warned = warned || w.rfind("camera " + cc.name + ":", 0) == 0;
        EXPECT_TRUE(warned) << label << " " << cc.name << ": no warning for a camera known to " << sd_pos * 1e3
                            << " mm only";
      }
    }
  }
}

class RandomWorldCalibration : public ::testing::TestWithParam<int> {};

TEST_P(RandomWorldCalibration, EveryObservedCameraWithin3mmAnd3Sigma) {
  const int seed = GetParam();
  Scenario world = randomWorldScenario(seed);
  SimulationOptions so;
  so.seed = seed;
  Outcome out;
  {
    const SimulatedRun run = simulate(world, so);
    std::printf("world %d: %zu sightings, %.0f m driven\n%s", seed, run.sightings.size(), run.driven_m,
                describeRig(world).c_str());
    const OdometryNoiseSpec& n = world.noise.odometry;
    std::printf("odometry: scale %+.4f, turn scale %+.4f, drift %+.3f deg/m, noise %.4f m/sqrt(m) %.4f m/sqrt(rad) "
                "%.3f deg/sqrt(m) %.3f deg/sqrt(rad)\n",
                n.scale_error, n.turn_scale_error, n.yaw_drift_deg_per_m, n.distance_noise_m_per_sqrt_m,
                n.distance_noise_m_per_sqrt_rad, n.yaw_noise_deg_per_sqrt_m, n.yaw_noise_deg_per_sqrt_rad);
    // The camera held fixed: the one with the most sightings (a fixed camera
    // that sees nothing fixes nothing).
    std::vector<int> seen(run.rig.cameras.size(), 0);
    for (const Sighting& sg : run.sightings) ++seen[run.rig.indexOf(sg.camera)];
    const int most = static_cast<int>(std::max_element(seen.begin(), seen.end()) - seen.begin());
    if (run.rig.cameras.size() >= 2)
      calibrateAndCheck(run, {run.rig.cameras[most].name},
                        "world " + std::to_string(seed) + ", " + run.rig.cameras[most].name + " fixed", &out);
  }
  // None fixed: the same world, its corners turned on the spot.
  world.route.spin_above_deg = 60.0;
  world.route.laps = 3;
  const SimulatedRun spins = simulate(world, so);
  calibrateAndCheck(spins, {}, "world " + std::to_string(seed) + ", turns on the spot, none fixed", &out);
  std::printf("world %d: %d cameras within 3 mm / 0.1 deg, %d less well determined (within 3 sigma, warned), %d "
              "reported weak, %d runs stopped with an error\n",
              seed, out.checked, out.imprecise, out.weak, out.stopped);
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomWorldCalibration, ::testing::Range(1, 9));

}  // namespace
}  // namespace visualloc
