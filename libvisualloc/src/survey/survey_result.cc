// The survey: alignment, covariance, moved tags and the figures of the
// result (surveyor.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "calibration/frame_initialization.h"
#include "survey/surveyor.h"
#include "visualloc/survey/map_comparison.h"

namespace visualloc::survey {

namespace {

constexpr double kMovedFitFactor = 2.0;    // moved: the existing pose fits its sightings this much worse
constexpr double kMovedFitMarginPx = 1.0;  // plus this
constexpr double kDivergedPixelSigmaPx = 3.0;  // corner noise [px] above which the solve is said to have failed

}  // namespace

// Moves the whole solution (frames, tags): X -> T_new_old X.
void Surveyor::applyTransform(const Pose3& T) {
  for (calib::Frame& f : state_.frames) f.pose = calib::toFramePose(T * calib::fromFramePose(f.pose));
  for (calib::QuatPose& q : state_.tags) q = calib::toQuatPose(T * calib::fromQuatPose(q));
}

std::vector<AnchorPrior> Surveyor::givenAnchorPriors() const {
  std::vector<AnchorPrior> out;
  for (std::size_t t = 0; t < work_.size(); ++t) {
    const int a = anchor_of_tag_[t];
    if (a < 0 || tag_dropped_[t]) continue;
    out.push_back({static_cast<int>(t), anchors_[a].T_map_tag, anchors_[a].sigma_m, anchors_[a].sigma_rad});
  }
  return out;
}

// T_existing_survey from the corners of the tags both hold, trimmed: tags
// whose position misfits by more than max(min_gate_m, 3 * median misfit)
// (moved ones) are left out and the fit repeated.
Pose3 Surveyor::robustFitOntoExisting(double min_gate_m) const {
  std::vector<int> common;
  for (std::size_t t = 0; t < work_.size(); ++t)
    if (!tag_dropped_[t] && options_.existing.find(work_.tags()[t].family, work_.tags()[t].id)) common.push_back(t);
  std::vector<bool> keep(common.size(), true);
  Pose3 T = Pose3::Identity();
  for (int iteration = 0; iteration < 4; ++iteration) {
    std::vector<Eigen::Vector3d> a, b;
    for (std::size_t k = 0; k < common.size(); ++k) {
      if (!keep[k]) continue;
      const MapTag& w = work_.tags()[common[k]];
      const MapTag* e = options_.existing.find(w.family, w.id);
      for (const Eigen::Vector3d& c : tagCornersInTag(w.size_m)) {
        a.push_back(e->T_map_tag * c);
        b.push_back(calib::fromQuatPose(state_.tags[common[k]]) * c);
      }
    }
    T = fitRigidTransform(a, b);
    std::vector<double> misfit(common.size());
    for (std::size_t k = 0; k < common.size(); ++k) {
      const MapTag& w = work_.tags()[common[k]];
      misfit[k] = (options_.existing.find(w.family, w.id)->T_map_tag.translation() -
                   T * calib::fromQuatPose(state_.tags[common[k]]).translation())
                      .norm();
    }
    const double gate = std::max(min_gate_m, 3.0 * median(misfit));
    for (std::size_t k = 0; k < common.size(); ++k) keep[k] = misfit[k] <= gate;
  }
  return T;
}

void Surveyor::computeCovariances(SurveyProblem* problem) {
  std::vector<int> tags;
  for (std::size_t t = 0; t < work_.size(); ++t)
    if (problem->problem().HasParameterBlock(state_.tags[t].q) && !tag_dropped_[t]) tags.push_back(t);
  tag_cov_.assign(work_.size(), Cov6::Zero());
  tag_has_cov_.assign(work_.size(), false);
  std::vector<Cov6> cov;
  if (!tagCovariances(problem, &state_, tags, options_.solver.num_threads, &cov)) {
    result_.warnings.push_back("the covariance of the tag poses could not be computed (rank-deficient problem)");
    return;
  }
  say("covariance of " + std::to_string(tags.size()) + " tags");
  for (std::size_t k = 0; k < tags.size(); ++k) {
    tag_cov_[tags[k]] = cov[k];
    tag_has_cov_[tags[k]] = true;
  }
}

// Tags in the existing map whose surveyed pose (aligned onto it when no
// anchor fixes the frame) changed beyond moved_k sigma.
void Surveyor::detectMoved() {
  moved_.assign(work_.size(), false);
  const Pose3 T = final_anchors_.empty() ? robustFitOntoExisting(0.02) : Pose3::Identity();
  const Pose3 T_inv = T.inverse();
  std::vector<std::vector<int>> by_tag(work_.size());
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi] && !tag_dropped_[obs_[oi].tag]) by_tag[obs_[oi].tag].push_back(static_cast<int>(oi));
  // Median RMS of a tag's sightings with the tag at T_survey_tag.
  auto fit = [&](std::size_t t, const Pose3& T_survey_tag) {
    const calib::QuatPose saved = state_.tags[t];
    state_.tags[t] = calib::toQuatPose(T_survey_tag);
    std::vector<double> r;
    for (int oi : by_tag[t]) r.push_back(std::min(calib::observationRms(rig_, work_, state_, obs_[oi]), 1e3));
    state_.tags[t] = saved;
    return median(r);
  };
  // How well the two maps agree where nothing moved: the RMS misfit of the
  // common tags after the alignment (trimmed of the worst 10 %), a noise
  // term of the test beside the tag's own sigma and the existing map's.
  std::vector<double> dp, dr;
  for (std::size_t t = 0; t < work_.size(); ++t) {
    const MapTag* e = options_.existing.find(work_.tags()[t].family, work_.tags()[t].id);
    if (!e || tag_dropped_[t]) continue;
    const Pose3 surveyed = T * calib::fromQuatPose(state_.tags[t]);
    dp.push_back((surveyed.translation() - e->T_map_tag.translation()).norm());
    dr.push_back(rotationAngleBetween(e->T_map_tag.linear(), surveyed.linear()));
  }
  auto trimmedRms = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    v.resize(std::max<std::size_t>(1, v.size() * 9 / 10));
    double s = 0.0;
    for (double x : v) s += x * x;
    return std::sqrt(s / v.size());
  };
  const double scatter_m = trimmedRms(dp), scatter_rad = trimmedRms(dr);
  for (std::size_t t = 0; t < work_.size(); ++t) {
    const MapTag& w = work_.tags()[t];
    const MapTag* e = options_.existing.find(w.family, w.id);
    if (!e || tag_dropped_[t]) continue;
    const Pose3 surveyed = T * calib::fromQuatPose(state_.tags[t]);
    const double sm = tag_has_cov_[t] ? std::sqrt(tag_cov_[t].topLeftCorner<3, 3>().trace()) : 0.0;
    const double sr = tag_has_cov_[t] ? std::sqrt(tag_cov_[t].bottomRightCorner<3, 3>().trace()) : 0.0;
    const double gate_m = options_.moved_k * std::sqrt(sm * sm + std::pow(options_.existing_sigma_m, 2) + scatter_m * scatter_m);
    const double gate_rad =
        options_.moved_k * std::sqrt(sr * sr + std::pow(options_.existing_sigma_rad, 2) + scatter_rad * scatter_rad);
    const double dpos = (surveyed.translation() - e->T_map_tag.translation()).norm();
    const double drot = rotationAngleBetween(e->T_map_tag.linear(), surveyed.linear());
    // The sightings decide too: a tag is moved only if its existing pose
    // fits them clearly worse than the surveyed one. One that fits as well
    // (a far, grazing tag whose two planar poses both fit) takes the
    // existing pose: the data do not contradict the map there.
    const double fit_surveyed = fit(t, calib::fromQuatPose(state_.tags[t]));
    const double fit_existing = fit(t, T_inv * e->T_map_tag);
    const bool contradicts = fit_existing > kMovedFitFactor * fit_surveyed + kMovedFitMarginPx;
    if ((dpos <= gate_m && drot <= gate_rad) || !contradicts) {
      if (drot > gate_rad && !contradicts) state_.tags[t] = calib::toQuatPose(T_inv * e->T_map_tag);
      continue;
    }
    moved_[t] = true;
    MovedTag m;
    m.family = w.family;
    m.id = w.id;
    m.displacement = surveyed.translation() - e->T_map_tag.translation();
    m.displacement_m = dpos;
    m.rotation_rad = drot;
    m.threshold_m = gate_m;
    result_.moved.push_back(m);
    std::ostringstream msg;
    msg.precision(3);
    msg << "tag " << tagKey(w.family, w.id) << " moved by " << dpos << " m, " << drot * 180.0 / M_PI
        << " deg (threshold " << gate_m << " m; its sightings fit the existing pose at " << fit_existing
        << " px, the surveyed one at " << fit_surveyed << " px)";
    say(msg.str());
  }
}

