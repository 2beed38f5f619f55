// --refine-intrinsics (CalibrationOptions::refine_intrinsics): the
// intrinsics of a camera recovered with its extrinsics in the synthetic
// scene of calibration_test_scene.h (against the truth it was made with),
// the observability refusal, and the real EuRoC data against its factory
// calibration.
#include "visualloc/calibration/extrinsic_calibration.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calibration/calibration_test_scene.h"
#include "visualloc/core/error.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

using namespace calib_test;

constexpr double kDeg = M_PI / 180.0;
using testing::Band;
using testing::checkFigure;

double positionError(const Pose3& a, const Pose3& b) { return (a.translation() - b.translation()).norm(); }
double rotationError(const Pose3& a, const Pose3& b) { return rotationAngleBetween(a.linear(), b.linear()); }

const IntrinsicsCalibration* intrinsicsOf(const CalibrationResult& r, const std::string& camera) {
  for (const IntrinsicsCalibration& ic : r.intrinsics)
    if (ic.camera == camera) return &ic;
  return nullptr;
}

// The "right" camera's rig.yaml intrinsics as a poor factory calibration:
// f +2 %, centre +5 px, k1 -0.08 -> -0.05.
CameraModel poorFactory(const CameraModel& truth) {
  CameraIntrinsics k = truth.intrinsics();
  k.fx *= 1.02;
  k.fy *= 1.02;
  k.cx += 5.0;
  k.cy += 5.0;
  k.coefficients[0] = -0.05;
  return CameraModel(k);
}

// The scene's drive (50 s loop, 0.2 px corner noise, wheel odometry), the
// "left" camera held fixed, "right" 5 cm / 5 deg off its truth.
struct Scene {
  TagMap map = sceneMap();
  Rig truth = sceneRig();
  Rig initial = truth;
  std::vector<Sighting> sightings;
  std::vector<StampedPose> odometry;
};

Scene makeScene() {
  Scene s;
  SceneOptions o;
  s.sightings = sceneSightings(s.map, s.truth, o);
  s.odometry = sceneOdometry(o.duration_s + 1.0);
  s.initial.cameras[1].T_base_camera = perturbed(s.truth.cameras[1].T_base_camera, 0.05, 5 * kDeg, 21);
  return s;
}

CalibrationOptions options(bool refine) {
  CalibrationOptions opt;
  opt.fixed_cameras = {"left"};
  if (refine) opt.refine_intrinsics = {"right"};
  opt.bootstrap_replicates = 20;
  return opt;
}

void printIntrinsics(const IntrinsicsCalibration& ic, const CameraIntrinsics& truth) {
  std::vector<double> t = {truth.fx, truth.fy, truth.cx, truth.cy};
  t.insert(t.end(), truth.coefficients.begin(), truth.coefficients.end());
  std::printf("  %s: %d sightings, cells %.0f %%, radius %.0f %%, emptiest half %.1f %%\n", ic.camera.c_str(),
              ic.sightings, ic.cell_fraction * 100, ic.radius_fraction * 100, ic.min_half_fraction * 100);
  for (std::size_t i = 0; i < ic.names.size(); ++i)
    std::printf("  %-3s initial %10.5f refined %10.5f truth %10.5f std %9.5f%s (error %.2f sigma)\n",
                ic.names[i].c_str(), ic.initial[i], ic.value[i], t[i], ic.has_stddev ? ic.stddev[i] : -1.0,
                ic.held[i] ? " held" : "",
                ic.has_stddev && ic.stddev[i] > 0 ? std::abs(ic.value[i] - t[i]) / ic.stddev[i] : 0.0);
}

