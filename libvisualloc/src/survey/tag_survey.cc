// The survey: set-up, start, solves and outlier rounds (maths in
// include/visualloc/survey/tag_survey.h; placing single tags: survey_tag_placement.cc).
#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_set>

#include "calibration/frame_initialization.h"
#include "calibration/cost_functions.h"
#include "calibration/odometry_links.h"
#include "core/ceres_compat.h"
#include "survey/survey_costs.h"
#include "survey/survey_initialization.h"
#include "survey/surveyor.h"
#include "visualloc/core/error.h"
#include "visualloc/pose/tag_pose.h"
#include "visualloc/survey/map_comparison.h"

namespace visualloc::survey {

namespace {

// Area of the corner quadrilateral [px^2] (shoelace); NaN for non-finite corners.
double quadArea(const TagCornersPx& c) {
  double a = 0.0;
  for (int k = 0; k < 4; ++k) a += c[k].x() * c[(k + 1) % 4].y() - c[(k + 1) % 4].x() * c[k].y();
  return std::abs(0.5 * a);
}

constexpr double kWideLossCapPx = 50.0;  // scale of the first solve's loss at most

}  // namespace

void Surveyor::say(const std::string& message) const {
  if (!options_.solver.progress) return;
  CalibrationProgress p;
  p.stage = "survey";
  p.message = message;
  p.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  options_.solver.progress(p);
}

void Surveyor::reject(std::size_t sighting, const std::string& reason, double rms_px) {
  const Sighting& s = sightings_[sighting];
  result_.rejected.push_back({sighting, s.stamp_ns, s.camera, s.family, s.tag_id, reason, rms_px});
}

// Every tag some sighting of a rig camera shows, in order of first sighting,
// with its size (SurveyOptions::tag_sizes_m, the existing map, the anchors,
// the default).
void Surveyor::buildWorkMap() {
  std::set<std::string> anchor_keys;
  for (const SurveyAnchor& a : anchors_)
    if (!anchor_keys.insert(tagKey(a.family, a.id)).second)
      throw InputError("", 0, "anchor", "anchor " + tagKey(a.family, a.id) + " is given twice");
  for (const Sighting& s : sightings_) {
    if (rig_.indexOf(s.camera) < 0 || work_.find(s.family, s.tag_id) != nullptr) continue;
    const std::string key = tagKey(s.family, s.tag_id);
    MapTag t;
    t.family = s.family;
    t.id = s.tag_id;
    const auto over = options_.tag_sizes_m.find(key);
    const MapTag* existing = options_.has_existing ? options_.existing.find(s.family, s.tag_id) : nullptr;
    const auto anchor = std::find_if(anchors_.begin(), anchors_.end(),
                                     [&](const SurveyAnchor& a) { return a.family == s.family && a.id == s.tag_id; });
    if (over != options_.tag_sizes_m.end()) t.size_m = over->second;
    else if (existing) t.size_m = existing->size_m;
    else if (anchor != anchors_.end()) t.size_m = anchor->size_m;
    else t.size_m = options_.default_tag_size_m;
    if (!(t.size_m > 0.0) || !std::isfinite(t.size_m))
      throw InputError("", 0, "tag-size",
                       "tag " + key + " is seen but has no size: give --tag-size M (all tags) or --tag-size-of " +
                           key + "=M");
    work_.add(t);
    anchor_of_tag_.push_back(anchor != anchors_.end() ? static_cast<int>(anchor - anchors_.begin()) : -1);
  }
}

void Surveyor::resolveSightings() {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < sightings_.size(); ++i) {
    const Sighting& s = sightings_[i];
    const int c = rig_.indexOf(s.camera);
    if (c < 0) {
      reject(i, "camera '" + s.camera + "' is not in the rig");
      continue;
    }
    const double area = quadArea(s.corners_px);
    if (!std::isfinite(area)) {
      reject(i, "non-finite corner coordinates");
      continue;
    }
    if (area < 1.0) {
      reject(i, "degenerate corners (area below 1 px^2)");
      continue;
    }
    const CameraModel& model = rig_.cameras[c].model;
    constexpr double kMarginPx = 2.0;
    bool outside = false;
    for (const Eigen::Vector2d& p : s.corners_px)
      outside = outside || p.x() < -kMarginPx || p.y() < -kMarginPx || p.x() > model.width() - 1 + kMarginPx ||
                p.y() > model.height() - 1 + kMarginPx;
    if (outside) {
      reject(i, "corners outside the image");
      continue;
    }
    if (!seen.insert(std::to_string(s.stamp_ns) + "|" + s.camera + "|" + tagKey(s.family, s.tag_id)).second) {
      reject(i, "duplicate of an earlier row (same stamp, camera and tag)");
      continue;
    }
    calib::Observation o;
    o.sighting = i;
    o.camera = c;
    o.tag = static_cast<int>(work_.find(s.family, s.tag_id) - work_.tags().data());
    o.corners_px = s.corners_px;
    obs_.push_back(o);
  }
}

