// Extrinsic calibration: recovered against the truth of a synthetic scene
// (calibration_test_scene.h), and against the published calibrations of two
// real data sets (tagslam-stereo, euroc-stereo-grid).
#include "visualloc/calibration/extrinsic_calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/SVD>
#include <sys/stat.h>

#include "calibration/calibration_test_scene.h"
#include "visualloc/core/error.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

using namespace calib_test;
using testing::Band;
using testing::checkFigure;

constexpr double kDeg = M_PI / 180.0;

double positionError(const Pose3& a, const Pose3& b) { return (a.translation() - b.translation()).norm(); }
double rotationError(const Pose3& a, const Pose3& b) { return rotationAngleBetween(a.linear(), b.linear()); }

// The rigid transform T minimising sum |T a_i - b_i|^2 (Kabsch).
Pose3 rigidAlignment(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i] / a.size();
    cb += b[i] / b.size();
  }
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Pose3 T = Pose3::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = cb - T.linear() * ca;
  return T;
}

const CameraCalibration& cameraNamed(const CalibrationResult& r, const std::string& name) {
  for (const auto& c : r.cameras)
    if (c.name == name) return c;
  throw std::runtime_error("no camera " + name);
}

// ---- synthetic scene -------------------------------------------------------

struct Scene {
  TagMap map = sceneMap();
  Rig truth = sceneRig();
  Rig initial = truth;
  std::vector<Sighting> sightings;
  std::vector<StampedPose> odometry;
};

Scene makeScene(bool with_odometry, double camera_offset_s, bool perturb_left) {
  Scene s;
  SceneOptions o;
  o.camera_offsets_s = {0.0, camera_offset_s};
  s.sightings = sceneSightings(s.map, s.truth, o);
  if (with_odometry) s.odometry = sceneOdometry(o.duration_s + 1.0);
  // 5 cm / 5 deg off, as a tape-measured mount would be.
  s.initial.cameras[1].T_base_camera = perturbed(s.truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 21);
  if (perturb_left) s.initial.cameras[0].T_base_camera = perturbed(s.truth.cameras[0].T_base_camera, 0.05, 5 * kDeg, 22);
  return s;
}

TEST(ExtrinsicCalibrationSim, RecoversPerturbedCameraWithoutOdometry) {
  const Scene s = makeScene(false, 0.0, false);
  ASSERT_GT(s.sightings.size(), 500u);
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, {}, opt);
  const CameraCalibration& right = cameraNamed(r, "right");
  EXPECT_LT(positionError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.002);
  EXPECT_LT(rotationError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.1 * kDeg);
  EXPECT_TRUE(cameraNamed(r, "left").fixed);
  EXPECT_TRUE(r.rig.cameras[0].T_base_camera.isApprox(s.truth.cameras[0].T_base_camera));
  // 0.2 px noise per coordinate: RMS of the 2-D corner error ~0.28 px.
  EXPECT_LT(r.rms_after_px, 0.35);
  EXPECT_GT(r.rms_before_px, 3.0);
  EXPECT_TRUE(r.rejected.empty());
  // The covariance is consistent with the error actually made (< 5 sigma), and small.
  ASSERT_TRUE(right.has_stddev);
  const Eigen::Vector3d dt = right.T_base_camera.translation() - s.truth.cameras[1].T_base_camera.translation();
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(right.stddev[i], 0.0);
    EXPECT_LT(right.stddev[i], 0.002);
    EXPECT_LT(std::abs(dt[i]), 5 * right.stddev[i] + 1e-4) << "axis " << i;
  }
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