void Surveyor::fillResult() {
  const std::vector<int> a = active();
  // Per tag: inlier frames, sightings, residuals.
  std::vector<std::set<int>> frames(work_.size()), frames_seen(work_.size());
  std::vector<int> used(work_.size(), 0), outliers(work_.size(), 0);
  std::vector<double> sq(work_.size(), 0.0);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi) frames_seen[obs_[oi].tag].insert(obs_[oi].frame);
  for (std::size_t oi = 0; oi < obs_.size(); ++oi)
    if (alive_[oi] && outlier_[oi]) ++outliers[obs_[oi].tag];
  std::vector<double> cam_sq(rig_.cameras.size(), 0.0);
  std::vector<int> cam_used(rig_.cameras.size(), 0), cam_rej(rig_.cameras.size(), 0);
  double all_sq = 0.0;
  for (int oi : a) {
    const calib::Observation& o = obs_[oi];
    frames[o.tag].insert(o.frame);
    ++used[o.tag];
    const double r = std::min(calib::observationRms(rig_, work_, state_, o), 1e3);  // behind the camera: 1000 px
    sq[o.tag] += r * r;
    cam_sq[o.camera] += r * r;
    ++cam_used[o.camera];
    all_sq += r * r;
  }
  for (const RejectedSighting& r : result_.rejected) {
    const int c = rig_.indexOf(r.camera);
    if (c >= 0) ++cam_rej[c];
  }
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c)
    result_.cameras.push_back({rig_.cameras[c].name, cam_used[c], cam_rej[c],
                               cam_used[c] ? std::sqrt(cam_sq[c] / cam_used[c]) : 0.0});
  result_.rms_px = a.empty() ? 0.0 : std::sqrt(all_sq / a.size());
  result_.sightings_used = static_cast<int>(a.size());
  result_.pixel_sigma_px = pixel_sigma_px_;
  // Detectors place corners to well under 1 px (the simulator 0.15-0.4 px):
  // a corner noise of several px means the solve settled in a wrong
  // configuration (random world 3's survey drive: hundreds of px, tags
  // metres off), not noisy corners. Said, so that the map is not used.
  if (pixel_sigma_px_ > kDivergedPixelSigmaPx)
    result_.warnings.push_back("the survey did not converge to a consistent map: the corner noise estimated from the residuals is " +
                               std::to_string(pixel_sigma_px_).substr(0, 6) + " px (expected < 1 px); do not use this map");
  result_.odometry_scale = state_.odometry_bias[0];
  result_.odometry_yaw_drift_rad_per_m = state_.odometry_bias[1];
  result_.odometry_yaw_scale = state_.odometry_bias[2];

  // The output map: the existing map's tags in its order (kept, moved or
  // refined; unseen ones as they were), then the new tags by family and id.
  TagMap& out = result_.map;
  if (options_.has_existing) {
    out.frame_id = options_.existing.frame_id;
    out.default_family = options_.existing.default_family;
    out.default_size_m = options_.existing.default_size_m;
  } else if (options_.default_tag_size_m > 0.0) {
    out.default_size_m = options_.default_tag_size_m;
  } else if (!work_.tags().empty()) {
    out.default_size_m = work_.tags().front().size_m;
  }
  auto surveyedTag = [&](std::size_t t) {
    SurveyedTag s;
    const MapTag& w = work_.tags()[t];
    s.family = w.family;
    s.id = w.id;
    s.size_m = w.size_m;
    s.T_map_tag_surveyed = s.T_map_tag = calib::fromQuatPose(state_.tags[t]);
    s.has_covariance = tag_has_cov_.size() > t && tag_has_cov_[t];
    if (s.has_covariance) {
      s.covariance = tag_cov_[t];
      s.sigma_m = std::sqrt(tag_cov_[t].topLeftCorner<3, 3>().trace());
      s.sigma_rad = std::sqrt(tag_cov_[t].bottomRightCorner<3, 3>().trace());
    }
    s.flip_ambiguous = flip_ambiguous_.size() > t && flip_ambiguous_[t];
    s.frames = static_cast<int>(frames[t].size());
    s.sightings = used[t];
    s.rms_px = used[t] ? std::sqrt(sq[t] / used[t]) : 0.0;
    for (const AnchorPrior& p : final_anchors_) s.anchor = s.anchor || p.tag == static_cast<int>(t);
    return s;
  };
  std::vector<bool> written(work_.size(), false);
  if (options_.has_existing) {
    for (const MapTag& e : options_.existing.tags()) {
      const MapTag* w = work_.find(e.family, e.id);
      const std::size_t t = w ? static_cast<std::size_t>(w - work_.tags().data()) : 0;
      if (!w || tag_dropped_[t]) {
        out.add(e);  // not surveyed: as it was
        continue;
      }
      SurveyedTag s = surveyedTag(t);
      s.kept = !moved_[t] && !options_.refine_existing;
      if (s.kept) s.T_map_tag = e.T_map_tag;
      MapTag m = e;
      m.T_map_tag = s.T_map_tag;
      out.add(m);
      result_.tags.push_back(s);
      written[t] = true;
    }
  }
  std::vector<std::size_t> fresh;
  for (std::size_t t = 0; t < work_.size(); ++t)
    if (!written[t] && !tag_dropped_[t]) fresh.push_back(t);
  std::sort(fresh.begin(), fresh.end(), [&](std::size_t x, std::size_t y) {
    const MapTag &a1 = work_.tags()[x], &b1 = work_.tags()[y];
    return std::tie(a1.family, a1.id) < std::tie(b1.family, b1.id);
  });
  for (std::size_t t : fresh) {
    SurveyedTag s = surveyedTag(t);
    s.is_new = options_.has_existing;
    MapTag m = work_.tags()[t];
    m.T_map_tag = s.T_map_tag;
    out.add(m);
    result_.tags.push_back(s);
  }

  // Tags not placed, and why.
  for (std::size_t t = 0; t < work_.size(); ++t) {
    if (!tag_dropped_[t]) continue;
    const MapTag& w = work_.tags()[t];
    UnplacedTag u;
    u.family = w.family;
    u.id = w.id;
    u.frames = static_cast<int>(frames_seen[t].size());
    std::ostringstream why;
    if (u.frames < options_.min_frames)
      why << "seen in " << u.frames << " frame" << (u.frames == 1 ? "" : "s") << " (need " << options_.min_frames
          << "): drive past it again, slowly, so that it is seen from several places";
    else if (outliers[t] == 0)
      why << "seen in " << u.frames << " frames, but in fewer than " << options_.min_frames
          << " with a usable sighting: drive past it again, slowly";
    else
      why << "seen in " << u.frames << " frames but its sightings do not agree (" << outliers[t]
          << " outliers): a false decode, or a tag that moved during the drive; check it and drive past again";
    u.reason = why.str();
    result_.unplaced.push_back(u);
  }
  for (const SurveyAnchor& an : anchors_) {
    const MapTag* w = work_.find(an.family, an.id);
    if (!w || tag_dropped_[w - work_.tags().data()]) result_.anchors_unseen.push_back(tagKey(an.family, an.id));
  }
  if (!anchors_.empty() && result_.anchors_used == 0)
    result_.warnings.push_back("no anchor tag was placed: the map is relative to the first robot pose");

  // Loop closures: a tag seen again after loop_min_gap_s unseen and
  // loop_min_driven_m driven (odometry; time alone without it); revisits
  // within loop_min_gap_s of each other count once.
  std::vector<int> frames_used;
  {
    std::vector<bool> u(state_.frames.size(), false);
    for (int oi : a) u[obs_[oi].frame] = true;
    for (std::size_t f = 0; f < u.size(); ++f)
      if (u[f]) frames_used.push_back(f);
  }
  result_.frames_used = static_cast<int>(frames_used.size());
  for (int f : frames_used)
    result_.frame_poses.push_back({state_.frames[f].stamp_ns, calib::fromFramePose(state_.frames[f].pose)});
  std::vector<double> driven(state_.frames.size(), 0.0);  // odometry path length at each frame [m]
  if (!odometry_.empty()) {
    std::vector<double> cum(odometry_.size(), 0.0);
    for (std::size_t k = 1; k < odometry_.size(); ++k)
      cum[k] = cum[k - 1] + (odometry_[k].pose.translation() - odometry_[k - 1].pose.translation()).norm();
    for (std::size_t f = 0; f < state_.frames.size(); ++f) {
      const auto it = std::lower_bound(odometry_.begin(), odometry_.end(), state_.frames[f].stamp_ns,
                                       [](const StampedPose& p, TimeNs s) { return p.stamp_ns < s; });
      driven[f] = cum[std::min<std::size_t>(it - odometry_.begin(), cum.size() - 1)];
    }
  }
  const TimeNs gap_ns = secondsToNs(options_.loop_min_gap_s);
  std::vector<int> last_frame(work_.size(), -1);
  TimeNs last_closure = std::numeric_limits<TimeNs>::min() / 2;
  for (int f : frames_used) {
    bool closes = false;
    for (int oi : state_.frames[f].observations) {
      if (!alive_[oi] || outlier_[oi] || tag_dropped_[obs_[oi].tag]) continue;
      int& last = last_frame[obs_[oi].tag];
      if (last >= 0 && state_.frames[f].stamp_ns - state_.frames[last].stamp_ns >= gap_ns &&
          (odometry_.empty() || driven[f] - driven[last] >= options_.loop_min_driven_m))
        closes = true;
      last = f;
    }
    if (closes && state_.frames[f].stamp_ns - last_closure >= gap_ns) {
      ++result_.loop_closures;
      last_closure = state_.frames[f].stamp_ns;
    }
  }
  result_.solve_time_s = std::chrono::duration<double>(Clock::now() - start_).count();
}

}  // namespace visualloc::survey
