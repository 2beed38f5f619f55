// The survey's check for tags whose orientation the drive leaves ambiguous
// between the two planar poses (IPPE's two candidates) of a square tag
// (Surveyor, survey/surveyor.h).
//
// A tag seen only far away, or only face-on, gives two poses that explain
// its corners almost alike: mirrored about the line of sight, tens of
// degrees apart. The solve settles in one, and its covariance, a local
// (Gaussian) one, describes that minimum only: random world 2's tag 16
// (seed 3) was 43.6 deg off with a reported sigma of 0.71 deg, its two
// poses fitting at 0.232 and 0.219 px^2. Here each tag's other pose is
// tried against its sightings (with the frames held) and taken when it
// fits better; where the two score within kAmbiguousRatio of each other,
// the tag is flagged, its covariance widened by the outer product of the
// difference between the two poses (so that its sigma covers both), and a
// warning names it and says what to do.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "survey/surveyor.h"

namespace visualloc::survey {

namespace {
constexpr double kSameMinimumMinRad = 2.0 * 3.14159265358979 / 180.0;  // closer than this (and 3 sigma): the solved pose itself
}  // namespace

void Surveyor::widenAmbiguousFlips() {
  const std::vector<std::vector<int>> by_tag = sightingsByTag(active());
  flip_ambiguous_.assign(work_.size(), false);
  for (std::size_t t = 0; t < work_.size(); ++t) {
    if (by_tag[t].empty() || tag_dropped_[t] || anchor_of_tag_[t] >= 0) continue;
    if (t >= tag_has_cov_.size() || !tag_has_cov_[t]) continue;
    const int tag = static_cast<int>(t);
    std::vector<int> sightings = by_tag[t];
    const std::vector<int> scoring = scoringSightings(&sightings);
    const calib::QuatPose solved = state_.tags[t];
    const Pose3 T_solved = calib::fromQuatPose(solved);
    const double solved_score = placementScore(scoring);
    const double sigma_rad = std::sqrt(tag_cov_[t].bottomRightCorner<3, 3>().trace());
    const double same_minimum_rad = std::max(kSameMinimumMinRad, 3.0 * sigma_rad);
    double other_score = std::numeric_limits<double>::infinity();
    calib::QuatPose other = solved;
    forEachCandidate(tag, sightings, scoring, [&](double s) {
      const Pose3 T = calib::fromQuatPose(state_.tags[t]);
      const double angle = Eigen::AngleAxisd(T.linear() * T_solved.linear().transpose()).angle();
      if (angle > same_minimum_rad && s < other_score) {
        other_score = s;
        other = state_.tags[t];
      }
    });
    // The other pose fitting better: it is taken (random world 2's tag 16:
    // the true pose, 0.186 against the solved 0.199 px^2, not taken by the
    // start's repair, which wants 0.8 times better).
    state_.tags[t] = other_score < solved_score ? other : solved;
    // Ambiguous: the worse of the two within kAmbiguousRatio of the better.
    if (!(std::max(other_score, solved_score) <= kAmbiguousRatio * std::min(other_score, solved_score))) continue;
    const Pose3 T_other = calib::fromQuatPose(other);
    // The difference in the covariance's terms (core/covariance.h: x, y, z
    // in the map frame, then the rotation vector of R_other R_solved^T, in
    // the map frame: the quaternion tangent's convention, survey_covariance.cc).
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = T_other.translation() - T_solved.translation();
    const Eigen::AngleAxisd w(T_other.linear() * T_solved.linear().transpose());
    d.tail<3>() = w.angle() * w.axis();
    tag_cov_[t] += d * d.transpose();
    flip_ambiguous_[t] = true;
    std::ostringstream m;
    m.precision(3);
    m << "tag " << tagKey(work_.tags()[t].family, work_.tags()[t].id)
      << ": its orientation is ambiguous: its two planar poses fit its sightings almost alike (mean square "
      << solved_score << " px^2 solved, " << other_score << " px^2 the other, " << w.angle() * 180.0 / 3.14159265358979
      << " deg apart; the " << (other_score < solved_score ? "other" : "solved")
      << " one written); its sigma now covers both. Drive past it closer, or from another angle";
    result_.warnings.push_back(m.str());
  }
}

}  // namespace visualloc::survey