// A poor factory calibration leaks into the extrinsics without
// --refine-intrinsics, and comes back with it.
TEST(IntrinsicsCalibrationSim, PoorFactoryIntrinsicsRecovered) {
  Scene s = makeScene();
  const CameraIntrinsics truth = s.truth.cameras[1].model.intrinsics();
  s.initial.cameras[1].model = poorFactory(s.truth.cameras[1].model);
  const Pose3& T_true = s.truth.cameras[1].T_base_camera;

  // Without: the extrinsics absorb what they can of the wrong intrinsics.
  const CalibrationResult off = calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, options(false));
  const double off_pos = positionError(off.cameras[1].T_base_camera, T_true);
  const double off_rot = rotationError(off.cameras[1].T_base_camera, T_true);
  std::printf("without --refine-intrinsics: right %.2f mm / %.3f deg off the truth, RMS %.3f px\n", off_pos * 1e3,
              off_rot / kDeg, off.rms_after_px);
  EXPECT_GT(off_pos, 0.005);  // pulled off by more than the 2 mm a good calibration gives here
  EXPECT_GT(off.rms_after_px, 0.5);  // and the model does not fit: 0.2 px noise gives ~0.28 px
  const std::string k = "calibration_intrinsics.poor_factory.";
  checkFigure(k + "without_pos_m", off_pos, Band::kError);
  checkFigure(k + "without_rot_deg", off_rot / kDeg, Band::kError);
  checkFigure(k + "without_rms_px", off.rms_after_px, Band::kError);

  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, options(true));
  ASSERT_TRUE(r.errors.empty()) << r.errors.front();
  const IntrinsicsCalibration* ic = intrinsicsOf(r, "right");
  ASSERT_NE(ic, nullptr);
  ASSERT_TRUE(ic->refined) << ic->refused_reason;
  ASSERT_TRUE(ic->has_stddev);
  printIntrinsics(*ic, truth);
  const double pos = positionError(r.cameras[1].T_base_camera, T_true);
  const double rot = rotationError(r.cameras[1].T_base_camera, T_true);
  std::printf("with --refine-intrinsics right: %.2f mm / %.3f deg off the truth, RMS %.3f px\n", pos * 1e3,
              rot / kDeg, r.rms_after_px);
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  // Each estimated value within 3 of its (honest) sigma of the truth, and
  // the focal lengths within 0.5 % (a quarter of the error put in).
  std::vector<double> t = {truth.fx, truth.fy, truth.cx, truth.cy};
  t.insert(t.end(), truth.coefficients.begin(), truth.coefficients.end());
  double max_sigma = 0.0;
  for (std::size_t i = 0; i < ic->names.size(); ++i) {
    if (ic->held[i]) continue;
    EXPECT_LT(std::abs(ic->value[i] - t[i]), 3.0 * ic->stddev[i]) << ic->names[i];
    max_sigma = std::max(max_sigma, std::abs(ic->value[i] - t[i]) / ic->stddev[i]);
  }
  // The README's row: the extrinsics and RMS with the flag, fx, cx, k1 off
  // the truth (absolute, px or unitless) and their std, the worst value in sigma.
  checkFigure(k + "with_pos_m", pos, Band::kError);
  checkFigure(k + "with_rot_deg", rot / kDeg, Band::kError);
  checkFigure(k + "with_rms_px", r.rms_after_px, Band::kError);
  for (int i : {0, 2, 4}) {  // fx, cx, k1
    checkFigure(k + ic->names[i] + "_error", std::abs(ic->value[i] - t[i]), Band::kError);
    checkFigure(k + ic->names[i] + "_std", ic->stddev[i], Band::kError);
  }
  checkFigure(k + "max_sigma", max_sigma, Band::kRatio);
  EXPECT_FALSE(ic->held[0] || ic->held[1] || ic->held[2] || ic->held[3] || ic->held[4]);  // f, c, k1 estimated
  EXPECT_LT(std::abs(ic->value[0] / truth.fx - 1.0), 0.005);
  EXPECT_LT(std::abs(ic->value[1] / truth.fy - 1.0), 0.005);
  // The extrinsics as a calibration with the true intrinsics gets them.
  EXPECT_LT(pos, 0.003);
  EXPECT_LT(rot, 0.1 * kDeg);
  EXPECT_LT(r.rms_after_px, 0.35);
  // The refined rig carries them, with their std as intrinsics_sigma.
  const CameraIntrinsics& out = r.rig.cameras[1].model.intrinsics();
  EXPECT_DOUBLE_EQ(out.fx, ic->value[0]);
  EXPECT_DOUBLE_EQ(out.coefficients[0], ic->value[4]);
  ASSERT_EQ(r.rig.cameras[1].intrinsics_sigma.size(), ic->names.size());
  EXPECT_DOUBLE_EQ(r.rig.cameras[1].intrinsics_sigma[0], ic->stddev[0]);
  // The fixed camera's intrinsics are untouched.
  EXPECT_EQ(r.rig.cameras[0].model.intrinsics().fx, s.truth.cameras[0].model.intrinsics().fx);
}