TEST(ExtrinsicCalibrationSim, RecoversBothCamerasWithOdometryUnsynchronised) {
  // No camera fixed: the odometry and the floor (planar prior) tie the base
  // frame; the cameras never share a stamp.
  const Scene s = makeScene(true, 0.037, true);
  CalibrationOptions opt;
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, opt);
  EXPECT_TRUE(r.planar_prior);
  EXPECT_GT(r.odometry_links, 100);
  EXPECT_EQ(r.frames_used, r.frames_total);
  for (int c = 0; c < 2; ++c) {
    const CameraCalibration& cc = r.cameras[c];
    EXPECT_LT(positionError(cc.T_base_camera, s.truth.cameras[c].T_base_camera), 0.002) << cc.name;
    EXPECT_LT(rotationError(cc.T_base_camera, s.truth.cameras[c].T_base_camera), 0.1 * kDeg) << cc.name;
    EXPECT_TRUE(cc.has_stddev) << cc.name;
    EXPECT_TRUE(cc.observable) << cc.name;
  }
  EXPECT_LT(r.rms_after_px, 0.35);
}

TEST(ExtrinsicCalibrationSim, WithoutPlanarPriorCameraHeightIsReportedUnobservable) {
  // Planar motion alone cannot tell how high the cameras sit above base_link.
  const Scene s = makeScene(true, 0.037, true);
  CalibrationOptions opt;
  opt.planar_prior = PlanarPrior::kOff;
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, opt);
  ASSERT_FALSE(r.warnings.empty());
  bool names_z = false;
  for (const auto& w : r.warnings) names_z = names_z || w.find(" z") != std::string::npos;
  EXPECT_TRUE(names_z) << r.warnings.front();
  EXPECT_FALSE(r.cameras[0].observable);
}

TEST(ExtrinsicCalibrationSim, CameraNeverSeenWithFixedOneIsReportedNotObservable) {
  // A third, rear camera whose stamps never match the others', no odometry:
  // nothing ties it to the base frame. It is held and reported; the right
  // camera is still calibrated.
  Scene s;
  s.truth.cameras.push_back(RigCamera{"rear", sceneCamera(), mountedCamera(-0.3, 0.0, 0.6, M_PI, 0.1)});
  s.initial = s.truth;
  s.initial.cameras[1].T_base_camera = perturbed(s.truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 21);
  s.initial.cameras[2].T_base_camera = perturbed(s.truth.cameras[2].T_base_camera, 0.05, 5 * kDeg, 23);
  SceneOptions o;
  o.camera_offsets_s = {0.0, 0.0, 0.05};
  s.sightings = sceneSightings(s.map, s.truth, o);
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, {}, opt);
  const CameraCalibration& rear = cameraNamed(r, "rear");
  EXPECT_FALSE(rear.observable);
  EXPECT_EQ(rear.sightings_used, 0);
  EXPECT_TRUE(r.rig.cameras[2].T_base_camera.isApprox(s.initial.cameras[2].T_base_camera));
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("rear"), std::string::npos) << r.warnings.front();
  EXPECT_GT(r.sightings_unused, 0);
  const CameraCalibration& right = cameraNamed(r, "right");
  EXPECT_TRUE(right.observable);
  EXPECT_LT(positionError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.002);
}

