// The odometry noise of an extrinsic calibration estimated from its own
// odometry residuals (calibrator.h), as the corner noise is from the
// sightings': a wrong guess of the noise model is corrected, not trusted.
//
// Which residuals: not those of the links between consecutive frames. Over
// 0.1 m the odometry is as good as a frame's pose from vision, so the
// frames follow it and its residuals are a fraction of its errors. Over a
// span of metres the odometry error has grown past the frames' (which
// vision pins to the map), so the residual of the span, odometry increment
// (bias-corrected) against the two solved frame poses, is the odometry's
// error plus two frames' errors. Spans are taken at two lengths (every
// kShortSpan and every kLongSpan of driving, a turn counting its radians
// as metres), so that the part that grows with the span (odometry) and the
// part that does not (the frames) separate.
//
// The maths (variance component estimation). The covariance of span l's
// planar error is a sum of terms, C_l = F_l + sum_k theta_k Q_kl: the floors
// F, the four odometry terms at unit rates (odometry_links.h,
// odometryCovarianceTerms), and two frame terms (position and yaw error of
// the two ends, the same for every span); theta_k is the term's variance
// (rate^2). With W_l = C_l^-1 and e_l the residual at the solution,
// E[e^T W Q_k W e] = tr(W Q_k) when the model is right, so the fixed point of
//   theta_k <- theta_k * sum_l e_l^T W_l Q_kl W_l e_l / sum_l tr(W_l Q_kl)
// is the estimate (Foerstner 1979). A span whose chi^2 exceeds kMaxLinkChi2
// (a wheel that slipped, a bump) counts as if it were at that bound. A term
// this drive does not show (no turns: the per-rad terms) keeps its rate.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "calibration/calibrator.h"
#include "calibration/cost_functions.h"
#include "calibration/frame_initialization.h"
#include "calibration/odometry_links.h"