// With the true intrinsics, refining them does no harm.
TEST(IntrinsicsCalibrationSim, TrueIntrinsicsStay) {
  const Scene s = makeScene();
  const CameraIntrinsics truth = s.truth.cameras[1].model.intrinsics();
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, options(true));
  ASSERT_TRUE(r.errors.empty()) << r.errors.front();
  const IntrinsicsCalibration* ic = intrinsicsOf(r, "right");
  ASSERT_NE(ic, nullptr);
  ASSERT_TRUE(ic->refined && ic->has_stddev);
  printIntrinsics(*ic, truth);
  double max_sigma = 0.0;
  for (std::size_t i = 0; i < ic->names.size(); ++i) {
    if (ic->held[i]) continue;
    EXPECT_LT(std::abs(ic->value[i] - ic->initial[i]), 3.0 * ic->stddev[i]) << ic->names[i];
    max_sigma = std::max(max_sigma, std::abs(ic->value[i] - ic->initial[i]) / ic->stddev[i]);
  }
  checkFigure("calibration_intrinsics.true_intrinsics.max_move_sigma", max_sigma, Band::kRatio);
  EXPECT_LT(positionError(r.cameras[1].T_base_camera, s.truth.cameras[1].T_base_camera), 0.003);
  EXPECT_LT(rotationError(r.cameras[1].T_base_camera, s.truth.cameras[1].T_base_camera), 0.1 * kDeg);
}

// A drive that shows the camera only the top-left of its image: refused,
// the intrinsics held, a warning saying what to record.
TEST(IntrinsicsCalibrationSim, LittleCoverageRefused) {
  Scene s = makeScene();
  std::vector<Sighting> corner;
  for (const Sighting& x : s.sightings) {
    bool inside = true;
    for (const Eigen::Vector2d& p : x.corners_px) inside = inside && p.x() < 200 && p.y() < 160;
    if (x.camera == "left" || inside) corner.push_back(x);
  }
  s.initial.cameras[1].model = poorFactory(s.truth.cameras[1].model);
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, corner, s.odometry, options(true));
  const IntrinsicsCalibration* ic = intrinsicsOf(r, "right");
  ASSERT_NE(ic, nullptr);
  std::printf("top-left only: %d sightings, cells %.0f %%\n", ic->sightings, ic->cell_fraction * 100);
  EXPECT_FALSE(ic->refined);
  EXPECT_LT(ic->cell_fraction, 0.2);  // 200 x 160 of 640 x 480: 2 x 2 of the 8 x 6 cells, ~8 %
  EXPECT_NE(ic->refused_reason.find("REFUSED"), std::string::npos);
  EXPECT_NE(ic->refused_reason.find("every part of the image"), std::string::npos);
  bool warned = false;
  for (const std::string& w : r.warnings) warned = warned || w.find("REFUSED") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_EQ(r.rig.cameras[1].model.intrinsics().fx, s.initial.cameras[1].model.intrinsics().fx);
}

