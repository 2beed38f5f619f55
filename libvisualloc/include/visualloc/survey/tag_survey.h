// Surveying the tag map from a drive: the 6-DoF pose T_map_tag of every tag
// seen, from logged sightings (+ odometry when the rig has it), with its
// covariance (Ceres). The pipeline: log -> survey -> map.
//
// The maths. Unknowns: one pose T_map_tag per tag and one robot pose
// T_map_base per frame (sightings with the same stamp); the extrinsics are
// held at the rig's. For corner k of tag j seen by camera c in frame f:
//   r = project_c(inv(T_base_camera_c) inv(T_map_base_f) T_map_tag_j corner_k) - observed_px
// (raw pixels, the calibration's RefinedTagCost), a robust loss on each
// sighting's 8 residuals, weighted by 1 / sigma_px^2 (corner noise estimated
// from the inliers' residuals). With odometry, consecutive frames are tied
// by the odometry increment corrected for scale / yaw drift / yaw scale and
// weighted by the propagated random-walk covariance (calibration's
// OdometryCost and odometry links), and base_link stays on the floor (the
// planar prior). A drive that loops closes its loops by itself: a tag seen
// again after a long aisle ties the late frames to the early ones, and the
// odometry's drift is spread along the loop by its covariance.
//
// Gauge (the map frame): anchors, tags whose surveyed poses are given, each
// a prior r = [(t - t0) / sigma_m, 2 vec(q0^-1 q) / sigma_rad]; with no
// anchor, the first robot pose is held at the identity (T_map_base(t0) = I)
// and the map is only relative (SurveyResult::relative).
//
// Start (no good guess needed): frames in stamp order, each carried by the
// odometry from the frame before (without odometry, or across a gap in it:
// from the tags already placed, both IPPE poses of each scored on all of
// them, refined under a Cauchy loss); a tag is placed from the first frame
// that sees it (its best IPPE pose through the frame's pose), again from a
// sighting 1.5 times as large when one comes, and from the candidate that
// best fits its first sightings while they disagree. With odometry the log
// is then solved in windows growing by 20 s (surveyor.h, kWindowS), each
// closing the loops its end makes on a solved past, the frames after it
// carried on by the odometry. Then the whole problem, relative to the first
// frame: outlier rounds set aside sightings whose RMS corner residual
// exceeds max(outlier_min_px, k * median) and readmit those that fit again;
// a tag left with fewer than min_frames inlier frames (a false decode, a
// tag seen once) is not placed and is listed with the reason; tags stuck in
// the wrong one of their two planar poses are placed again from the solved
// frames (each candidate refined, the clearly better fit kept). Last, the
// solution is fitted rigidly onto the anchors (their corners) and solved
// again with their priors.
//
// Survey update (an existing map given): tags in both are compared after
// the survey (rigidly aligned onto the existing map when there is no
// anchor); a tag whose position changed by more than moved_k * sigma (its
// survey sigma and existing_sigma_m combined) or whose orientation changed
// beyond moved_k * sigma_rad is moved. The problem is then solved again
// with the unmoved existing tags as anchors (sigma existing_sigma_*), so
// that moved and new tags land in the existing map's frame. The output
// keeps the unmoved tags at their existing poses (unless refine_existing),
// moved and new tags at their surveyed poses.
//
// Frames: T_a_b maps b into a; tag frame and corner order core/tag_geometry.h;
// covariances (x, y, z [m], rot_x, rot_y, rot_z [rad]) with the rotation a
// small rotation about the MAP axes applied on the left.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/camera/rig.h"
#include "visualloc/core/covariance.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

// A tag whose surveyed pose fixes the map frame.
struct SurveyAnchor {
  std::string family = "tag36h11";
  int id = 0;
  double size_m = 0.0;  // > 0
  Pose3 T_map_tag = Pose3::Identity();
  double sigma_m = 0.001;                      // prior std dev of the position
  double sigma_rad = 0.1 * 3.14159265358979 / 180.0;  // and of the orientation
};

// Reads an anchors file: a map.yaml (io/yaml_files.h, strict) whose tags may
// also carry `sigma_m` (> 0, metres) and `sigma_deg` (> 0, degrees); missing
// ones take the defaults given. Throws InputError naming the file, line and
// key on any error (an unknown key, a bad sigma, ...). Also returns the map
// (its default_size is used for tags sized nowhere else).
std::vector<SurveyAnchor> loadSurveyAnchors(const std::string& path, double default_sigma_m,
                                            double default_sigma_deg, TagMap* as_map = nullptr);
std::vector<SurveyAnchor> parseSurveyAnchors(const std::string& yaml_text, const std::string& source_name,
                                             double default_sigma_m, double default_sigma_deg,
                                             TagMap* as_map = nullptr);