// With odometry, one robot pose per keyframe instead of one per camera
// frame: a frame within kKeyframeS after its key (the other cameras of an
// unsynchronized rig, 30 ms later) is the key's pose carried by the raw
// odometry between the two stamps, held. What that ignores: the odometry's
// error over those few cm (its scale error: 0.05 m/s of 1 m/s at 1 % = 0.5
// mm; its random walk: ~2 mm at 0.01 m/sqrt(m)), zero-mean per frame and
// averaged over the many sightings of each tag, but not nothing: used for
// the start (the windows, the relative solves and outlier rounds: about a
// third fewer frames, links and planar priors on the 6-lap drive), not
// for the final solves, which carry every frame.
void Surveyor::buildKeyframes() {
  key_of_.clear();
  key_offset_.clear();
  if (odometry_.empty()) return;
  const TimeNs gap = secondsToNs(options_.solver.max_odometry_gap_s), span = secondsToNs(kKeyframeS);
  key_of_.resize(state_.frames.size());
  key_offset_.assign(state_.frames.size(), Pose3::Identity());
  int key = -1;
  std::optional<Pose3> odo_key;
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    const auto odo = calib::interpolateOdometry(odometry_, state_.frames[f].stamp_ns, gap);
    if (key >= 0 && odo && odo_key && state_.frames[f].stamp_ns - state_.frames[key].stamp_ns <= span) {
      key_of_[f] = key;
      key_offset_[f] = odo_key->inverse() * *odo;
      continue;
    }
    key = static_cast<int>(f);
    key_of_[f] = key;
    odo_key = odo;
  }
}

std::vector<int> Surveyor::active() const {
  std::vector<int> a;
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi] && !pending_[oi] && !outlier_[oi] && !tag_dropped_[obs_[oi].tag] &&
        state_.frames[obs_[oi].frame].stamp_ns <= stamp_limit_)
      a.push_back(static_cast<int>(oi));
  return a;
}

// Odometry links between consecutive frames of the active set.
std::vector<calib::OdometryLink> Surveyor::linksFor(const std::vector<int>& active) const {
  if (odometry_.empty()) return {};
  std::vector<bool> used(state_.frames.size(), false);
  for (int oi : active) used[keyed_ ? key_of_[obs_[oi].frame] : obs_[oi].frame] = true;
  std::vector<int> index;
  std::vector<calib::Frame> live;
  for (std::size_t f = 0; f < used.size(); ++f) {
    if (!used[f]) continue;
    index.push_back(static_cast<int>(f));
    live.emplace_back();
    live.back().stamp_ns = state_.frames[f].stamp_ns;
  }
  std::vector<calib::OdometryLink> links = calib::buildOdometryLinks(live, odometry_, options_.solver);
  for (calib::OdometryLink& l : links) {
    l.frame_i = index[l.frame_i];
    l.frame_j = index[l.frame_j];
  }
  return links;
}

