// `visualloc calibrate` end to end, as a user runs it: on the real data sets
// (against their published calibrations), on datasets written by
// `visualloc simulate` with the rig perturbed by 5 cm / 5 deg (against the
// simulator's truth), and on bad logs (clear errors or reported rejections).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calibration/calibration_test_scene.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using testing::Band;
using testing::checkFigure;
constexpr double kDeg = M_PI / 180.0;

std::string tmpDir(const std::string& name) {
  const fs::path p = fs::path(VISUALLOC_TEST_TMP) / ("calibrate_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

struct CliRun {
  int code = -1;
  std::string out, err;
  std::string json() const {  // the last line of stdout
    std::string s = out;
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s.substr(s.rfind('\n') == std::string::npos ? 0 : s.rfind('\n') + 1);
  }
};

CliRun run(const std::string& args) {
  static int n = 0;
  const std::string err_path = std::string(VISUALLOC_TEST_TMP) + "/calibrate_stderr_" + std::to_string(n++) + ".txt";
  const std::string cmd = std::string(VISUALLOC_CLI) + " " + args + " 2>" + err_path;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t k = fread(buf, 1, sizeof(buf), p)) r.out.append(buf, k);
  const int rc = pclose(p);
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

// The number after "key": in `json`, searching from `after` (a nested
// object's key) when given. NaN when absent.
double jsonNumber(const std::string& json, const std::string& key, const std::string& after = "") {
  std::size_t from = 0;
  if (!after.empty()) {
    from = json.find("\"" + after + "\":");
    if (from == std::string::npos) return std::nan("");
  }
  const std::size_t at = json.find("\"" + key + "\":", from);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

// The i-th number of the array "key":[...] inside the object "after".
double jsonArrayItem(const std::string& json, const std::string& after, const std::string& key, int i) {
  const std::size_t obj = json.find("\"" + after + "\":");
  std::size_t at = json.find("\"" + key + "\":[", obj);
  if (obj == std::string::npos || at == std::string::npos) return std::nan("");
  at += key.size() + 4;
  for (int k = 0; k < i; ++k) at = json.find(',', at) + 1;
  return std::strtod(json.c_str() + at, nullptr);
}

double positionError(const Pose3& a, const Pose3& b) { return (a.translation() - b.translation()).norm(); }
double rotationError(const Pose3& a, const Pose3& b) { return rotationAngleBetween(a.linear(), b.linear()); }
bool isDir(const std::string& p) { return fs::is_directory(p); }

// ---- real data ----------------------------------------------------------------

// key: the data set's name in doc/figures.yaml.
void checkRealData(const std::string& name, const std::string& key) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/" + name;
  if (!isDir(dir)) GTEST_SKIP() << "real data not available: " << dir;
  const std::string tmp = tmpDir(name);
  const CliRun r = run("calibrate " + dir + " --out " + tmp + "/rig_refined.yaml --fix cam0 --report " + tmp +
                    "/report.md");
  ASSERT_EQ(r.code, 0) << r.err;
  const Rig refined = loadRig(tmp + "/rig_refined.yaml");
  const Rig expected = loadRig(dir + "/expected_rig.yaml");
  const Pose3& got = refined.cameras[refined.indexOf("cam1")].T_base_camera;
  const Pose3& want = expected.cameras[expected.indexOf("cam1")].T_base_camera;
  EXPECT_LT(positionError(got, want), 0.005);
  EXPECT_LT(rotationError(got, want), 0.25 * kDeg);
  const std::string json = r.json();
  EXPECT_LT(jsonNumber(json, "rms_after_px"), 0.5) << json;
  EXPECT_GT(jsonNumber(json, "rms_before_px"), 5.0) << json;
  // The JSON line and the written rig agree; cam0 stayed where it was.
  EXPECT_NEAR(jsonArrayItem(json, "cam1", "position", 0), got.translation().x(), 1e-6);
  EXPECT_NEAR(jsonArrayItem(json, "cam1", "position", 2), got.translation().z(), 1e-6);
  EXPECT_TRUE(refined.cameras[0].T_base_camera.isApprox(loadRig(dir + "/rig.yaml").cameras[0].T_base_camera));
  EXPECT_GT(jsonArrayItem(json, "cam1", "std_pos_mm", 0), 0.0);  // the covariance: present and positive
  // std_* are the honest figures (bootstrap by default), formal_std_* the
  // solver's alone: never larger; the bootstrap saw more than the formal
  // covariance on real data (frames, not corners, are the independent units).
  double honest = 0.0, formal = 0.0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(jsonArrayItem(json, "cam1", "std_pos_mm", i), jsonArrayItem(json, "cam1", "formal_std_pos_mm", i));
    EXPECT_GE(jsonArrayItem(json, "cam1", "std_rot_deg", i), jsonArrayItem(json, "cam1", "formal_std_rot_deg", i));
    honest += jsonArrayItem(json, "cam1", "std_pos_mm", i);
    formal += jsonArrayItem(json, "cam1", "formal_std_pos_mm", i);
  }
  EXPECT_GT(honest, 1.3 * formal) << json;
  EXPECT_EQ(jsonNumber(json, "bootstrap_replicates"), 30.0) << json;
  EXPECT_NE(json.find("\"split_half\":{\"available\":true"), std::string::npos) << json;
  EXPECT_NE(r.out.find("split-half check"), std::string::npos);
  const std::string report = readWholeFile(tmp + "/report.md");
  EXPECT_NE(report.find("| cam1 | estimated"), std::string::npos);
  EXPECT_NE(r.out.find("solve time:"), std::string::npos);
  std::printf("[ %s ] cam1 %.2f mm, %.3f deg from the expected rig; RMS %.3f -> %.3f px; solve %.2f s\n",
              name.c_str(), positionError(got, want) * 1e3, rotationError(got, want) / kDeg,
              jsonNumber(json, "rms_before_px"), jsonNumber(json, "rms_after_px"), jsonNumber(json, "solve_time_s"));
  // The README's uncertainty table (calibration_uncertainty.<key>.*): the
  // formal and the honest (bootstrap) std of cam1's position, and how many
  // combined sigma apart the two halves of the drive are (without
  // intrinsics_sigma: the check fails on both data sets, which is the
  // finding the table shows).
  const std::string k = "calibration_uncertainty." + key + ".";
  for (int i = 0; i < 3; ++i) {
    const std::string axis(1, "xyz"[i]);
    checkFigure(k + "formal_std_" + axis + "_m", jsonArrayItem(json, "cam1", "formal_std_pos_mm", i) * 1e-3,
                Band::kError);
    checkFigure(k + "std_" + axis + "_m", jsonArrayItem(json, "cam1", "std_pos_mm", i) * 1e-3, Band::kError);
  }
  checkFigure(k + "split_half_sigma", jsonNumber(json, "max_sigma_ratio", "split_half"), Band::kRatio);
  checkFigure(k + "split_half_passed",
              json.find("\"split_half\":{\"available\":true,\"passed\":true") != std::string::npos ? 1.0 : 0.0,
              Band::kCount);
}

TEST(CalibrateCli, TagslamStereo) { checkRealData("tagslam-stereo", "tagslam"); }
TEST(CalibrateCli, EurocStereoGrid) { checkRealData("euroc-stereo-grid", "euroc"); }

// ---- simulated ----------------------------------------------------------------

// A dataset folder `dir` that shares `sim`'s map, sightings and odometry
// (links) and holds `rig` as its rig.yaml.
void datasetWithRig(const std::string& sim, const std::string& dir, const Rig& rig) {
  for (const char* f : {"map.yaml", "sightings.csv", "odometry.csv"}) fs::create_symlink(fs::absolute(sim) / f, fs::path(dir) / f);
  saveRig(rig, dir + "/rig.yaml");
}

void simulate(const std::string& scenario, const std::string& out) {
  const CliRun s = run("simulate --scenario " + scenario + " --out " + out + " --force");
  ASSERT_EQ(s.code, 0) << s.err;
}

// What checkCamera measured: the position error (refined - truth, base_link
// axes, m), the reported std per axis (m), the rotation error (deg).
struct CameraCheck {
  Eigen::Vector3d e, sd;
  double rot_deg = 0.0;
  // The README's figures of this camera: <key>pos_m, rot_deg, std_{x,y,z}_m
  // (with_std), max_sigma (the largest |error| / std over the axes).
  void figures(const std::string& key, bool with_std) const {
    checkFigure(key + "pos_m", e.norm(), Band::kError);
    checkFigure(key + "rot_deg", rot_deg, Band::kError);
    if (!with_std) return;
    double max_sigma = 0.0;
    for (int i = 0; i < 3; ++i) {
      checkFigure(key + "std_" + "xyz"[i] + "_m", sd[i], Band::kError);
      max_sigma = std::max(max_sigma, std::abs(e[i]) / sd[i]);
    }
    checkFigure(key + "max_sigma", max_sigma, Band::kRatio);
  }
};

// Camera c of `refined` against the truth; prints and returns what it measured.
CameraCheck checkCamera(const Rig& refined, const Rig& truth, int c, const std::string& json,
                            const std::string& label, double max_m, double max_rad) {
  const std::string name = truth.cameras[c].name;
  const Pose3& got = refined.cameras[c].T_base_camera;
  const Pose3& want = truth.cameras[c].T_base_camera;
  const Eigen::Vector3d e = got.translation() - want.translation();
  EXPECT_LT(e.norm(), max_m) << label << ": " << name;
  EXPECT_LT(rotationError(got, want), max_rad) << label << ": " << name;
  // The reported standard deviations cover the error actually made.
  Eigen::Vector3d sd;
  for (int i = 0; i < 3; ++i) {
    sd[i] = jsonArrayItem(json, name, "std_pos_mm", i) * 1e-3;
    EXPECT_GT(sd[i], 0.0) << label << ": " << name;
    EXPECT_LT(std::abs(e[i]), 3.0 * sd[i]) << label << ": " << name << " axis " << i;
  }
  std::printf("[ %s ] %s off by %.2f/%.2f/%.2f mm (|e| %.2f mm; std %.2f/%.2f/%.2f mm), %.4f deg\n", label.c_str(),
              name.c_str(), e.x() * 1e3, e.y() * 1e3, e.z() * 1e3, e.norm() * 1e3, sd.x() * 1e3, sd.y() * 1e3,
              sd.z() * 1e3, rotationError(got, want) / kDeg);
  return {e, sd, rotationError(got, want) / kDeg};
}

TEST(CalibrateCli, SimulatedWarehouseWithOdometryOneCameraFixed) {
  const std::string tmp = tmpDir("sim_odometry_fixed");
  simulate("warehouse_loop", tmp + "/sim");  // three laps, unsynchronised cameras, noisy AGV odometry
  const Rig truth = loadRig(tmp + "/sim/rig.yaml");
  // Left held at its true mount, right 5 cm / 5 deg off.
  Rig initial = truth;
  initial.cameras[1].T_base_camera = calib_test::perturbed(truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 41);
  fs::create_directories(tmp + "/a");
  datasetWithRig(tmp + "/sim", tmp + "/a", initial);
  const CliRun r = run("calibrate " + tmp + "/a --out " + tmp + "/a_rig.yaml --fix left");
  ASSERT_EQ(r.code, 0) << r.err;
  checkCamera(loadRig(tmp + "/a_rig.yaml"), truth, 1, r.json(), "with odometry, left fixed", 0.002, 0.1 * kDeg)
      .figures("calibration_data.loop_left_fixed.right_", false);
  EXPECT_GT(jsonNumber(r.json(), "odometry_links"), 1000.0);
  EXPECT_LT(jsonNumber(r.json(), "rms_after_px"), 0.4);
}

TEST(CalibrateCli, SimulatedCalibrationDriveWithOdometryNoCameraFixed) {
  // Both cameras 5 cm / 5 deg off, none fixed: the odometry and the floor
  // place base_link. Its sideways position among the cameras comes from
  // turns, exactly from turns on the spot (its origin stays put), so the
  // drive is the one the README asks for: up and down an aisle with tags,
  // turning on the spot at both ends (warehouse_uturn: 3 laps, 5 turns of
  // 180 deg; 1 cm/sqrt(m) of odometry noise, 1.2 % scale and 1.5 % turn
  // scale errors, 0.03 deg/m of yaw drift).
  const std::string tmp = tmpDir("sim_odometry_free");
  simulate("warehouse_uturn", tmp + "/sim");
  const Rig truth = loadRig(tmp + "/sim/rig.yaml");
  Rig initial = truth;
  initial.cameras[0].T_base_camera = calib_test::perturbed(truth.cameras[0].T_base_camera, 0.05, 5 * kDeg, 42);
  initial.cameras[1].T_base_camera = calib_test::perturbed(truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 41);
  fs::create_directories(tmp + "/b");
  datasetWithRig(tmp + "/sim", tmp + "/b", initial);
  const CliRun r = run("calibrate " + tmp + "/b --out " + tmp + "/b_rig.yaml --no-split-half");
  ASSERT_EQ(r.code, 0) << r.err;
  const Rig refined = loadRig(tmp + "/b_rig.yaml");
  for (int c = 0; c < 2; ++c)
    checkCamera(refined, truth, c, r.json(), "calibration drive, with odometry, none fixed", 0.002, 0.1 * kDeg)
        .figures("calibration_data.uturn_none_fixed." + truth.cameras[c].name + "_", true);
  EXPECT_EQ(jsonNumber(r.json(), "warnings"), 0.0) << r.out;
  EXPECT_LT(jsonNumber(r.json(), "rms_after_px"), 0.4);
  std::printf("[ calibration drive, none fixed ] solve %.2f s\n", jsonNumber(r.json(), "solve_time_s"));

  // The same from a drive without turns on the spot (warehouse_loop, its
  // 90 deg corners on 1.5 m arcs): the sideways position rests on the
  // distance driven in the arcs, i.e. on the odometry noise, and the
  // reported standard deviation says so (several mm); it still covers the
  // error made.
  simulate("warehouse_loop", tmp + "/loop");
  fs::create_directories(tmp + "/c");
  datasetWithRig(tmp + "/loop", tmp + "/c", initial);
  const CliRun loop = run("calibrate " + tmp + "/c --out " + tmp + "/c_rig.yaml --no-split-half");
  ASSERT_EQ(loop.code, 0) << loop.err;
  const Rig refined_loop = loadRig(tmp + "/c_rig.yaml");
  for (int c = 0; c < 2; ++c)
    checkCamera(refined_loop, truth, c, loop.json(), "loop, with odometry, none fixed", 0.02, 0.1 * kDeg)
        .figures("calibration_data.loop_none_fixed." + truth.cameras[c].name + "_", true);
  // ... and tells the user how to drive instead.
  EXPECT_NE(loop.out.find("turn on the spot a few times"), std::string::npos) << loop.out;
}

TEST(CalibrateCli, SimulatedSynchronisedWithoutOdometry) {
  const std::string tmp = tmpDir("sim_no_odometry");
  // warehouse_loop with both cameras triggered together, eight laps.
  {
    std::ofstream f(tmp + "/synchronised.yaml");
    f << "extends: warehouse_loop\ndescription: synchronised cameras, eight laps\nroute:\n  laps: 8\n"
         "rates:\n  camera_phase_ms:\n    - {camera: left, phase_ms: 0}\n    - {camera: right, phase_ms: 0}\n";
  }
  simulate(tmp + "/synchronised.yaml", tmp + "/sim");
  const Rig truth = loadRig(tmp + "/sim/rig.yaml");
  Rig initial = truth;
  initial.cameras[1].T_base_camera = calib_test::perturbed(truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 43);
  fs::create_directories(tmp + "/a");
  datasetWithRig(tmp + "/sim", tmp + "/a", initial);
  const CliRun r = run("calibrate " + tmp + "/a --out " + tmp + "/rig.yaml --fix left --no-odometry");
  ASSERT_EQ(r.code, 0) << r.err;
  const Rig refined = loadRig(tmp + "/rig.yaml");
  EXPECT_LT(positionError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera), 0.002);
  EXPECT_LT(rotationError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera), 0.1 * kDeg);
  EXPECT_EQ(jsonNumber(r.json(), "odometry_links"), 0.0);
  checkFigure("calibration_data.sync_no_odometry.right_pos_m",
              positionError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera), Band::kError);
  checkFigure("calibration_data.sync_no_odometry.right_rot_deg",
              rotationError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera) / kDeg, Band::kError);
  std::printf("[ without odometry, left fixed ] right %.2f mm, %.4f deg\n",
              positionError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera) * 1e3,
              rotationError(refined.cameras[1].T_base_camera, truth.cameras[1].T_base_camera) / kDeg);
}