struct SurveyOptions {
  // Tag sizes [m]: per tag "family:id" first, then the existing map's or the
  // anchors' entry for the tag, then default_tag_size_m (<= 0: a tag sized
  // nowhere is an error naming it).
  double default_tag_size_m = 0.0;
  std::map<std::string, double> tag_sizes_m;
  // Survey update: the existing map (may be empty = a fresh survey).
  TagMap existing;
  bool has_existing = false;
  bool refine_existing = false;           // write the surveyed pose of the unmoved tags too
  double existing_sigma_m = 0.005;        // how well the existing map is known
  double existing_sigma_rad = 0.5 * 3.14159265358979 / 180.0;
  double moved_k = 3.0;                   // moved: change beyond moved_k sigma
  // A tag is placed when its inlier sightings span at least this many frames.
  int min_frames = 2;
  // Frames grouping, robust loss, outliers, odometry noise, planar prior:
  // the calibration's options and their defaults (extrinsic_calibration.h).
  // fixed_cameras, refine_map and the extrinsic priors are not used.
  CalibrationOptions solver;
  // Revisits: a tag seen again after at least this long unseen and this far
  // driven (odometry; time alone without it) counts as a loop closure.
  double loop_min_gap_s = 20.0;
  double loop_min_driven_m = 10.0;
  bool compute_covariance = true;
};

struct SurveyedTag {
  std::string family;
  int id = 0;
  double size_m = 0.0;
  Pose3 T_map_tag = Pose3::Identity();  // what the output map holds
  Pose3 T_map_tag_surveyed = Pose3::Identity();
  bool has_covariance = false;
  Cov6 covariance = Cov6::Zero();
  double sigma_m = 0.0;    // sqrt(trace) of the position covariance (the RMS position error)
  double sigma_rad = 0.0;  // sqrt(trace) of the rotation covariance
  // Its other planar pose (mirrored about the line of sight) explains its
  // sightings about as well as the one written: the orientation is
  // ambiguous, and the covariance is widened to cover both (a warning says so).
  bool flip_ambiguous = false;
  int frames = 0;          // frames with an inlier sighting
  int sightings = 0;       // inlier sightings
  double rms_px = 0.0;     // RMS corner residual of those
  bool anchor = false;     // an anchor (given or, in an update, an unmoved existing tag)
  bool is_new = false;     // update: not in the existing map
  bool kept = false;       // update: unmoved, written at its existing pose
};

struct UnplacedTag {
  std::string family;
  int id = 0;
  int frames = 0;      // frames it was seen in
  std::string reason;  // "seen in 1 frame (need 2): drive past it again", ...
};

struct MovedTag {
  std::string family;
  int id = 0;
  double displacement_m = 0.0;  // |t_surveyed - t_existing|
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  // map frame
  double rotation_rad = 0.0;
  double threshold_m = 0.0;     // moved_k * combined sigma
};

struct SurveyCameraResiduals {
  std::string name;
  int sightings_used = 0;
  int sightings_rejected = 0;
  double rms_px = 0.0;
};

struct SurveyResult {
  TagMap map;                          // the map to write
  std::vector<SurveyedTag> tags;       // in the output map's order
  std::vector<UnplacedTag> unplaced;
  std::vector<MovedTag> moved;
  std::vector<std::string> anchors_unseen;  // anchors no sighting shows ("family:id")
  std::vector<SurveyCameraResiduals> cameras;
  std::vector<RejectedSighting> rejected;
  std::vector<StampedPose> frame_poses;  // T_map_base of every frame in the problem
  std::vector<std::string> warnings;
  bool relative = false;         // no anchor: the map frame is the first robot pose
  int anchors_used = 0;
  int loop_closures = 0;         // revisits (SurveyOptions::loop_min_*)
  int frames_total = 0, frames_used = 0;
  int sightings_total = 0, sightings_used = 0;
  int odometry_links = 0;
  double odometry_scale = 1.0, odometry_yaw_drift_rad_per_m = 0.0, odometry_yaw_scale = 1.0;
  bool planar_prior = false;
  double pixel_sigma_px = 0.0;
  double rms_px = 0.0;
  int iterations = 0;
  bool converged = false;
  double solve_time_s = 0.0;     // wall time of the whole survey
};

// Runs the survey. Sightings of cameras not in the rig, broken rows,
// duplicates and outliers are rejected and listed, never fatal. Throws
// InputError when it cannot be posed: a tag with no size, an anchor or tag
// size given twice differently, no frame with a usable sighting.
SurveyResult surveyTags(const Rig& rig, const std::vector<Sighting>& sightings,
                        const std::vector<StampedPose>& odometry, const std::vector<SurveyAnchor>& anchors,
                        const SurveyOptions& options);

// The markdown report (tags, sigma, unplaced tags and how to fix them, loop
// closures, residuals per camera, moved tags). `title` heads it.
std::string surveyReportMarkdown(const SurveyResult& result, const std::string& title);

}  // namespace visualloc
