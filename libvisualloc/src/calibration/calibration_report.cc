// The markdown report of an extrinsic calibration.
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

constexpr double kDeg = 180.0 / M_PI;

std::string poseCell(const Pose3& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Quaterniond q(T.linear());
  std::ostringstream s;
  s << "[" << fmt("%.5f", t.x()) << ", " << fmt("%.5f", t.y()) << ", " << fmt("%.5f", t.z()) << "] / ["
    << fmt("%.6f", q.x()) << ", " << fmt("%.6f", q.y()) << ", " << fmt("%.6f", q.z()) << ", " << fmt("%.6f", q.w())
    << "]";
  return s.str();
}

// --refine-intrinsics: coverage, then per value initial, refined, change and std.
std::string intrinsicsMarkdown(const CalibrationResult& r) {
  std::ostringstream md;
  md << "\n## Intrinsics (--refine-intrinsics)\n\n";
  for (const IntrinsicsCalibration& ic : r.intrinsics) {
    md << "### " << ic.camera << (ic.refined ? "" : ": REFUSED") << "\n\n";
    md << "Coverage (before solving): " << ic.sightings << " sightings; corners in "
       << fmt("%.0f", ic.cell_fraction * 100.0) << " % of the 8x6 image cells, out to "
       << fmt("%.0f", ic.radius_fraction * 100.0) << " % of the half-diagonal; tags " << fmt("%.2f", ic.depth_min_m)
       << " .. " << fmt("%.2f", ic.depth_max_m) << " m deep, up to " << fmt("%.1f", ic.max_view_angle_deg)
       << " deg off their normal.\n\n";
    if (!ic.refined) {
      md << ic.refused_reason << "\n\n";
      continue;
    }
    md << "| value | rig.yaml | refined | change | std (honest) | std (formal) | std (bootstrap) |\n"
          "|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < ic.names.size(); ++i) {
      const char* f = i < 4 ? "%.3f" : "%.6f";
      md << "| " << ic.names[i] << " | " << fmt(f, ic.initial[i]) << " | " << fmt(f, ic.value[i]) << " | "
         << fmt(f, ic.value[i] - ic.initial[i]) << " | ";
      if (ic.held[i]) {
        md << "held (not determined by the coverage) | | |\n";
        continue;
      }
      md << (ic.has_stddev ? fmt(f, ic.stddev[i]) : std::string("n/a")) << " | "
         << (ic.has_stddev ? fmt(f, ic.formal_stddev[i]) : std::string("")) << " | "
         << (ic.has_bootstrap ? fmt(f, ic.bootstrap_stddev[i]) : std::string("")) << " |\n";
    }
    md << "\nfx, fy, cx, cy in px; distortion unitless. Correlation of the focal length with the camera's position "
          "along its optical axis: fx "
       << fmt("%.3f", ic.fx_depth_correlation) << ", fy " << fmt("%.3f", ic.fy_depth_correlation) << ".\n\n";
  }
  return md.str();
}

}  // namespace

