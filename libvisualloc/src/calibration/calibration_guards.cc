// The guards of an extrinsic calibration against a solution that diverged
// (calibrator.h; CalibrationOptions: max_pixel_sigma_px, max_camera_move_*):
// each failed guard adds an error saying what went wrong and what to check.
#include <cmath>
#include <sstream>

#include "calibration/calibrator.h"

namespace visualloc::calib {

namespace {
// Residual RMS after vs before: the solution's frame poses favour the
// solution's extrinsics, so a correct solution is never worse than the
// initial rig through them; this much slack covers the pixel-vs-odometry
// trade of a start that is already right.
constexpr double kRmsSlackFactor = 1.1;
constexpr double kRmsSlackPx = 0.05;
constexpr double kDeg = 180.0 / M_PI;
}  // namespace

void Calibrator::checkSolution() {
  const std::string check_inputs =
      "check that rig.yaml's intrinsics and camera names are those of the cameras that produced the sightings, "
      "that map.yaml (tag poses, sizes) is this hall's, that odometry.csv and sightings.csv share one clock, and "
      "that the odometry is not far noisier than --odom-sigma-* say";
  std::ostringstream msg;
  msg.precision(3);
  if (result_.rms_after_px > kRmsSlackFactor * result_.rms_before_px + kRmsSlackPx) {
    msg << "the solution explains the sightings worse than the initial rig does (residual RMS " << result_.rms_before_px
        << " px with the initial rig -> " << result_.rms_after_px << " px): the solve diverged; " << check_inputs;
    result_.errors.push_back(msg.str());
    msg.str("");
  }
  if (result_.pixel_sigma_px > options_.max_pixel_sigma_px) {
    msg << "the corner noise estimated from the residuals is " << result_.pixel_sigma_px << " px, far above a "
        << "detector's (at most " << options_.max_pixel_sigma_px << " px): the model does not fit the data; "
        << check_inputs;
    result_.errors.push_back(msg.str());
    msg.str("");
  }
  for (const CameraCalibration& c : result_.cameras) {
    if (c.fixed) continue;
    if (c.dpos_m <= options_.max_camera_move_m && c.drot_rad <= options_.max_camera_move_rad) continue;
    msg << "camera " << c.name << " moved " << c.dpos_m << " m, " << c.drot_rad * kDeg
        << " deg from its initial extrinsics (bound " << options_.max_camera_move_m << " m, "
        << options_.max_camera_move_rad * kDeg << " deg): check its pose in rig.yaml (base_link x forward, y left, "
        << "z up; the optical frame z forward, x right, y down), or raise the bound (--max-move-m, --max-move-deg) "
        << "if the start is known to be that far off; " << check_inputs;
    result_.errors.push_back(msg.str());
    msg.str("");
  }
  // --refine-intrinsics: a focal length or centre that moved this far is a
  // diverged solve (or a rig.yaml of another camera), not a refinement.
  for (const IntrinsicsCalibration& ic : result_.intrinsics) {
    if (!ic.refined) continue;
    const double width = rig_.cameras[rig_.indexOf(ic.camera)].model.width();
    const double lim = options_.max_intrinsics_change;
    for (int i = 0; i < 4; ++i) {
      const double change = std::abs(ic.value[i] - ic.initial[i]);
      const bool focal = i < 2;
      if (focal ? change <= lim * std::abs(ic.initial[i]) : change <= lim * width) continue;
      msg << "camera " << ic.camera << ": " << ic.names[i] << " changed from " << ic.initial[i] << " to "
          << ic.value[i] << " px (bound " << lim * 100.0 << " % of " << (focal ? "the focal length" : "the width")
          << "): check rig.yaml's intrinsics (image size, model) against the camera's; " << check_inputs;
      result_.errors.push_back(msg.str());
      msg.str("");
    }
  }
}

}  // namespace visualloc::calib