// A window about the centre (half the width and height: a third of the
// cells, out to half the half-diagonal): refined, with the coverage warning,
// and the distortion terms that radius cannot determine held at rig.yaml's.
TEST(IntrinsicsCalibrationSim, PartialCoverageWarnsAndHoldsDistortion) {
  Scene s = makeScene();
  std::vector<Sighting> part;
  for (const Sighting& x : s.sightings) {
    bool inside = true;
    for (const Eigen::Vector2d& p : x.corners_px)
      inside = inside && p.x() > 160 && p.x() < 480 && p.y() > 120 && p.y() < 360;
    if (x.camera == "left" || inside) part.push_back(x);
  }
  const CalibrationResult r = calibrateExtrinsics(s.map, s.initial, part, s.odometry, options(true));
  const IntrinsicsCalibration* ic = intrinsicsOf(r, "right");
  ASSERT_NE(ic, nullptr);
  std::printf("centre window: %d sightings, cells %.0f %%, radius %.0f %%, emptiest half %.0f %%\n", ic->sightings,
              ic->cell_fraction * 100, ic->radius_fraction * 100, ic->min_half_fraction * 100);
  ASSERT_TRUE(ic->refined) << ic->refused_reason;
  printIntrinsics(*ic, s.truth.cameras[1].model.intrinsics());
  EXPECT_LT(ic->cell_fraction, 0.5);
  EXPECT_LT(ic->radius_fraction, 0.6);
  bool warned = false, said_held = false;
  for (const std::string& w : r.warnings) {
    warned = warned || w.find("little of the image") != std::string::npos;
    said_held = said_held || w.find("k2, p1, p2, k3 held") != std::string::npos;
  }
  EXPECT_TRUE(warned);
  EXPECT_TRUE(said_held);
  for (int i : {5, 6, 7, 8}) {  // k2, p1, p2, k3
    EXPECT_TRUE(ic->held[i]) << ic->names[i];
    EXPECT_EQ(ic->value[i], ic->initial[i]) << ic->names[i];
  }
  EXPECT_FALSE(ic->held[4]);  // k1: the radius reaches 40 %
  const double fx_true = s.truth.cameras[1].model.intrinsics().fx;
  checkFigure("calibration_intrinsics.centre_window.cell_fraction", ic->cell_fraction, Band::kFraction);
  checkFigure("calibration_intrinsics.centre_window.fx_error", std::abs(ic->value[0] - fx_true), Band::kError);
  checkFigure("calibration_intrinsics.centre_window.fx_std", ic->stddev[0], Band::kError);
}

TEST(IntrinsicsCalibrationSim, UnknownCameraIsAnError) {
  const Scene s = makeScene();
  CalibrationOptions opt = options(false);
  opt.refine_intrinsics = {"middle"};
  try {
    calibrateExtrinsics(s.map, s.initial, s.sightings, s.odometry, opt);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'middle'"), std::string::npos) << e.what();
  }
}