// The issue's odometry on warehouse_loop (two laps, 180 m, cameras at 10 Hz,
// unsynchronised): 1.5 % scale error, 0.2 deg/m of yaw drift and heading
// noise that grows with the distance driven (0.3 deg/sqrt(m), 6x the
// scenario's), a turn drags the base (2 mm/sqrt(rad)).
std::string issueScenario(const std::string& tmp) {
  const std::string path = tmp + "/issue_odometry.yaml";
  std::ofstream f(path);
  f << "extends: warehouse_loop\ndescription: the issue's odometry, two laps\nroute:\n  laps: 2\n"
       "rates:\n  camera_hz: 10\nnoise:\n  odometry:\n    scale_error: 0.015\n    turn_scale_error: 0.01\n"
       "    yaw_drift_deg_per_m: 0.2\n    distance_noise_m_per_sqrt_m: 0.01\n"
       "    distance_noise_m_per_sqrt_rad: 0.002\n    yaw_noise_deg_per_sqrt_m: 0.3\n"
       "    yaw_noise_deg_per_sqrt_rad: 0.3\n";
  return path;
}

TEST(CalibrateCli, SimulatedIssueOdometryFromTheTrueRigDoesNotDiverge) {
  const std::string tmp = tmpDir("sim_issue_odometry");
  simulate(issueScenario(tmp), tmp + "/sim");
  const Rig truth = loadRig(tmp + "/sim/rig.yaml");
  const CliRun r = run("calibrate " + tmp + "/sim --out " + tmp + "/rig.yaml --fix left --no-split-half");
  ASSERT_EQ(r.code, 0) << r.err;
  checkCamera(loadRig(tmp + "/rig.yaml"), truth, 1, r.json(), "issue odometry, true start, left fixed", 0.003,
              0.1 * kDeg)
      .figures("calibration_data.issue_odometry.right_", true);
  EXPECT_LT(jsonNumber(r.json(), "pixel_sigma_px"), 0.35);
  EXPECT_EQ(jsonNumber(r.json(), "errors"), 0.0);
  // The heading noise per metre, estimated: 0.3 deg/sqrt(m) = 0.0052 rad/sqrt(m) within a factor 2.
  const double a4 = jsonNumber(r.json(), "heading_rad_per_sqrt_m", "odometry_noise");
  EXPECT_GT(a4, 0.5 * 0.3 * kDeg) << r.json();
  EXPECT_LT(a4, 2.0 * 0.3 * kDeg) << r.json();
  EXPECT_NE(r.out.find("odometry noise estimate"), std::string::npos) << r.out;
  checkFigure("calibration_data.issue_odometry.heading_rad_per_sqrt_m", a4, Band::kRatio);
  checkFigure("calibration_data.issue_odometry.chi2_per_dof_as_given",
              jsonNumber(r.json(), "chi2_per_dof_as_given", "odometry_noise"), Band::kRatio);
  const double pixel_sigma = jsonNumber(r.json(), "pixel_sigma_px");
  checkFigure("calibration_data.issue_odometry.pixel_sigma_px", pixel_sigma, Band::kError);

  // A guess 10x too confident about the heading (0.0005 rad per sqrt(m) and
  // per sqrt(rad); the simulated noise is 0.3 deg = 0.0052 rad for both): the
  // estimate brings both heading terms back within a factor 2, and the
  // camera stays within 3 mm and 3 sigma.
  const std::string confident = " --odom-sigma-rad-per-sqrt-m 0.0005 --odom-sigma-rad-per-sqrt-rad 0.0005";
  const CliRun g = run("calibrate " + tmp + "/sim --out " + tmp + "/guess.yaml --fix left --no-split-half" + confident);
  ASSERT_EQ(g.code, 0) << g.err;
  const double g_a4 = jsonNumber(g.json(), "heading_rad_per_sqrt_m", "odometry_noise");
  const double g_a3 = jsonNumber(g.json(), "heading_rad_per_sqrt_rad", "odometry_noise");
  const double g_chi2 = jsonNumber(g.json(), "chi2_per_dof_as_given", "odometry_noise");
  EXPECT_GT(g_chi2, 3.0) << g.json();  // the guess does not fit the residuals
  for (double a : {g_a4, g_a3}) {
    EXPECT_GT(a, 0.5 * 0.3 * kDeg) << g.json();
    EXPECT_LT(a, 2.0 * 0.3 * kDeg) << g.json();
  }
  const CameraCheck guessed = checkCamera(loadRig(tmp + "/guess.yaml"), truth, 1, g.json(),
                                          "issue odometry, 10x too confident a guess", 0.003, 0.1 * kDeg);
  checkFigure("calibration_data.issue_confident.chi2_per_dof_as_given", g_chi2, Band::kRatio);
  checkFigure("calibration_data.issue_confident.heading_rad_per_sqrt_m", g_a4, Band::kRatio);
  checkFigure("calibration_data.issue_confident.heading_rad_per_sqrt_rad", g_a3, Band::kRatio);
  checkFigure("calibration_data.issue_confident.right_pos_m", guessed.e.norm(), Band::kError);

  // The same guess trusted (--fixed-odom-noise): the odometry over-weighted
  // pulls the camera off, its std does not cover the error, and the corner
  // noise estimate is inflated. What estimating the noise protects against.
  const CliRun f = run("calibrate " + tmp + "/sim --out " + tmp + "/trusted.yaml --fix left --no-split-half" +
                       confident + " --fixed-odom-noise");
  ASSERT_EQ(f.code, 0) << f.err;
  const Rig trusted = loadRig(tmp + "/trusted.yaml");
  const Eigen::Vector3d e = trusted.cameras[1].T_base_camera.translation() - truth.cameras[1].T_base_camera.translation();
  double max_sigma = 0.0, std_norm = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double sd = jsonArrayItem(f.json(), "right", "std_pos_mm", i) * 1e-3;
    max_sigma = std::max(max_sigma, std::abs(e[i]) / sd);
    std_norm += sd * sd;
  }
  std_norm = std::sqrt(std_norm);
  const double f_pixel_sigma = jsonNumber(f.json(), "pixel_sigma_px");
  std::printf("[ issue odometry, 10x too confident, trusted ] right %.2f mm off (std %.2f mm, %.1f sigma on the worst "
              "axis), pixel noise %.3f px (estimated noise: %.3f px)\n",
              e.norm() * 1e3, std_norm * 1e3, max_sigma, f_pixel_sigma, pixel_sigma);
  EXPECT_GT(e.norm(), 2.0 * guessed.e.norm());
  EXPECT_GT(max_sigma, 3.0);
  EXPECT_GT(f_pixel_sigma, 1.5 * pixel_sigma);
  checkFigure("calibration_data.issue_trusted.right_pos_m", e.norm(), Band::kError);
  checkFigure("calibration_data.issue_trusted.right_std_m", std_norm, Band::kError);
  checkFigure("calibration_data.issue_trusted.right_max_sigma", max_sigma, Band::kRatio);
  checkFigure("calibration_data.issue_trusted.pixel_sigma_px", f_pixel_sigma, Band::kError);
}

