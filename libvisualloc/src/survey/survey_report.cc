// The markdown report of a survey (include/visualloc/survey/tag_survey.h).
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "visualloc/survey/tag_survey.h"

namespace visualloc {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

std::string surveyReportMarkdown(const SurveyResult& r, const std::string& title) {
  std::ostringstream md;
  md << "# " << title << "\n\n";
  md << "**" << r.tags.size() << " tags estimated**, " << r.unplaced.size() << " seen too little to place, "
     << r.moved.size() << " moved. Residual RMS " << fmt("%.3f", r.rms_px) << " px over " << r.sightings_used
     << " sightings; corner noise estimated from the residuals " << fmt("%.3f", r.pixel_sigma_px)
     << " px per coordinate.\n\n";
  if (r.relative)
    md << "**The map is only relative**: no anchor tag fixes it, so its frame is the robot's first pose "
          "(base_link at the first frame). Give `--anchor FILE` (a map.yaml with a few surveyed tags) to place "
          "it in the building's frame.\n\n";
  else
    md << "Map frame fixed by " << r.anchors_used << " anchor tag" << (r.anchors_used == 1 ? "" : "s")
       << (r.moved.empty() && r.tags.size() > static_cast<std::size_t>(r.anchors_used) ? "" : "") << ".\n\n";
  for (const std::string& a : r.anchors_unseen) md << "- anchor " << a << " was not placed (not seen enough)\n";
  if (!r.anchors_unseen.empty()) md << "\n";

  md << "## Moved tags\n\n";
  if (r.moved.empty()) {
    md << "None.\n\n";
  } else {
    md << "| tag | displacement [m] | dx, dy, dz [m] (map) | rotation [deg] | threshold [m] |\n|---|---|---|---|---|\n";
    for (const MovedTag& m : r.moved)
      md << "| " << m.family << ":" << m.id << " | " << fmt("%.3f", m.displacement_m) << " | "
         << fmt("%.3f", m.displacement.x()) << ", " << fmt("%.3f", m.displacement.y()) << ", "
         << fmt("%.3f", m.displacement.z()) << " | " << fmt("%.2f", m.rotation_rad * kDeg) << " | "
         << fmt("%.4f", m.threshold_m) << " |\n";
    md << "\nMoved tags are re-estimated; the output map holds their surveyed poses.\n\n";
  }

  md << "## Tags seen too little to place\n\n";
  if (r.unplaced.empty()) md << "None.\n";
  for (const UnplacedTag& u : r.unplaced) md << "- " << u.family << ":" << u.id << ": " << u.reason << "\n";

  md << "\n## Tags\n\n";
  md << "sigma: the standard deviation of the position error (sqrt of the covariance's trace) and of the "
        "orientation error, from the solver's covariance with the sightings weighted by the estimated corner "
        "noise; for a tag whose orientation is ambiguous (its other planar pose fits about as well), widened "
        "to cover both poses.\n\n";
  md << "| tag | status | position [m] | sigma [mm] | sigma [deg] | frames | sightings | RMS [px] |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const SurveyedTag& t : r.tags) {
    std::string status = t.kept ? "kept" : (t.is_new ? "new" : (t.anchor ? "anchor" : "surveyed"));
    if (t.flip_ambiguous) status += ", orientation ambiguous";
    const Eigen::Vector3d p = t.T_map_tag.translation();
    md << "| " << t.family << ":" << t.id << " | " << status << " | [" << fmt("%.4f", p.x()) << ", "
       << fmt("%.4f", p.y()) << ", " << fmt("%.4f", p.z()) << "] | "
       << (t.has_covariance ? fmt("%.2f", t.sigma_m * 1e3) : "n/a") << " | "
       << (t.has_covariance ? fmt("%.3f", t.sigma_rad * kDeg) : "n/a") << " | " << t.frames << " | "
       << t.sightings << " | " << fmt("%.3f", t.rms_px) << " |\n";
  }

  md << "\n## Residuals per camera\n\n| camera | sightings used | rejected | RMS [px] |\n|---|---|---|---|\n";
  for (const SurveyCameraResiduals& c : r.cameras)
    md << "| " << c.name << " | " << c.sightings_used << " | " << c.sightings_rejected << " | "
       << fmt("%.3f", c.rms_px) << " |\n";

  md << "\n## Data\n\n";
  md << "- frames: " << r.frames_total << " in the log, " << r.frames_used << " used\n";
  md << "- sightings: " << r.sightings_total << " in the log, " << r.sightings_used << " used, "
     << r.rejected.size() << " rejected\n";
  md << "- loop closures (a tag seen again after a long stretch without it): " << r.loop_closures << "\n";
  md << "- odometry increments used: " << r.odometry_links;
  if (r.odometry_links > 0)
    md << " (estimated scale " << fmt("%.4f", r.odometry_scale) << ", yaw drift "
       << fmt("%.5f", r.odometry_yaw_drift_rad_per_m) << " rad/m, yaw scale " << fmt("%.4f", r.odometry_yaw_scale)
       << ")";
  md << "; planar prior: " << (r.planar_prior ? "on" : "off") << "\n";
  md << "- solver: " << r.iterations << " Ceres iterations, " << (r.converged ? "converged" : "NOT converged")
     << ", " << fmt("%.2f", r.solve_time_s) << " s in all\n";

  md << "\n## Warnings\n\n";
  if (r.warnings.empty()) md << "None.\n";
  for (const std::string& w : r.warnings) md << "- " << w << "\n";

  md << "\n## Rejected sightings\n\n";
  if (r.rejected.empty()) {
    md << "None.\n";
  } else {
    std::map<std::string, int> by_reason;
    for (const RejectedSighting& s : r.rejected) by_reason[s.reason.rfind("outlier", 0) == 0 ? "outlier" : s.reason]++;
    for (const auto& [reason, n] : by_reason) md << "- " << n << " x " << reason << "\n";
  }
  return md.str();
}

}  // namespace visualloc