TEST(ExtrinsicCalibrationSim, OutliersAndBadRowsAreRejectedAndReported) {
  Scene s = makeScene(false, 0.0, false);
  const std::size_t n = s.sightings.size();
  // A tag that moved since the map was made: its sightings are 40 px off.
  int moved = 0;
  for (auto& sg : s.sightings)
    if (sg.tag_id == 5 && sg.camera == "right") {
      for (auto& px : sg.corners_px) px += Eigen::Vector2d(40.0, -25.0);
      ++moved;
    }
  ASSERT_GT(moved, 0);
  Sighting unknown_camera = s.sightings[10];
  unknown_camera.camera = "rear";
  Sighting unknown_tag = s.sightings[11];
  unknown_tag.tag_id = 999;
  Sighting nan_corner = s.sightings[12];
  nan_corner.corners_px[2].x() = std::nan("");
  Sighting collapsed = s.sightings[13];
  for (auto& px : collapsed.corners_px) px = collapsed.corners_px[0];
  const Sighting duplicate = s.sightings[14];
  for (const Sighting& bad : {unknown_camera, unknown_tag, nan_corner, collapsed, duplicate})
    s.sightings.push_back(bad);

  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, {}, opt);
  auto reason_of = [&](std::size_t index) -> std::string {
    for (const auto& rej : r.rejected)
      if (rej.index == index) return rej.reason;
    return "";
  };
  EXPECT_NE(reason_of(n).find("not in the rig"), std::string::npos);
  EXPECT_NE(reason_of(n + 1).find("not in the map"), std::string::npos);
  EXPECT_NE(reason_of(n + 2).find("non-finite"), std::string::npos);
  EXPECT_NE(reason_of(n + 3).find("degenerate"), std::string::npos);
  EXPECT_NE(reason_of(n + 4).find("duplicate"), std::string::npos);
  int outliers = 0;
  for (const auto& rej : r.rejected)
    if (rej.reason.rfind("outlier", 0) == 0) {
      ++outliers;
      EXPECT_EQ(rej.tag_id, 5);
    }
  EXPECT_GE(outliers, moved * 9 / 10);
  const CameraCalibration& right = cameraNamed(r, "right");
  EXPECT_LT(positionError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.002);
  EXPECT_LT(rotationError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.1 * kDeg);
  EXPECT_EQ(r.sightings_total, r.sightings_used + r.sightings_rejected + r.sightings_unused);
  const std::string md = calibrationReportMarkdown(r, "test");
  EXPECT_NE(md.find("not in the map"), std::string::npos);
  EXPECT_NE(md.find("| right | estimated"), std::string::npos);
}

TEST(ExtrinsicCalibrationSim, RefinesTheMapWithoutLosingTheGauge) {
  Scene s = makeScene(false, 0.0, false);
  TagMap surveyed;  // three tags hung ~3 cm off their surveyed place
  for (const MapTag& t : s.map.tags()) {
    MapTag m = t;
    if (t.id == 3 || t.id == 8 || t.id == 20) m.T_map_tag.translation() += Eigen::Vector3d(0.02, -0.02, 0.01);
    surveyed.add(m);
  }
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  opt.refine_map = true;
  const CalibrationResult r = calibrateExtrinsics(surveyed, s.initial, s.sightings, {}, opt);
  EXPECT_TRUE(r.map_anchor.empty());  // the survey's priors hold the gauge
  // The priors (5 cm per tag) hold the map frame only to ~5 cm / sqrt(tags):
  // compare tag centres after the best rigid alignment onto the truth.
  std::vector<Eigen::Vector3d> refined_centres, true_centres;
  for (const MapTag& t : s.map.tags()) {
    const MapTag* refined = r.map.find(t.family, t.id);
    ASSERT_TRUE(refined);
    refined_centres.push_back(refined->T_map_tag.translation());
    true_centres.push_back(t.T_map_tag.translation());
  }
  const Pose3 align = rigidAlignment(refined_centres, true_centres);
  for (std::size_t i = 0; i < true_centres.size(); ++i) {
    const int id = s.map.tags()[i].id;
    const double e = (align * refined_centres[i] - true_centres[i]).norm();
    EXPECT_LT(e, 0.01) << "tag " << id;  // the moved ones were 30 mm off; 5-7 m away, 0.2 px noise
  }
  const CameraCalibration& right = cameraNamed(r, "right");
  EXPECT_LT(positionError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.002);
  EXPECT_LT(rotationError(right.T_base_camera, s.truth.cameras[1].T_base_camera), 0.1 * kDeg);
  EXPECT_LT(r.rms_after_px, 0.35);

  // Without priors one tag is held fixed instead, and the rest follows it.
  opt.map_prior_sigma_m = 0.0;
  const CalibrationResult anchored = calibrateExtrinsics(surveyed, s.initial, s.sightings, {}, opt);
  EXPECT_FALSE(anchored.map_anchor.empty());
  EXPECT_LT(anchored.rms_after_px, 0.35);
  const CameraCalibration& right2 = cameraNamed(anchored, "right");
  EXPECT_LT(positionError(right2.T_base_camera, s.truth.cameras[1].T_base_camera), 0.003);
}