TEST(CalibrateCli, ADivergedSolutionIsAnErrorAndNothingIsWritten) {
  const std::string tmp = tmpDir("sim_diverged");
  simulate(issueScenario(tmp), tmp + "/sim");
  // The cameras' names swapped in rig.yaml (a wiring mix-up): left, held
  // fixed, is where right is; no rig explains the sightings.
  Rig swapped = loadRig(tmp + "/sim/rig.yaml");
  std::swap(swapped.cameras[0].name, swapped.cameras[1].name);
  fs::create_directories(tmp + "/a");
  datasetWithRig(tmp + "/sim", tmp + "/a", swapped);
  const std::string out = tmp + "/a_rig.yaml";
  CliRun r = run("calibrate " + tmp + "/a --out " + out + " --fix left --report " + tmp + "/report.md --no-split-half");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("nothing written"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("check that rig.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fileExists(out));
  EXPECT_FALSE(fileExists(tmp + "/report.md"));
  EXPECT_GT(jsonNumber(r.json(), "errors"), 0.0) << r.json();
  // The README's row: the RMS with the rig given, and how many of the
  // checks (RMS worse than before, corner noise above 3 px, a camera moved
  // beyond 0.5 m / 30 deg) the diverged solution fails. Its own numbers
  // (RMS after, noise, move) are those of a diverged solve, different from
  // build to build: printed, not bound.
  std::printf("[ swapped names ] RMS %.1f -> %.4g px, pixel noise %.4g px, right moved %.2f m; %d errors\n",
              jsonNumber(r.json(), "rms_before_px"), jsonNumber(r.json(), "rms_after_px"),
              jsonNumber(r.json(), "pixel_sigma_px"), jsonNumber(r.json(), "dpos_mm", "right") * 1e-3,
              static_cast<int>(jsonNumber(r.json(), "errors")));
  checkFigure("calibration_data.swapped_names.rms_before_px", jsonNumber(r.json(), "rms_before_px"), Band::kError);
  checkFigure("calibration_data.swapped_names.checks_failed", jsonNumber(r.json(), "errors"), Band::kCount);
  // --force-result writes it, marked.
  r = run("calibrate " + tmp + "/a --out " + out + " --fix left --force-result --no-split-half");
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fileExists(out));
  EXPECT_NE(readWholeFile(out).find("FAILED CHECK"), std::string::npos);
}

// ---- bad input -----------------------------------------------------------------

// A small synchronised dataset from the test scene, perturbed right camera.
std::string smallDataset(const std::string& name) {
  const std::string dir = tmpDir(name);
  const TagMap map = calib_test::sceneMap();
  Rig rig = calib_test::sceneRig();
  rig.cameras[1].T_base_camera = calib_test::perturbed(rig.cameras[1].T_base_camera, 0.05, 5 * kDeg, 44);
  saveTagMap(map, dir + "/map.yaml");
  saveRig(rig, dir + "/rig.yaml");
  calib_test::SceneOptions o;
  o.duration_s = 30.0;
  writeSightingsCsv(dir + "/sightings.csv", calib_test::sceneSightings(map, calib_test::sceneRig(), o));
  return dir;
}

void appendLine(const std::string& path, const std::string& line) {
  std::ofstream f(path, std::ios::app);
  f << line << "\n";
}

TEST(CalibrateCli, RejectsBadRowsAndReportsThem) {
  const std::string dir = smallDataset("bad_rows");
  const std::vector<Sighting> good = readSightingsCsv(dir + "/sightings.csv");
  const Sighting& s = good.back();
  std::ostringstream row;
  row.precision(10);
  row << s.stamp_ns << ",%s,tag36h11,%d";
  for (const auto& c : s.corners_px) row << "," << c.x() << "," << c.y();
  char line[512];
  std::snprintf(line, sizeof(line), row.str().c_str(), "rear", s.tag_id);  // a camera not in the rig
  appendLine(dir + "/sightings.csv", line);
  std::snprintf(line, sizeof(line), row.str().c_str(), "left", 999);  // a tag not in the map
  appendLine(dir + "/sightings.csv", line);
  const CliRun r = run("calibrate " + dir + " --out " + dir + "/out.yaml --fix left");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(jsonNumber(r.json(), "sightings_rejected", "sightings_total"), 2.0) << r.json();
  EXPECT_NE(r.out.find("camera 'rear' is not in the rig"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tag tag36h11:999 is not in the map"), std::string::npos) << r.out;
}

TEST(CalibrateCli, ClearErrorsOnLogsItCannotUse) {
  const std::string dir = smallDataset("errors");
  const std::string rig_before = readWholeFile(dir + "/rig.yaml");
  // No camera fixed and no odometry: no unique answer.
  CliRun r = run("calibrate " + dir + " --out " + dir + "/out.yaml");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--fix"), std::string::npos) << r.err;
  // A fixed camera that is not in the rig.
  r = run("calibrate " + dir + " --out " + dir + "/out.yaml --fix front");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'front'"), std::string::npos) << r.err;
  // Never the dataset's own rig.yaml, not even with --force; an existing
  // output only with --force.
  r = run("calibrate " + dir + " --out " + dir + "/rig.yaml --fix left --force");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("never overwritten"), std::string::npos) << r.err;
  EXPECT_EQ(readWholeFile(dir + "/rig.yaml"), rig_before);
  { std::ofstream(dir + "/exists.yaml") << "x\n"; }
  r = run("calibrate " + dir + " --out " + dir + "/exists.yaml --fix left");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(run("calibrate " + dir + " --out " + dir + "/exists.yaml --fix left --force").code, 0);
  // Too few frames.
  const std::vector<Sighting> all = readSightingsCsv(dir + "/sightings.csv");
  writeSightingsCsv(dir + "/sightings.csv", std::vector<Sighting>(all.begin(), all.begin() + 3));
  r = run("calibrate " + dir + " --out " + dir + "/few.yaml --fix left");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("too few usable frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fileExists(dir + "/few.yaml"));
  // A corrupt row: the error names the file and the line.
  writeSightingsCsv(dir + "/sightings.csv", all);
  appendLine(dir + "/sightings.csv", "1000,left,tag36h11,3,1,2,3,four,5,6,7,8");
  r = run("calibrate " + dir + " --out " + dir + "/corrupt.yaml --fix left");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sightings.csv:" + std::to_string(all.size() + 2)), std::string::npos) << r.err;
  // Usage errors and help.
  EXPECT_EQ(run("calibrate " + dir + "/missing --out x.yaml --fix left").code, 2);
  EXPECT_EQ(run("calibrate " + dir + " --fix left").code, 2);  // no --out
  EXPECT_EQ(run("calibrate " + dir + " --out y.yaml --loss l2").code, 2);
  const CliRun help = run("calibrate --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--refine-map"), std::string::npos);
  for (const char* flag : {"--odom-sigma-per-sqrt-m", "--odom-sigma-m-per-sqrt-rad", "--odom-sigma-rad-per-sqrt-rad",
                           "--odom-sigma-rad-per-sqrt-m", "--force-result", "--max-move-m"})
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace visualloc