namespace visualloc::calib {

namespace {
constexpr double kMaxLinkChi2 = 25.0;  // 3 dof: far beyond 99.9 %
constexpr int kFixedPointIterations = 50;
constexpr double kMinShare = 0.02;  // a term below this share of sum tr(W C) is not estimated
constexpr double kShortSpan = 1.0;  // m (+ rad turned) between the ends of a span
constexpr double kLongSpan = 4.0;
constexpr double kFrameSigmaM = 0.002, kFrameSigmaRad = 0.002;  // start of the frame terms
enum { kTermFrameXY = kOdomTerms, kTermFrameYaw, kTerms };
}  // namespace

// Planar residual (x, y [m], yaw [rad], in frame j) of a link at the state.
Eigen::Vector3d Calibrator::linkError(const OdometryLink& l) const {
  const OdometryCost cost(l);
  double r[6];
  cost(state_.frames[l.frame_i].pose.x, state_.frames[l.frame_j].pose.x, state_.odometry_bias, r);
  return l.sqrt_info.triangularView<Eigen::Upper>().solve(Eigen::Vector3d(r[0], r[1], r[2]));
}

bool Calibrator::estimateOdometryNoise(const FrameSelection& sel) {
  // The used frames the odometry covers, with their progress along it.
  const TimeNs max_gap_ns = secondsToNs(options_.max_odometry_gap_s);
  std::vector<int> frames;
  std::vector<double> progress;
  std::optional<Pose2> last;
  double along = 0.0;
  for (std::size_t f = 0; f < state_.frames.size(); ++f) {
    if (!sel.frame_used[f]) continue;
    const std::optional<Pose3> odo = interpolateOdometry(odometry_, state_.frames[f].stamp_ns, max_gap_ns);
    if (!odo) continue;
    const Pose2 p = toPose2(*odo);
    if (last) {
      const Pose2 d = between(*last, p);
      along += std::hypot(d.x, d.y) + std::abs(d.yaw);
    }
    last = p;
    frames.push_back(static_cast<int>(f));
    progress.push_back(along);
  }
  struct LinkData {
    Eigen::Vector3d e;
    std::array<Eigen::Matrix3d, kTerms> Q;
  };
  std::vector<LinkData> data;
  CalibrationOptions unit = options_;  // the four terms at unit rates
  unit.odom_sigma_per_sqrt_m = unit.odom_sigma_m_per_sqrt_rad = 1.0;
  unit.odom_sigma_rad_per_sqrt_rad = unit.odom_sigma_rad_per_sqrt_m = 1.0;
  for (double span : {kShortSpan, kLongSpan}) {
    std::vector<Frame> ends;
    std::vector<int> index;
    double next = 0.0;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      if (progress[k] < next) continue;
      Frame fr;
      fr.stamp_ns = state_.frames[frames[k]].stamp_ns;
      ends.push_back(fr);
      index.push_back(frames[k]);
      next = progress[k] + span;
    }
    for (OdometryLink l : buildOdometryLinks(ends, odometry_, options_)) {
      l.frame_i = index[l.frame_i];
      l.frame_j = index[l.frame_j];
      LinkData d;
      d.e = linkError(l);
      const auto terms = odometryCovarianceTerms(l.steps, unit);
      std::copy(terms.begin(), terms.end(), d.Q.begin());
      d.Q[kTermFrameXY] = Eigen::Vector3d(2 * kFrameSigmaM * kFrameSigmaM, 2 * kFrameSigmaM * kFrameSigmaM, 0).asDiagonal();
      d.Q[kTermFrameYaw] = Eigen::Vector3d(0, 0, 2 * kFrameSigmaRad * kFrameSigmaRad).asDiagonal();
      data.push_back(d);
    }
  }
  if (data.size() < 10) return false;
  // theta_k = rate_k^2 (the Q_k are at unit rates). Each term starts at
  // the larger of its given value and the default (a term given far too
  // small would otherwise be too small a share to be seen), moves within
  // odom_noise_max_factor of that start, and returns to its given value
  // when this drive does not show it.
  double* rates[kOdomTerms] = {nullptr, &options_.odom_sigma_per_sqrt_m, &options_.odom_sigma_m_per_sqrt_rad, nullptr,
                               &options_.odom_sigma_rad_per_sqrt_rad, &options_.odom_sigma_rad_per_sqrt_m};
  const OdometryNoiseModel defaults;
  const double default_rates[kOdomTerms] = {0.0, defaults.distance_m_per_sqrt_m, defaults.distance_m_per_sqrt_rad, 0.0,
                                            defaults.heading_rad_per_sqrt_rad, defaults.heading_rad_per_sqrt_m};
  std::array<double, kTerms> theta, given, lo, hi;
  theta.fill(1.0);
  given.fill(1.0);
  const double f2 = options_.odom_noise_max_factor * options_.odom_noise_max_factor;
  for (int k = 0; k < kTerms; ++k) {
    if (k < kOdomTerms && rates[k]) {
      given[k] = *rates[k] * *rates[k];
      theta[k] = std::max(given[k], default_rates[k] * default_rates[k]);
    }
    lo[k] = theta[k] / f2;
    hi[k] = theta[k] * f2;
  }
  auto estimated = [&](int k) { return k != kTermFloor && k != kTermLateralPerM; };
  std::array<bool, kTerms> shown;
  shown.fill(true);
  for (int it = 0; it < kFixedPointIterations; ++it) {
    std::array<double, kTerms> num{}, den{};
    for (const LinkData& d : data) {
      Eigen::Matrix3d C = d.Q[kTermFloor];
      for (int k = 1; k < kTerms; ++k) C += theta[k] * d.Q[k];
      const Eigen::Matrix3d W = C.inverse();
      Eigen::Vector3d We = W * d.e;
      const double c2 = d.e.dot(We);
      if (c2 > kMaxLinkChi2) We *= std::sqrt(kMaxLinkChi2 / c2);
      for (int k = 1; k < kTerms; ++k) {
        num[k] += theta[k] * We.dot(d.Q[k] * We);
        den[k] += theta[k] * (W * d.Q[k]).trace();
      }
    }
    double den_sum = 0.0;
    for (int k = 1; k < kTerms; ++k) den_sum += den[k];
    bool moved = false;
    for (int k = 1; k < kTerms; ++k) {
      // The sideways rate is a property of the base (wheels do not slide),
      // not estimated: what is left in y goes to the heading terms.
      if (!estimated(k)) continue;
      shown[k] = k >= kOdomTerms || den[k] > kMinShare * den_sum;
      if (!shown[k]) continue;
      const double next = std::clamp(theta[k] * num[k] / std::max(den[k], 1e-30), lo[k], hi[k]);
      moved = moved || std::abs(next / theta[k] - 1.0) > 1e-4;
      theta[k] = next;
    }
    if (!moved) break;
  }
  // How well the noise as given fits, the frames' errors as estimated.
  double chi2 = 0.0;
  for (const LinkData& d : data) {
    Eigen::Matrix3d C = d.Q[kTermFloor] + d.Q[kTermFrameXY] * theta[kTermFrameXY] + d.Q[kTermFrameYaw] * theta[kTermFrameYaw];
    for (int k = 1; k < kOdomTerms; ++k) C += given[k] * d.Q[k];
    chi2 += std::min(d.e.dot(C.ldlt().solve(d.e)), kMaxLinkChi2);
  }
  const double chi2_per_dof = chi2 / (3.0 * data.size());
  bool changed = false;
  for (int k = 1; k < kOdomTerms; ++k) {
    if (!rates[k]) continue;
    if (!shown[k]) theta[k] = given[k];
    const double rate = std::sqrt(theta[k]);
    changed = changed || std::abs(rate - *rates[k]) > 0.05 * *rates[k];
    *rates[k] = rate;
  }
  result_.odometry_chi2_per_dof = chi2_per_dof;
  std::ostringstream msg;
  msg.precision(3);
  msg << "odometry noise estimated from " << data.size() << " spans of " << kShortSpan << " and " << kLongSpan
      << " m (chi^2/dof " << chi2_per_dof << " with the noise as given): distance "
      << options_.odom_sigma_per_sqrt_m << " m/sqrt(m) + " << options_.odom_sigma_m_per_sqrt_rad
      << " m/sqrt(rad), heading " << options_.odom_sigma_rad_per_sqrt_rad << " rad/sqrt(rad) + "
      << options_.odom_sigma_rad_per_sqrt_m << " rad/sqrt(m); frames " << kFrameSigmaM * std::sqrt(theta[kTermFrameXY]) * 1e3
      << " mm, " << kFrameSigmaRad * std::sqrt(theta[kTermFrameYaw]) * 180.0 / M_PI << " deg";
  say(msg.str());
  return changed;
}

}  // namespace visualloc::calib