bool isDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// EuRoC's grid drive shows cam1 its tags in the top-left of the image only
// (under 1 % of the corners right of or below the principal point):
// --refine-intrinsics refuses, saying why. Forced (the half floor at 0),
// cy moves 3 px, many of its sigma, from the factory value, and f depends on
// whether k3 is held or free: what the refusal protects against (the
// README's row, calibration_intrinsics.euroc*).
TEST(IntrinsicsCalibrationRealData, EurocCam1Refused) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/euroc-stereo-grid";
  if (!isDir(dir)) GTEST_SKIP() << "no " << dir << " (VISUALLOC_SHARED_DATA)";
  const TagMap map = loadTagMap(dir + "/map.yaml");
  const Rig rig = loadRig(dir + "/rig.yaml");
  const std::vector<Sighting> sightings = readSightingsCsv(dir + "/sightings.csv");
  CalibrationOptions opt;
  opt.fixed_cameras = {"cam0"};
  opt.refine_intrinsics = {"cam1"};
  opt.bootstrap_replicates = 0;
  const CalibrationResult r = calibrateExtrinsics(map, rig, sightings, {}, opt);
  const IntrinsicsCalibration* ic = intrinsicsOf(r, "cam1");
  ASSERT_NE(ic, nullptr);
  std::printf("euroc cam1: cells %.0f %%, emptiest half %.2f %%: %s\n", ic->cell_fraction * 100,
              ic->min_half_fraction * 100, ic->refused_reason.c_str());
  EXPECT_FALSE(ic->refined);
  EXPECT_NE(ic->refused_reason.find("do not surround the principal point"), std::string::npos);
  EXPECT_EQ(r.rig.cameras[1].model.intrinsics().cy, rig.cameras[1].model.intrinsics().cy);
  checkFigure("calibration_intrinsics.euroc.refused", ic->refined ? 0.0 : 1.0, Band::kCount);
  checkFigure("calibration_intrinsics.euroc.min_half_fraction", ic->min_half_fraction, Band::kError);

  // Forced (the half floor at 0), what the refusal protects against: cy
  // moves by many of its (formal: no bootstrap here) sigma from the factory
  // value; and the focal length depends on whether k3 is free (the corners
  // reach 99 % of the half-diagonal, so it is by default) or held (the
  // k3 radius floor raised above what the drive reaches).
  opt.intrinsics_min_half = 0.0;
  const CalibrationResult k3_free = calibrateExtrinsics(map, rig, sightings, {}, opt);
  opt.intrinsics_radius_k3 = 1.01;
  const CalibrationResult held = calibrateExtrinsics(map, rig, sightings, {}, opt);
  const IntrinsicsCalibration *ifree = intrinsicsOf(k3_free, "cam1"), *ih = intrinsicsOf(held, "cam1");
  ASSERT_TRUE(ih && ifree);
  ASSERT_TRUE(ih->refined && ifree->refined && ifree->has_stddev) << ih->refused_reason << ifree->refused_reason;
  const int k3 = static_cast<int>(std::find(ih->names.begin(), ih->names.end(), "k3") - ih->names.begin());
  ASSERT_LT(k3, static_cast<int>(ih->names.size()));
  EXPECT_TRUE(ih->held[k3]);
  EXPECT_FALSE(ifree->held[k3]);
  const double cy_px = std::abs(ifree->value[3] - ifree->initial[3]), cy_sigma = cy_px / ifree->stddev[3];
  std::printf("euroc cam1 forced: cy %+.2f px (%.1f sigma); fx %+.2f px with k3 free, %+.2f px with k3 held\n",
              ifree->value[3] - ifree->initial[3], cy_sigma, ifree->value[0] - ifree->initial[0],
              ih->value[0] - ih->initial[0]);
  EXPECT_GT(cy_sigma, 3.0);  // far outside what its std says: the forced answer is not to be trusted
  checkFigure("calibration_intrinsics.euroc_forced.cy_change_px", cy_px, Band::kError);
  checkFigure("calibration_intrinsics.euroc_forced.cy_change_sigma", cy_sigma, Band::kRatio);
  checkFigure("calibration_intrinsics.euroc_forced.fx_change_px_k3_held", std::abs(ih->value[0] - ih->initial[0]),
              Band::kError);
  checkFigure("calibration_intrinsics.euroc_forced.fx_change_px_k3_free",
              std::abs(ifree->value[0] - ifree->initial[0]), Band::kError);
}