std::unique_ptr<SurveyProblem> Surveyor::solve(const std::string& stage, double tolerance, double loss_scale_px,
                                               const std::vector<AnchorPrior>& anchors, TimeNs hold_before_ns) {
  // A sighting whose tag lands behind its camera at the start of this
  // solve (with keyframes: at its key's pose carried by the odometry, as
  // the problem has it) cannot be evaluated, and Ceres fails a solve whose
  // start cannot be: it waits as an outlier (readmitted by the outlier
  // rounds once it fits). Random world 1's 4-lap survey drive.
  for (int oi : active()) {
    const int f = obs_[oi].frame;
    const Pose3 T_map_base = keyed_ ? Pose3(calib::fromFramePose(state_.frames[key_of_[f]].pose) * key_offset_[f])
                                    : calib::fromFramePose(state_.frames[f].pose);
    if (!std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi], T_map_base))) outlier_[oi] = true;
  }
  const std::vector<int> a = active();
  if (a.empty()) throw InputError("", 0, "", "no usable sighting left to survey");
  StageConfig config;
  config.anchors = anchors;
  config.gauge_frame = obs_[a.front()].frame;  // the first frame in the problem (stamp order)
  for (int oi : a) config.gauge_frame = std::min(config.gauge_frame, obs_[oi].frame);
  if (keyed_) {
    config.gauge_frame = key_of_[config.gauge_frame];
    config.key_of = &key_of_;
    config.key_offset = &key_offset_;
  }
  gauge_frame_ = config.gauge_frame;
  config.links = linksFor(a);
  std::vector<int> in_problem = a;
  if (hold_before_ns > std::numeric_limits<TimeNs>::min()) {
    // A window: the frames before hold_before_ns are held, so only the
    // sightings of the tags the free frames see matter.
    std::vector<bool> tag_free(work_.size(), false);
    for (int oi : a)
      if (state_.frames[obs_[oi].frame].stamp_ns >= hold_before_ns) tag_free[obs_[oi].tag] = true;
    in_problem.clear();
    for (int oi : a)
      if (tag_free[obs_[oi].tag]) in_problem.push_back(oi);
  }
  config.planar = planar_;
  config.pixel_sigma_px = pixel_sigma_px_;
  config.loss_scale_px = loss_scale_px;
  config.function_tolerance = tolerance;
  config.stage = stage;
  config.hold_before_ns = hold_before_ns;
  if (hold_before_ns > std::numeric_limits<TimeNs>::min())
    config.max_iterations = std::min(options_.solver.max_iterations, kWindowMaxIterations);
  else
    config.max_iterations = options_.solver.max_iterations;
  config.start = start_;
  // The median RMS before and after, for the progress line only: not
  // computed (every sighting of the problem projected) when nobody listens.
  const bool listening = static_cast<bool>(options_.solver.progress);
  auto median_rms = [&]() {
    std::vector<double> r;
    for (int oi : in_problem) r.push_back(calib::observationRms(rig_, work_, state_, obs_[oi]));
    return median(r);
  };
  const double rms_before = listening ? median_rms() : 0.0;
  StageReport report;
  auto problem = solveSurveyStage(rig_, work_, options_, obs_, in_problem, config, &state_, &report);
  result_.iterations += report.iterations;
  if (listening) {
    say(stage + ": " + std::to_string(in_problem.size()) + " sightings in the problem, " +
        std::to_string(report.iterations) + " iterations, median RMS " + std::to_string(rms_before).substr(0, 6) +
        " -> " + std::to_string(median_rms()).substr(0, 6) + " px");
  }
  result_.converged = report.converged;
  result_.odometry_links = static_cast<int>(config.links.size());
  return problem;
}


// One outlier round at the current solution (the calibration's rule): above
// max(outlier_min_px, outlier_k * median inlier RMS), and at least half as
// bad as the worst inlier of its frame (one wrong tag drags its frame's pose
// and, with it, the frame's good tags); earlier outliers that fit again are
// readmitted. Returns whether the set changed.
bool Surveyor::updateOutliers() {
  std::vector<double> inlier;
  std::vector<double> worst(state_.frames.size(), 0.0);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!alive_[oi]) continue;
    rms_[oi] = calib::observationRms(rig_, work_, state_, obs_[oi]);
    if (outlier_[oi] || tag_dropped_[obs_[oi].tag]) continue;
    inlier.push_back(rms_[oi]);
    worst[obs_[oi].frame] = std::max(worst[obs_[oi].frame], rms_[oi]);
  }
  if (inlier.empty()) return false;
  const CalibrationOptions& o = options_.solver;
  outlier_threshold_px_ = std::max(o.outlier_min_px, o.outlier_k * median(inlier));
  int added = 0, readmitted = 0;
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!alive_[oi]) continue;
    const double r = rms_[oi];
    if (outlier_[oi] && r <= outlier_threshold_px_) {
      outlier_[oi] = false;
      ++readmitted;
    } else if (!outlier_[oi] && r > outlier_threshold_px_ &&
               (tag_dropped_[obs_[oi].tag] || r >= 0.5 * worst[obs_[oi].frame])) {
      outlier_[oi] = true;
      ++added;
    }
  }
  const std::vector<bool> before = tag_dropped_;
  dropThinTags();
  const bool tags_changed = before != tag_dropped_;
  if (added + readmitted > 0 || tags_changed)
    say(std::to_string(added) + " sightings set aside as outliers, " + std::to_string(readmitted) +
        " readmitted (threshold " + std::to_string(outlier_threshold_px_).substr(0, 5) + " px)");
  last_outliers_.sightings_changed = added + readmitted;
  last_outliers_.tags_changed = tags_changed;
  return added + readmitted > 0 || tags_changed;
}