TEST(ExtrinsicCalibrationSim, ProblemsThatCannotBePosedAreErrors) {
  const Scene s = makeScene(false, 0.0, false);
  CalibrationOptions opt;
  // No camera fixed, no odometry: no unique answer.
  EXPECT_THROW(calibrateExtrinsics(s.map, s.initial, s.sightings, {}, opt), InputError);
  opt.fixed_cameras = {"front"};
  try {
    calibrateExtrinsics(s.map, s.initial, s.sightings, {}, opt);
    ADD_FAILURE() << "expected an error for a fixed camera not in the rig";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("front"), std::string::npos);
  }
  opt.fixed_cameras = {"left"};
  const std::vector<Sighting> few(s.sightings.begin(), s.sightings.begin() + 6);
  try {
    calibrateExtrinsics(s.map, s.initial, few, {}, opt);
    ADD_FAILURE() << "expected an error for too few frames";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too few usable frames"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibrateExtrinsics(s.map, s.initial, {}, {}, opt), InputError);
  // Unsynchronised cameras without odometry: no frame holds two cameras.
  const Scene unsynced = makeScene(false, 0.037, false);
  try {
    calibrateExtrinsics(unsynced.map, unsynced.initial, unsynced.sightings, {}, opt);
    ADD_FAILURE() << "expected an error: no frame constrains anything";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("constrain nothing"), std::string::npos) << e.what();
  }
}

// ---- odometry noise and the guards against divergence ----------------------

// The issue's odometry (1.5 % scale error, 0.2 deg/m of yaw drift, heading
// noise that grows with the distance driven: 0.3 deg/sqrt(m)) on the test
// scene's loop, cameras unsynchronised (every frame holds one camera: the
// odometry alone relates them).
Scene issueScene(unsigned seed) {
  Scene s;
  SceneOptions o;
  o.duration_s = 60.0;
  o.rate_hz = 10.0;
  o.camera_offsets_s = {0.0, 0.043};
  o.seed = seed;
  s.sightings = sceneSightings(s.map, s.truth, o);
  OdometryNoiseSpec n;
  n.scale_error = 0.015;
  n.turn_scale_error = 0.01;
  n.yaw_drift_deg_per_m = 0.2;
  n.distance_noise_m_per_sqrt_m = 0.01;
  n.distance_noise_m_per_sqrt_rad = 0.002;
  n.yaw_noise_deg_per_sqrt_m = 0.3;
  n.yaw_noise_deg_per_sqrt_rad = 0.3;
  s.odometry = sceneOdometrySim(o.duration_s + 1.0, n, 50.0, seed + 100);
  return s;
}

// Camera c of r against the truth: within max_m / max_rad and, per axis of
// its position, within 3 reported standard deviations.
void expectCovered(const CalibrationResult& r, const Rig& truth, int c, double max_m, double max_rad,
                   const std::string& label) {
  const CameraCalibration& cc = r.cameras[c];
  const Eigen::Vector3d e = cc.T_base_camera.translation() - truth.cameras[c].T_base_camera.translation();
  EXPECT_LT(e.norm(), max_m) << label;
  EXPECT_LT(rotationError(cc.T_base_camera, truth.cameras[c].T_base_camera), max_rad) << label;
  ASSERT_TRUE(cc.has_stddev) << label;
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(e[i]), 3.0 * cc.stddev[i]) << label << " axis " << i;
  std::printf("[ %s ] %s off by %.2f/%.2f/%.2f mm (std %.2f/%.2f/%.2f mm), %.4f deg\n", label.c_str(),
              cc.name.c_str(), e.x() * 1e3, e.y() * 1e3, e.z() * 1e3, cc.stddev[0] * 1e3, cc.stddev[1] * 1e3,
              cc.stddev[2] * 1e3, rotationError(cc.T_base_camera, truth.cameras[c].T_base_camera) / kDeg);
}

