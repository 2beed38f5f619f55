// Internal: the steps of one survey (include/visualloc/survey/tag_survey.h),
// as one class whose methods are split over tag_survey.cc (set-up, start,
// solves, outliers) and survey_result.cc (alignment, moved tags, figures).
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "calibration/calibration_state.h"
#include "survey/survey_problem.h"
#include "visualloc/survey/tag_survey.h"
#include "visualloc/core/tag_id.h"

namespace visualloc::survey {

// The median of v (0 when empty; the upper one of an even count).
inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

using Clock = std::chrono::steady_clock;
constexpr double kCoarseTolerance = 1e-4;  // Ceres function_tolerance of the intermediate solves
constexpr double kFineTolerance = 1e-8;    // and of the final ones
constexpr double kMinPixelSigmaPx = 0.02;  // floor of the estimated corner noise
constexpr double kWindowS = 40.0;          // with odometry: the log is solved in windows growing by this
constexpr double kWindowLossPx = 10.0;     // robust loss scale of those solves
constexpr double kOutlierRoundMinShare = 0.001;  // outlier rounds stop when they change fewer sightings
constexpr int kWindowMaxIterations = 50;   // a window's solve is a start: at most this many iterations
constexpr double kWindowHeldS = 60.0;      // a window's solve holds the frames older than this before its end
constexpr double kWindowRepairPx = 2.0;    // after a window's solve, a tag whose sightings' median RMS is above this is placed again
constexpr std::size_t kCandidateViews = 4;  // a tag is placed from the IPPE candidates of its this many largest sightings
constexpr std::size_t kScoreViews = 60;    // and scored on its this many largest (Surveyor::placementScore)
constexpr double kPlacementScoreCapPx = 10.0;  // a sighting's RMS counts at most this much in that score
constexpr double kAmbiguousRatio = 1.5;    // the other planar pose of a tag scoring within this factor of the solved one: ambiguous
constexpr double kKeyframeS = 0.05;        // with odometry: frames this close after a key share its pose (Surveyor::buildKeyframes)

// "family:id" (core/tag_id.h).
inline std::string tagKey(const std::string& family, int id) { return TagId{family, id}.toString(); }

class Surveyor {
 public:
  Surveyor(const Rig& rig, const std::vector<Sighting>& sightings, const std::vector<StampedPose>& odometry,
           const std::vector<SurveyAnchor>& anchors, const SurveyOptions& options)
      : rig_(rig), sightings_(sightings), odometry_(odometry), anchors_(anchors), options_(options) {}

  SurveyResult run();

 private:
  void say(const std::string& message) const;
  void reject(std::size_t sighting, const std::string& reason, double rms_px = 0.0);
  void buildWorkMap();
  void buildKeyframes();
  void resolveSightings();
  std::vector<int> active() const;
  std::vector<calib::OdometryLink> linksFor(const std::vector<int>& active) const;
  std::unique_ptr<SurveyProblem> solve(const std::string& stage, double tolerance, double loss_scale_px,
                                       const std::vector<AnchorPrior>& anchors, TimeNs hold_before_ns = std::numeric_limits<TimeNs>::min());
  bool updateOutliers();
  void seedTail(TimeNs end_ns);
  bool placeTag(int tag, std::vector<int> sightings);
  std::vector<std::vector<int>> sightingsByTag(const std::vector<int>& sightings) const;
  std::vector<int> scoringSightings(std::vector<int>* sightings) const;
  double placementScore(const std::vector<int>& scoring) const;
  void forEachCandidate(int tag, const std::vector<int>& sightings, const std::vector<int>& scoring,
                        const std::function<void(double)>& visit);
  void widenAmbiguousFlips();
  int repairTags();
  int repairWindowTags();
  void refineTag(int tag, const std::vector<int>& sightings);
  void dropThinTags();
  double estimatePixelSigma(const std::vector<int>& active) const;
  // survey_result.cc
  void applyTransform(const Pose3& T_new_old);
  Pose3 robustFitOntoExisting(double min_gate_m) const;
  std::vector<AnchorPrior> givenAnchorPriors() const;
  void computeCovariances(SurveyProblem* problem);
  void detectMoved();
  void fillResult();

  const Rig& rig_;
  const std::vector<Sighting>& sightings_;
  const std::vector<StampedPose>& odometry_;
  const std::vector<SurveyAnchor>& anchors_;
  const SurveyOptions& options_;
  const Clock::time_point start_ = Clock::now();

  SurveyResult result_;
  TagMap work_;                       // every tag seen, sized; poses live in state_.tags
  std::vector<int> anchor_of_tag_;    // per work tag: index into anchors_, or -1
  std::vector<calib::Observation> obs_;
  std::vector<bool> alive_;           // usable row, posed frame, placed tag
  std::vector<bool> pending_;         // with odometry: behind its camera at the current start (waits for a window)
  std::vector<bool> outlier_;
  std::vector<double> rms_;           // last residual RMS per observation
  std::vector<bool> tag_dropped_;     // too few inlier frames
  double outlier_threshold_px_ = 0.0;
  struct {
    int sightings_changed = 0;
    bool tags_changed = false;
  } last_outliers_;                   // what the last updateOutliers changed
  std::vector<int> key_of_;           // per frame: its key frame (itself for a key; empty: no odometry)
  std::vector<Pose3> key_offset_;     // per frame: T_key_base (the raw odometry from the key's stamp to its own)
  bool keyed_ = false;                // the solves use the keyframes (the start: the windows, the relative solves)
  calib::State state_;
  bool planar_ = false;
  int gauge_frame_ = -1;
  TimeNs stamp_limit_ = std::numeric_limits<TimeNs>::max();  // active(): frames up to this stamp
  double pixel_sigma_px_ = 1.0;
  std::vector<Cov6> tag_cov_;         // per work tag (valid where tag_has_cov_)
  std::vector<bool> tag_has_cov_;
  std::vector<bool> flip_ambiguous_;  // per work tag: widenAmbiguousFlips found its other planar pose as good
  std::vector<bool> moved_;           // per work tag
  std::vector<AnchorPrior> final_anchors_;
};

}  // namespace visualloc::survey