// Corner noise [px per coordinate]: sqrt(sum |e|^2 / (2 corners - n)), n the
// parameters the pixels absorb (6 per tag, 6 per frame, 3 per frame the
// odometry ties).
double Surveyor::estimatePixelSigma(const std::vector<int>& a) const {
  double sum = 0.0;
  std::set<int> tags, frames;
  for (int oi : a) {
    sum += 4.0 * std::pow(calib::observationRms(rig_, work_, state_, obs_[oi]), 2);
    tags.insert(obs_[oi].tag);
    frames.insert(keyed_ ? key_of_[obs_[oi].frame] : obs_[oi].frame);
  }
  const double per_frame = odometry_.empty() ? 6.0 : 3.0;
  const double dof = std::max(8.0 * a.size() - 6.0 * tags.size() - per_frame * frames.size(), 1.0 * a.size());
  return std::max(std::sqrt(sum / dof), kMinPixelSigmaPx);
}

SurveyResult Surveyor::run() {
  const CalibrationOptions& o = options_.solver;
  if (!(o.loss_scale_px > 0) || !(o.outlier_min_px > 0) || !(o.outlier_k > 0) || o.max_iterations < 1 ||
      options_.min_frames < 1 || !(options_.moved_k > 0) || !(options_.existing_sigma_m > 0) ||
      !(options_.existing_sigma_rad > 0))
    throw InputError("", 0, "options", "survey options out of range (scales, thresholds and sigmas must be > 0)");
  result_.sightings_total = static_cast<int>(sightings_.size());
  buildWorkMap();
  resolveSightings();
  state_.frames = calib::groupIntoFrames(sightings_, &obs_, o.frame_tolerance_ns);
  result_.frames_total = static_cast<int>(state_.frames.size());
  if (state_.frames.empty()) throw InputError("", 0, "", "no usable sighting: nothing to survey");
  for (const RigCamera& c : rig_.cameras) state_.cameras.push_back(calib::toQuatPose(c.T_base_camera));
  state_.tags.assign(work_.size(), calib::QuatPose());
  planar_ = o.planar_prior == PlanarPrior::kOn || (o.planar_prior == PlanarPrior::kAuto && !odometry_.empty());
  result_.planar_prior = planar_;
  {
    std::ostringstream msg;
    msg << sightings_.size() << " sightings of " << work_.size() << " tags in " << state_.frames.size() << " frames, "
        << result_.rejected.size() << " unusable rows" << (odometry_.empty() ? "; no odometry" : "; with odometry")
        << (planar_ ? ", planar prior" : "") << "; " << anchors_.size() << " anchors";
    say(msg.str());
  }

  // The start, in the first frame's local frame.
  std::vector<bool> row_ok(obs_.size(), true);
  // With odometry, a tag is re-placed from a closer view only within the
  // first window's span of its first sighting: the windows (step 0) start
  // from at most kWindowS of odometry drift, and seedTail places the later
  // tags from views in the window that first holds them. Without odometry
  // every frame is posed from the placed tags in view, not dead-reckoned.
  const TimeNs replace_within =
      odometry_.empty() ? std::numeric_limits<TimeNs>::max() : secondsToNs(kWindowS);
  const InitResult init = initialiseSurvey(rig_, work_, obs_, row_ok, odometry_, secondsToNs(o.max_odometry_gap_s),
                                           replace_within, planar_, o.planar_z_m, &state_);
  alive_.assign(obs_.size(), true);
  pending_.assign(obs_.size(), false);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!init.frame_posed[obs_[oi].frame]) {
      alive_[oi] = false;
      reject(obs_[oi].sighting, "frame not posed: no placed tag in view and no odometry to carry it");
    } else if (!init.tag_placed[obs_[oi].tag]) {
      alive_[oi] = false;
      reject(obs_[oi].sighting, "tag could not be placed (no pose from its corners)");
    } else if (!std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi]))) {
      // The problem cannot hold a corner behind its camera. With odometry
      // the windows start the frames again from the solved past: the
      // sighting waits for them (seedTail); without, it is set aside.
      if (odometry_.empty()) {
        alive_[oi] = false;
        reject(obs_[oi].sighting, "behind the camera at the start");
      } else {
        pending_[oi] = true;
      }
    }
  }
  say("start: " + std::to_string(std::count(init.frame_posed.begin(), init.frame_posed.end(), true)) +
      " frames posed, " + std::to_string(std::count(init.tag_placed.begin(), init.tag_placed.end(), true)) +
      " tags placed (" + std::to_string(init.replaced) + " re-placed from a better candidate)");
  buildKeyframes();
  keyed_ = !key_of_.empty();
  outlier_.assign(obs_.size(), false);
  rms_.assign(obs_.size(), 0.0);
  tag_dropped_.assign(work_.size(), false);
  dropThinTags();

  // 0. With odometry, the log in growing windows: each solve closes the
  // loops its window's end makes with what came before, starting from the
  // solved past and at most kWindowS of odometry drift, instead of the
  // drift of the whole drive.
  if (!odometry_.empty()) {
    const TimeNs first = state_.frames.front().stamp_ns, last = state_.frames.back().stamp_ns;
    int windows = 0;
    for (TimeNs end = first + secondsToNs(kWindowS); end < last; end += secondsToNs(kWindowS)) {
      stamp_limit_ = end;
      if (active().empty()) continue;
      solve("window", kCoarseTolerance, kWindowLossPx, {}, end - secondsToNs(kWindowHeldS));
      const int repaired = repairWindowTags();
      if (repaired > 0) {
        say(std::to_string(repaired) + " tags of the window placed again from its solved frames");
        solve("window (tags placed again)", kCoarseTolerance, kWindowLossPx, {}, end - secondsToNs(kWindowHeldS));
      }
      seedTail(end);
      ++windows;
    }
    stamp_limit_ = std::numeric_limits<TimeNs>::max();
    say(std::to_string(windows) + " growing windows solved");
    for (std::size_t oi = 0; oi < obs_.size(); ++oi)  // still behind, or in a gap no window reached
      if (alive_[oi] && (pending_[oi] || !std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi])))) {
        alive_[oi] = false;
        reject(obs_[oi].sighting, "behind the camera at the start");
      }
    pending_.assign(obs_.size(), false);
  }
  // 1. Relative to the first frame (held): a wide loss first, then the
  // outlier rounds, reweighted by the corner noise the inliers show.
  std::vector<double> initial;
  for (int oi : active()) initial.push_back(calib::observationRms(rig_, work_, state_, obs_[oi]));
  // The start is off by up to the drift of a lap where a loop closes: a
  // sighting there is far out in the loss's linear part, where it pulls
  // weakly; the first solve lets the 90 % of the sightings pull fully.
  std::nth_element(initial.begin(), initial.begin() + initial.size() * 9 / 10, initial.end());
  const double wide = std::min(std::max(o.loss_scale_px, initial.empty() ? 0.0 : initial[initial.size() * 9 / 10]),
                               kWideLossCapPx);
  std::unique_ptr<SurveyProblem> problem;
  if (wide > 2.0 * o.loss_scale_px && o.loss != RobustLoss::kNone)
    problem = solve("solve (wide loss)", kCoarseTolerance, wide, {});
  problem = solve("solve", kCoarseTolerance, o.loss_scale_px, {});
  for (int round = 0; round < o.outlier_rounds && updateOutliers(); ++round) {
    // After the first round, one that changed a handful of sightings (of a
    // clean 6-lap drive: 8, 4, 3 of 10,418, each a full solve) is left to the
    // solves that follow (tags placed again, anchored, final).
    if (round > 0 && !last_outliers_.tags_changed &&
        last_outliers_.sightings_changed < kOutlierRoundMinShare * static_cast<double>(active().size()))
      break;
    pixel_sigma_px_ = estimatePixelSigma(active());
    problem = solve("re-solve", kCoarseTolerance, o.loss_scale_px, {});
  }
  pixel_sigma_px_ = estimatePixelSigma(active());
  say("corner noise estimated from the residuals: " + std::to_string(pixel_sigma_px_).substr(0, 5) + " px");
  // Tags stuck in the wrong one of their two planar poses: placed again
  // from the solved frames, and the problem solved again.
  for (int round = 0; round < 2; ++round) {
    const int repaired = repairTags();
    say(std::to_string(repaired) + " tags placed again from the solved frames (planar ambiguity)");
    if (repaired == 0) break;
    // A tag placed again may put some of its sightings behind their camera
    // (or off its model's domain), where the cost cannot be evaluated and
    // Ceres would fail the solve: those wait as outliers (readmitted by
    // the outlier rounds once they fit; random world 3's survey drive).
    int unprojectable = 0;
    for (int oi : active())
      if (!std::isfinite(calib::observationRms(rig_, work_, state_, obs_[oi]))) {
        outlier_[oi] = true;
        ++unprojectable;
      }
    if (unprojectable > 0) {
      dropThinTags();
      say(std::to_string(unprojectable) + " sightings behind the camera after the tags were placed again: set aside as outliers");
    }
    problem = solve("re-solve (tags placed again)", kCoarseTolerance, o.loss_scale_px, {});
    if (updateOutliers()) {
      pixel_sigma_px_ = estimatePixelSigma(active());
      problem = solve("re-solve", kCoarseTolerance, o.loss_scale_px, {});
    }
  }

  // The final solves carry every frame's own pose (keyframes would keep the
  // odometry's error between a key and its frames: 16.3 instead of 16.0 mm
  // on the 6-lap drive of `visualloc bench survey`).
  keyed_ = false;
  // 2. Onto the anchors (a rigid fit of their corners, then their priors),
  // else, in an update, onto the existing map; else the map stays relative.
  const std::vector<AnchorPrior> given = givenAnchorPriors();
  result_.anchors_used = static_cast<int>(given.size());
  if (!given.empty()) {
    std::vector<Eigen::Vector3d> a, b;
    for (const AnchorPrior& p : given)
      for (const Eigen::Vector3d& c : tagCornersInTag(work_.tags()[p.tag].size_m)) {
        a.push_back(p.T_map_tag * c);
        b.push_back(calib::fromQuatPose(state_.tags[p.tag]) * c);
      }
    applyTransform(fitRigidTransform(a, b));
    pixel_sigma_px_ = estimatePixelSigma(active());
    problem = solve("anchored", kFineTolerance, o.loss_scale_px, given);
    if (updateOutliers()) {
      pixel_sigma_px_ = estimatePixelSigma(active());
      problem = solve("anchored re-solve", kFineTolerance, o.loss_scale_px, given);
    }
  } else {
    if (options_.has_existing) applyTransform(robustFitOntoExisting(0.02));
    pixel_sigma_px_ = estimatePixelSigma(active());
    problem = solve("final", kFineTolerance, o.loss_scale_px, given);
  }
  result_.relative = given.empty() && !options_.has_existing;
  final_anchors_ = given;
  if (options_.has_existing) {
    computeCovariances(problem.get());
    detectMoved();
    // Again with the unmoved existing tags as anchors: moved and new tags
    // land in the existing map's frame.
    std::vector<AnchorPrior> anchors = given;
    for (std::size_t t = 0; t < work_.size(); ++t) {
      const MapTag* e = options_.existing.find(work_.tags()[t].family, work_.tags()[t].id);
      if (!e || moved_[t] || anchor_of_tag_[t] >= 0 || tag_dropped_[t]) continue;
      anchors.push_back({static_cast<int>(t), e->T_map_tag, options_.existing_sigma_m, options_.existing_sigma_rad});
    }
    if (anchors.size() > given.size()) {
      problem = solve("update", kFineTolerance, o.loss_scale_px, anchors);
      final_anchors_ = anchors;
      result_.relative = false;
    }
  }
  if (options_.compute_covariance) {
    computeCovariances(problem.get());
    widenAmbiguousFlips();
  }
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) {
    if (!alive_[oi]) continue;
    rms_[oi] = calib::observationRms(rig_, work_, state_, obs_[oi]);
    if (outlier_[oi]) {
      std::ostringstream why;
      why.precision(3);
      why << "outlier: RMS " << rms_[oi] << " px > " << outlier_threshold_px_ << " px";
      reject(obs_[oi].sighting, why.str(), rms_[oi]);
    } else if (tag_dropped_[obs_[oi].tag]) {
      reject(obs_[oi].sighting, "tag seen in too few frames to place");
    }
  }
  fillResult();
  return result_;
}

}  // namespace visualloc::survey

namespace visualloc {

SurveyResult surveyTags(const Rig& rig, const std::vector<Sighting>& sightings,
                        const std::vector<StampedPose>& odometry, const std::vector<SurveyAnchor>& anchors,
                        const SurveyOptions& options) {
  survey::Surveyor surveyor(rig, sightings, odometry, anchors, options);
  return surveyor.run();
}

}  // namespace visualloc