TEST(ExtrinsicCalibrationSim, IssueOdometryFromTheTrueRigDoesNotDivergeAndItsSigmaCoversTheError) {
  for (unsigned seed : {3u, 4u}) {
    const Scene s = issueScene(seed);
    CalibrationOptions opt;
    opt.fixed_cameras = {"left"};
    // A guess 10x too confident about the heading: corrected, not trusted.
    opt.odom_sigma_rad_per_sqrt_m = 0.0005;
    opt.odom_sigma_rad_per_sqrt_rad = 0.0005;
    const CalibrationResult r = calibrateExtrinsics(s.map, s.truth, s.sightings, s.odometry, opt);
    EXPECT_TRUE(r.errors.empty()) << r.errors.front();
    EXPECT_TRUE(r.odometry_noise_estimated);
    EXPECT_GT(r.odometry_chi2_per_dof, 3.0);  // the guess did not fit the residuals ...
    // ... and the estimate is the simulated noise (0.3 deg/sqrt(m) = 0.0052 rad/sqrt(m)) within a factor 2.
    const double a4 = 0.3 * kDeg;
    EXPECT_GT(r.odometry_noise.heading_rad_per_sqrt_m, 0.5 * a4);
    EXPECT_LT(r.odometry_noise.heading_rad_per_sqrt_m, 2.0 * a4);
    EXPECT_GT(r.odometry_noise.distance_m_per_sqrt_m, 0.005);
    EXPECT_LT(r.odometry_noise.distance_m_per_sqrt_m, 0.02);
    EXPECT_LT(r.pixel_sigma_px, 0.35);
    expectCovered(r, s.truth, 1, 0.003, 0.1 * kDeg, "issue odometry, seed " + std::to_string(seed));
  }
}

TEST(ExtrinsicCalibrationSim, AWrongStartConvergesOrStopsWithAnError) {
  // 20 cm / 10 deg off, in several directions.
  const Scene s = issueScene(5);
  // The README's row (calibration_data.wrong_start.*): how many of the three
  // converge, the worst error against the truth, and how far apart the
  // converged solutions are (the same solution: well under a mm).
  int converged = 0;
  double worst_m = 0.0, worst_rad = 0.0, spread_m = 0.0;
  std::vector<Pose3> solutions;
  for (unsigned seed : {61u, 62u, 63u}) {
    Rig initial = s.truth;
    initial.cameras[1].T_base_camera = perturbed(s.truth.cameras[1].T_base_camera, 0.20, 10 * kDeg, seed);
    CalibrationOptions opt;
    opt.fixed_cameras = {"left"};
    const CalibrationResult r = calibrateExtrinsics(s.map, initial, s.sightings, s.odometry, opt);
    if (!r.errors.empty()) continue;  // stopped: allowed, never silently wrong
    expectCovered(r, s.truth, 1, 0.003, 0.1 * kDeg, "20 cm / 10 deg start, seed " + std::to_string(seed));
    const Pose3& got = r.cameras[1].T_base_camera;
    ++converged;
    worst_m = std::max(worst_m, positionError(got, s.truth.cameras[1].T_base_camera));
    worst_rad = std::max(worst_rad, rotationError(got, s.truth.cameras[1].T_base_camera));
    for (const Pose3& other : solutions) spread_m = std::max(spread_m, positionError(got, other));
    solutions.push_back(got);
  }
  EXPECT_LT(spread_m, 0.0002);  // converged ones end at the same rig (0.2 mm)
  checkFigure("calibration_data.wrong_start.converged", converged, Band::kCount);
  checkFigure("calibration_data.wrong_start.worst_pos_m", worst_m, Band::kError);
  checkFigure("calibration_data.wrong_start.worst_rot_deg", worst_rad / kDeg, Band::kError);
}

