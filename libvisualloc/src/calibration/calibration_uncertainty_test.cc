// The honest standard deviations (frame-block bootstrap, intrinsics'
// uncertainty) and the split-half check, on the real data of
// VISUALLOC_SHARED_DATA against their published calibrations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/calibration/split_half.h"
#include "visualloc/core/error.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

constexpr double kDeg = M_PI / 180.0;
using testing::Band;
using testing::checkFigure;

bool isDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

struct RealData {
  TagMap map;
  Rig rig, expected;
  std::vector<Sighting> sightings;
};

RealData load(const std::string& dir) {
  RealData d{loadTagMap(dir + "/map.yaml"), loadRig(dir + "/rig.yaml"), loadRig(dir + "/expected_rig.yaml"),
             readSightingsCsv(dir + "/sightings.csv")};
  return d;
}

CalibrationOptions honestOptions() {
  CalibrationOptions opt;
  opt.fixed_cameras = {"cam0"};
  opt.bootstrap_replicates = 30;
  return opt;
}

// (t - t_ref [m], Log(R R_ref^T) [rad]) of cam1.
Eigen::Matrix<double, 6, 1> offsetFrom(const Pose3& T, const Pose3& ref) {
  Eigen::Matrix<double, 6, 1> d;
  d.head<3>() = T.translation() - ref.translation();
  const Eigen::AngleAxisd aa(T.linear() * ref.linear().transpose());
  d.tail<3>() = aa.angle() * aa.axis();
  return d;
}

void print(const char* what, const Eigen::Matrix<double, 6, 1>& v) {
  std::printf("  %-34s %7.3f %7.3f %7.3f mm  %7.4f %7.4f %7.4f deg\n", what, v[0] * 1e3, v[1] * 1e3, v[2] * 1e3,
              v[3] / kDeg, v[4] / kDeg, v[5] / kDeg);
}

// EuRoC's factory calibration came from Kalibr on the full cam_april
// sequence; its own intrinsics are not exact either. The rig.yaml of the
// data set gives no intrinsics_sigma; this one is stated here: 0.25 px on
// the focal lengths and the centre, the distortion coefficients to 1e-3
// (k1, k2) and 1e-4 (p1, p2), the precision a Kalibr calibration of a
// 752x480 camera reports (its projection / distortion "+-" lines).
// TagSLAM's rig (1280x1024 equidistant, f ~ 400 px) the same in angle:
// 0.25 px on f and c, 1e-3 on k1..k4.
void giveIntrinsicsSigma(Rig* rig) {
  for (RigCamera& c : rig->cameras) {
    if (c.model.intrinsics().model == DistortionModel::kEquidistant)
      c.intrinsics_sigma = {0.25, 0.25, 0.25, 0.25, 1e-3, 1e-3, 1e-3, 1e-3};
    else
      c.intrinsics_sigma = {0.25, 0.25, 0.25, 0.25, 1e-3, 1e-3, 1e-4, 1e-4, 0.0};
  }
}

TEST(CalibrationUncertaintyRealData, EurocHonestSigmaCoversTheFactoryCalibration) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/euroc-stereo-grid";
  if (!isDir(dir)) GTEST_SKIP() << "real data not available: " << dir;
  RealData d = load(dir);
  giveIntrinsicsSigma(&d.rig);
  const CalibrationResult r = calibrateExtrinsics(d.map, d.rig, d.sightings, {}, honestOptions());
  ASSERT_TRUE(r.errors.empty()) << r.errors.front();
  const CameraCalibration& c = r.cameras[1];
  ASSERT_TRUE(c.has_stddev && c.has_bootstrap && c.has_intrinsics);
  EXPECT_EQ(r.bootstrap_replicates_used, 30);
  const Eigen::Matrix<double, 6, 1> diff =
      offsetFrom(c.T_base_camera, d.expected.cameras[d.expected.indexOf("cam1")].T_base_camera);
  std::printf("[ euroc-stereo-grid ] cam1 against the factory calibration:\n");
  print("difference", diff);
  print("honest sigma", c.stddev);
  print("formal sigma", c.formal_stddev);
  print("bootstrap sigma", c.bootstrap_stddev);
  print("intrinsics sigma", c.intrinsics_stddev);
  // The finding: the formal figure does not cover it (11 sigma) ...
  bool formal_covers = true;
  for (int i = 0; i < 6; ++i) formal_covers = formal_covers && std::abs(diff[i]) <= 3.0 * c.formal_stddev[i];
  EXPECT_FALSE(formal_covers);
  // ... the honest one does, on every DOF, and is no looser than it must
  // be: the largest ratio is not tiny.
  double max_ratio = 0.0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(diff[i]), 3.0 * c.stddev[i]) << "DOF " << i;
    max_ratio = std::max(max_ratio, std::abs(diff[i]) / c.stddev[i]);
  }
  EXPECT_GT(max_ratio, 0.3);
  // The README's uncertainty table (calibration_uncertainty.euroc_isigma.*):
  // the honest std and the distance to the factory calibration per DOF
  // (x, y, z in m; rx, ry, rz: the rotation vector's components in deg),
  // and the worst DOF in honest sigma.
  const char* dof[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i) {
    const double unit = i < 3 ? 1.0 : 1.0 / kDeg;
    const std::string what = std::string(dof[i]) + (i < 3 ? "_m" : "_deg");
    checkFigure("calibration_uncertainty.euroc_isigma.std_" + what, c.stddev[i] * unit, Band::kError);
    checkFigure("calibration_uncertainty.euroc_isigma.diff_" + what, std::abs(diff[i]) * unit, Band::kError);
  }
  checkFigure("calibration_uncertainty.euroc_isigma.worst_sigma", max_ratio, Band::kRatio);
  // The bootstrap alone already sees more than the formal covariance.
  EXPECT_GT(c.bootstrap_stddev.head<3>().norm(), 1.5 * c.formal_stddev.head<3>().norm());
}

// key: the README's row in doc/figures.yaml (calibration_uncertainty.<key>.split_half_sigma).
void checkSplitHalf(const std::string& name, bool with_intrinsics_sigma, const std::string& key) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/" + name;
  if (!isDir(dir)) GTEST_SKIP() << "real data not available: " << dir;
  RealData d = load(dir);
  if (with_intrinsics_sigma) giveIntrinsicsSigma(&d.rig);
  const SplitHalfCheck h = splitHalfCheck(d.map, d.rig, d.sightings, {}, honestOptions());
  ASSERT_TRUE(h.available) << h.message;
  ASSERT_EQ(h.cameras.size(), 1u);
  std::printf("[ %s ] split-half (%d / %d frames): max %.2f combined sigma\n", name.c_str(), h.frames_first,
              h.frames_second, h.cameras[0].max_ratio);
  print("second - first half", h.cameras[0].difference);
  print("combined sigma", h.cameras[0].sigma);
  EXPECT_TRUE(h.passed);
  EXPECT_TRUE(h.cameras[0].within);
  checkFigure("calibration_uncertainty." + key + ".split_half_sigma", h.cameras[0].max_ratio, Band::kRatio);
}

TEST(CalibrationUncertaintyRealData, EurocSplitHalfPasses) {
  checkSplitHalf("euroc-stereo-grid", true, "euroc_isigma");
}
TEST(CalibrationUncertaintyRealData, TagslamSplitHalfPasses) {
  checkSplitHalf("tagslam-stereo", true, "tagslam_isigma");
}

}  // namespace
}  // namespace visualloc