// TagSLAM's hand-held stereo (1280x1024 equidistant, cam0 fixed) sees
// cam1's whole image. Its intrinsics refined from the whole drive stay
// within 1 % of the factory focal length and 1 % of the width of its centre
// (a factory calibration is not that far off; the simulated test puts in
// 2 %), and those from the first and from the second half of the drive agree
// to 0.5 % of f and of the width (a quarter of the 2 % error the refinement
// is meant to catch). Not asserted, printed: how many combined honest sigma
// apart the halves are (measured 9-11 sigma on f and k1: the intrinsics'
// std from one drive is too small on real data, as the extrinsics' formal
// std is).
TEST(IntrinsicsCalibrationRealData, TagslamCam1NearFactoryHalvesClose) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/tagslam-stereo";
  if (!isDir(dir)) GTEST_SKIP() << "no " << dir << " (VISUALLOC_SHARED_DATA)";
  const TagMap map = loadTagMap(dir + "/map.yaml");
  const Rig rig = loadRig(dir + "/rig.yaml");
  const std::vector<Sighting> sightings = readSightingsCsv(dir + "/sightings.csv");
  ASSERT_GT(sightings.size(), 100u);
  CalibrationOptions opt;
  opt.fixed_cameras = {"cam0"};
  opt.refine_intrinsics = {"cam1"};
  opt.bootstrap_replicates = 30;
  const TimeNs middle = sightings[sightings.size() / 2].stamp_ns;
  std::vector<Sighting> first, second;
  for (const Sighting& x : sightings) (x.stamp_ns < middle ? first : second).push_back(x);
  const CalibrationResult all = calibrateExtrinsics(map, rig, sightings, {}, opt);
  const CalibrationResult a = calibrateExtrinsics(map, rig, first, {}, opt);
  const CalibrationResult b = calibrateExtrinsics(map, rig, second, {}, opt);
  const IntrinsicsCalibration *ic = intrinsicsOf(all, "cam1"), *ia = intrinsicsOf(a, "cam1"),
                              *ib = intrinsicsOf(b, "cam1");
  ASSERT_TRUE(ic && ia && ib);
  ASSERT_TRUE(ic->refined && ia->refined && ib->refined) << ic->refused_reason << ia->refused_reason;
  ASSERT_TRUE(ic->has_stddev && ia->has_stddev && ib->has_stddev);
  printIntrinsics(*ic, rig.cameras[1].model.intrinsics());
  for (const std::string& w : all.warnings) std::printf("  warning: %s\n", w.c_str());
  const std::string k = "calibration_intrinsics.tagslam.";
  checkFigure(k + "cell_fraction", ic->cell_fraction, Band::kFraction);
  checkFigure(k + "radius_fraction", ic->radius_fraction, Band::kFraction);
  int held = 0;
  for (std::size_t i = 0; i < ic->names.size(); ++i) held += ic->held[i] ? 1 : 0;
  checkFigure(k + "held", held, Band::kCount);
  for (std::size_t i = 0; i < ic->names.size(); ++i) {
    if (ic->held[i] || ia->held[i] || ib->held[i]) continue;
    const double sigma = std::hypot(ia->stddev[i], ib->stddev[i]);
    if (i == 0) checkFigure(k + "fx_halves_sigma", std::abs(ia->value[i] - ib->value[i]) / sigma, Band::kRatio);
    std::printf("  halves %-3s %10.5f vs %10.5f: %.2f combined sigma\n", ic->names[i].c_str(), ia->value[i],
                ib->value[i], std::abs(ia->value[i] - ib->value[i]) / sigma);
  }
  const double width = rig.cameras[1].model.width();
  for (int i = 0; i < 4; ++i) {
    const double scale = i < 2 ? ic->initial[i] : width;
    std::printf("  %s: whole drive %+.3f px from the factory value (%.2f %%), halves %.3f px apart (%.2f %%)\n",
                ic->names[i].c_str(), ic->value[i] - ic->initial[i], 100 * (ic->value[i] - ic->initial[i]) / scale,
                ia->value[i] - ib->value[i], 100 * (ia->value[i] - ib->value[i]) / scale);
    EXPECT_LT(std::abs(ic->value[i] - ic->initial[i]), 0.01 * scale) << ic->names[i];
    EXPECT_LT(std::abs(ia->value[i] - ib->value[i]), 0.005 * scale) << ic->names[i];
    // The README's row: each of fx, fy, cx, cy, how far from the factory
    // value (px, absolute) and how far apart the halves (px, absolute).
    checkFigure(k + ic->names[i] + "_change_px", std::abs(ic->value[i] - ic->initial[i]), Band::kError);
    if (i == 0) {  // ... and fx as a fraction of itself
      checkFigure(k + "fx_halves_px", std::abs(ia->value[i] - ib->value[i]), Band::kError);
      checkFigure(k + "fx_change_rel", std::abs(ic->value[i] - ic->initial[i]) / ic->initial[i], Band::kError);
      checkFigure(k + "fx_halves_rel", std::abs(ia->value[i] - ib->value[i]) / ic->initial[i], Band::kError);
    }
  }
}

}  // namespace
}  // namespace visualloc