TEST(ExtrinsicCalibrationSim, ADivergedSolutionIsAnErrorThatSaysWhatToCheck) {
  const Scene s = issueScene(6);
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  // Intrinsics that are not the cameras' (focal length 25 % long): no rig fits.
  Rig wrong_intrinsics = s.truth;
  for (RigCamera& c : wrong_intrinsics.cameras) {
    CameraIntrinsics k = c.model.intrinsics();
    k.fx *= 1.25;
    k.fy *= 1.25;
    c.model = CameraModel(k);
  }
  CalibrationResult r = calibrateExtrinsics(s.map, wrong_intrinsics, s.sightings, s.odometry, opt);
  ASSERT_FALSE(r.errors.empty()) << "pixel noise " << r.pixel_sigma_px;
  EXPECT_GT(r.pixel_sigma_px, opt.max_pixel_sigma_px);
  EXPECT_NE(r.errors.front().find("intrinsics"), std::string::npos) << r.errors.front();
  // A start beyond the bound: the solution moves the camera by more than 0.5 m / 30 deg.
  Rig far = s.truth;
  far.cameras[1].T_base_camera = perturbed(s.truth.cameras[1].T_base_camera, 0.6, 45 * kDeg, 71);
  r = calibrateExtrinsics(s.map, far, s.sightings, s.odometry, opt);
  ASSERT_FALSE(r.errors.empty());
  bool names_move = false;
  for (const std::string& e : r.errors) names_move = names_move || e.find("camera right moved") != std::string::npos;
  EXPECT_TRUE(names_move) << r.errors.front();
  // ... which is no error when the bound allows it.
  opt.max_camera_move_m = 1.0;
  opt.max_camera_move_rad = 60 * kDeg;
  r = calibrateExtrinsics(s.map, far, s.sightings, s.odometry, opt);
  for (const std::string& e : r.errors) EXPECT_EQ(e.find("camera right moved"), std::string::npos) << e;
}

// ---- real data --------------------------------------------------------------

bool isDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// key: the data set's name in doc/figures.yaml.
void checkRealData(const std::string& name, const std::string& key) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/" + name;
  if (!isDir(dir)) GTEST_SKIP() << "real data not available: " << dir;
  const TagMap map = loadTagMap(dir + "/map.yaml");
  const Rig rig = loadRig(dir + "/rig.yaml");
  const Rig expected = loadRig(dir + "/expected_rig.yaml");
  const std::vector<Sighting> sightings = readSightingsCsv(dir + "/sightings.csv");
  CalibrationOptions opt;
  opt.fixed_cameras = {"cam0"};
  const CalibrationResult r = calibrateExtrinsics(map, rig, sightings, {}, opt);
  const int c = r.rig.indexOf("cam1");
  ASSERT_GE(c, 0);
  const Pose3& got = r.rig.cameras[c].T_base_camera;
  const Pose3& want = expected.cameras[expected.indexOf("cam1")].T_base_camera;
  std::printf("[ %s ] cam1 off expected by %.2f mm, %.3f deg; RMS %.3f -> %.3f px; frames %d used; "
              "sightings %d used, %d rejected; %.2f s\n",
              name.c_str(), positionError(got, want) * 1000.0, rotationError(got, want) / kDeg, r.rms_before_px,
              r.rms_after_px, r.frames_used, r.sightings_used, r.sightings_rejected, r.solve_time_s);
  EXPECT_LT(positionError(got, want), 0.005);
  EXPECT_LT(rotationError(got, want), 0.25 * kDeg);
  EXPECT_LT(r.rms_after_px, 0.5);
  EXPECT_LT(cameraNamed(r, "cam1").rms_after_px, 0.5);
  EXPECT_TRUE(r.rig.cameras[0].T_base_camera.isApprox(rig.cameras[0].T_base_camera));
  // The README's row (calibration_data.<key>.*): against the published calibration.
  const std::string k = "calibration_data." + key + ".";
  checkFigure(k + "cam1_pos_m", positionError(got, want), Band::kError);
  checkFigure(k + "cam1_rot_deg", rotationError(got, want) / kDeg, Band::kError);
  checkFigure(k + "rms_before_px", r.rms_before_px, Band::kError);
  checkFigure(k + "rms_after_px", r.rms_after_px, Band::kError);
}

TEST(ExtrinsicCalibrationRealData, TagslamStereoCam1MatchesTagslam) { checkRealData("tagslam-stereo", "tagslam"); }

TEST(ExtrinsicCalibrationRealData, EurocStereoGridCam1MatchesFactoryCalibration) {
  checkRealData("euroc-stereo-grid", "euroc");
}

}  // namespace
}  // namespace visualloc