std::string calibrationReportMarkdown(const CalibrationResult& r, const std::string& title) {
  std::ostringstream md;
  md << "# " << title << "\n\n";
  md << "Residual RMS over the used sightings: **" << fmt("%.3f", r.rms_before_px) << " px** with the initial rig "
     << "(through the calibrated frame poses), **" << fmt("%.3f", r.rms_after_px) << " px** after calibration. "
     << "Corner noise estimated from the residuals: " << fmt("%.3f", r.pixel_sigma_px) << " px per coordinate.\n\n";

  md << "## Cameras\n\n";
  md << "| camera | status | RMS before [px] | RMS after [px] | change [mm] | change [deg] | sightings used | "
        "rejected |\n|---|---|---|---|---|---|---|---|\n";
  for (const CameraCalibration& c : r.cameras) {
    const char* status = c.fixed ? "fixed" : (c.observable ? "estimated" : "estimated, NOT fully observable");
    md << "| " << c.name << " | " << status << " | " << fmt("%.3f", c.rms_before_px) << " | "
       << fmt("%.3f", c.rms_after_px) << " | " << fmt("%.2f", c.dpos_m * 1000.0) << " | "
       << fmt("%.3f", c.drot_rad * kDeg) << " | " << c.sightings_used << " | " << c.sightings_rejected << " |\n";
  }
  md << "\nStandard deviations, translation in mm and rotation in deg about the base frame's axes. **honest**: "
        "per DOF the larger of the formal and the bootstrap variance, plus the intrinsics'; **formal**: the "
        "solver's covariance (ceres::Covariance at the optimum, every corner independent noise of the estimated "
        "corner noise: too small when detector errors are correlated within a frame); **bootstrap**: the spread "
        "over "
     << r.bootstrap_replicates_used << " frame-block bootstrap replicates; **intrinsics**: rig.yaml's "
     << "intrinsics_sigma propagated (" << r.intrinsics_perturbed << " parameters):\n\n";
  md << "| camera | figure | x | y | z | rot x | rot y | rot z |\n|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, const char* figure, const Eigen::Matrix<double, 6, 1>& sd) {
    md << "| " << name << " | " << figure << " |";
    for (int i = 0; i < 3; ++i) md << " " << fmt("%.3f", sd[i] * 1000.0) << " |";
    for (int i = 3; i < 6; ++i) md << " " << fmt("%.4f", sd[i] * kDeg) << " |";
    md << "\n";
  };
  for (const CameraCalibration& c : r.cameras) {
    if (c.fixed) {
      md << "| " << c.name << " | fixed | | | | | | |\n";
    } else if (!c.has_stddev) {
      md << "| " << c.name << " | n/a | | | | | | |\n";
    } else {
      row(c.name, "honest", c.stddev);
      row(c.name, "formal", c.formal_stddev);
      if (c.has_bootstrap) row(c.name, "bootstrap", c.bootstrap_stddev);
      if (c.has_intrinsics) row(c.name, "intrinsics", c.intrinsics_stddev);
    }
  }
  md << "\nRefined extrinsics T_base_camera (position [m] / orientation [x, y, z, w]):\n\n";
  md << "| camera | initial | refined |\n|---|---|---|\n";
  for (const CameraCalibration& c : r.cameras)
    md << "| " << c.name << " | " << poseCell(c.T_base_camera_initial) << " | " << poseCell(c.T_base_camera) << " |\n";

  if (!r.intrinsics.empty()) md << intrinsicsMarkdown(r);

  md << "\n## Data\n\n";
  md << "- frames: " << r.frames_total << " in the log, " << r.frames_used << " used, " << r.frames_dropped
     << " dropped (no usable sighting or no pose), " << r.frames_uninformative
     << " constrain nothing (e.g. one camera only without odometry)\n";
  md << "- sightings: " << r.sightings_total << " in the log, " << r.sightings_used << " used, "
     << r.sightings_rejected << " rejected, " << r.sightings_unused << " unused (in frames that constrain nothing)\n";
  md << "- odometry increments used: " << r.odometry_links << "; planar prior: " << (r.planar_prior ? "on" : "off")
     << "\n";
  if (r.odometry_links > 0) {
    const OdometryNoiseModel& n = r.odometry_noise;
    md << "- odometry noise " << (r.odometry_noise_estimated ? "estimated from the residuals" : "as given")
       << ": distance " << fmt("%.4f", n.distance_m_per_sqrt_m) << " m/sqrt(m) + " << fmt("%.4f", n.distance_m_per_sqrt_rad)
       << " m/sqrt(rad), heading " << fmt("%.5f", n.heading_rad_per_sqrt_rad) << " rad/sqrt(rad) + "
       << fmt("%.5f", n.heading_rad_per_sqrt_m) << " rad/sqrt(m); chi^2/dof with the noise as given "
       << fmt("%.2f", r.odometry_chi2_per_dof) << "\n";
  }
  if (!r.map_anchor.empty()) md << "- map refined; tag " << r.map_anchor << " held fixed (gauge)\n";
  md << "- solver: " << r.iterations << " iterations, " << (r.converged ? "converged" : "NOT converged") << ", "
     << fmt("%.2f", r.solve_time_s) << " s\n";

  if (!r.errors.empty()) {
    md << "\n## FAILED CHECKS: do not use this result\n\n";
    for (const std::string& e : r.errors) md << "- " << e << "\n";
  }
  md << "\n## Warnings\n\n";
  if (r.warnings.empty()) md << "None: every estimated degree of freedom is observable from these data.\n";
  for (const std::string& w : r.warnings) md << "- " << w << "\n";

  md << "\n## Rejected sightings\n\n";
  if (r.rejected.empty()) {
    md << "None.\n";
  } else {
    std::map<std::string, int> by_reason;
    for (const RejectedSighting& s : r.rejected) by_reason[s.reason.rfind("outlier", 0) == 0 ? "outlier" : s.reason]++;
    for (const auto& [reason, n] : by_reason) md << "- " << n << " x " << reason << "\n";
    md << "\n(row: the line of sightings.csv, whose header is line 1)\n\n";
    md << "| row | stamp_ns | camera | tag | reason |\n|---|---|---|---|---|\n";
    const std::size_t kMaxRows = 200;
    for (std::size_t i = 0; i < r.rejected.size() && i < kMaxRows; ++i) {
      const RejectedSighting& s = r.rejected[i];
      // row: 1-based data row of sightings.csv (the header is line 1).
      md << "| " << s.index + 2 << " | " << s.stamp_ns << " | " << s.camera << " | " << s.family << ":" << s.tag_id
         << " | " << s.reason << " |\n";
    }
    if (r.rejected.size() > kMaxRows) md << "\n(" << r.rejected.size() - kMaxRows << " more not listed)\n";
  }
  return md.str();
}

}  // namespace visualloc
