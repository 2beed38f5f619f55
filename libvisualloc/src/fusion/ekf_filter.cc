#include "visualloc/fusion/ekf_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace visualloc {

const char* measurementOutcomeName(MeasurementOutcome o) {
  switch (o) {
    case MeasurementOutcome::kApplied: return "applied";
    case MeasurementOutcome::kGated: return "gated";
    case MeasurementOutcome::kInitialized: return "initialized";
    case MeasurementOutcome::kRelocalized: return "relocalized";
    case MeasurementOutcome::kTooOld: return "too_old";
    case MeasurementOutcome::kIgnoredLost: return "ignored_lost";
  }
  return "unknown";
}

EkfFilter::EkfFilter(const EkfOptions& options) : options_(options) {}

namespace {

Eigen::Vector3d innovation(const Pose2& z, const Pose2& x) {
  return Eigen::Vector3d(z.x - x.x, z.y - x.y, wrapAngle(z.yaw - x.yaw));
}

Cov3 symmetric(const Cov3& P) { return 0.5 * (P + P.transpose()); }

}  // namespace

EkfState EkfFilter::resetState(TimeNs stamp_ns, const Pose2& x, const Cov3& P, const EkfState* prev) const {
  EkfState s;
  s.stamp_ns = stamp_ns;
  s.x = x;
  s.P = symmetric(P);
  s.P_full = EkfCov::Zero();
  s.P_full.topLeftCorner<3, 3>() = s.P;
  if (prev) {
    s.odom_error = prev->odom_error;
    s.P_full.bottomRightCorner<3, 3>() = prev->P_full.bottomRightCorner<3, 3>();
  } else if (options_.estimate_odometry_errors) {
    s.P_full.bottomRightCorner<3, 3>() = Eigen::Vector3d(options_.scale_sigma * options_.scale_sigma,
                                                          options_.turn_sigma * options_.turn_sigma,
                                                          options_.drift_sigma * options_.drift_sigma)
                                             .asDiagonal();
  }
  return s;
}

void EkfFilter::predict(EkfState* s, const Pose2& odom_from, const Pose2& odom_to, TimeNs t_to) const {
  const Pose2 d = between(odom_from, odom_to);
  const double dist = std::hypot(d.x, d.y), rot = std::abs(d.yaw);
  // The increment with the estimated odometry errors taken out (first order).
  // The turn scale acts on turns only (yaw rate above kTurnRateRadS): on a
  // straight run the odometry's small yaw steps are drift and noise, nearly
  // collinear with the drift state (both grow with distance), and a precise
  // heading measurement would otherwise push the turn scale far from its
  // prior there (measured: +29 % after 35 s of straight, then 10 deg off on
  // the next corner).
  constexpr double kTurnRateRadS = 3.0 * M_PI / 180.0;
  const double dt_step = std::max(1e-3, nsToSeconds(t_to - s->stamp_ns));
  const double turn_yaw = rot > kTurnRateRadS * dt_step ? d.yaw : 0.0;
  const double scale = s->odom_error(0), turn = s->odom_error(1), drift = s->odom_error(2);
  const Pose2 dc{d.x * (1.0 - scale), d.y * (1.0 - scale), d.yaw - turn * turn_yaw - drift * dist};
  const double c = std::cos(s->x.yaw), sn = std::sin(s->x.yaw);
  EkfCov F = EkfCov::Identity();
  F(0, 2) = -(sn * dc.x + c * dc.y);
  F(1, 2) = c * dc.x - sn * dc.y;
  Eigen::Matrix3d G;
  G << c, -sn, 0, sn, c, 0, 0, 0, 1;
  Eigen::Matrix3d J_dc_err;  // d(dc)/d(scale, turn, drift)
  J_dc_err << -d.x, 0, 0, -d.y, 0, 0, 0, -turn_yaw, -dist;
  F.topRightCorner<3, 3>() = G * J_dc_err;
  // Random-walk noise: variance grows linearly with distance and rotation
  // (so it does not depend on the odometry rate), plus a floor per second.
  const double dt = std::max(0.0, nsToSeconds(t_to - s->stamp_ns));
  const OdometryIncrementVariance var = odometryIncrementVariance(options_.odometryNoise(), dist, rot);
  // The distance driven is uncertain along the increment's chord (a1: the
  // wheels measure how far, not whether the base slid sideways, which a
  // wheeled base does not); what a turn drags (a2) and the floor go in any
  // direction. Across the chord the error comes from the heading (a3, a4),
  // through F. (Applying a1 across the chord too made the covariance about
  // 2x too large sideways: NEES per axis 0.2-0.4.)
  const double floor_t = options_.floor_trans_m_per_sqrt_s * options_.floor_trans_m_per_sqrt_s * dt;
  const double var_turn = options_.a_tr * options_.a_tr * rot;
  const double var_along = var.distance_m2 + floor_t, var_across = var_turn + floor_t;
  const double var_r = var.heading_rad2 + options_.floor_rot_rad_per_sqrt_s * options_.floor_rot_rad_per_sqrt_s * dt;
  const double chord = dist > 1e-12 ? std::atan2(d.y, d.x) : 0.0;  // the chord's direction in the base frame
  const double cc = std::cos(chord), sc = std::sin(chord);
  Eigen::Matrix3d Q_base = Eigen::Matrix3d::Zero();
  Q_base(0, 0) = cc * cc * var_along + sc * sc * var_across;
  Q_base(1, 1) = sc * sc * var_along + cc * cc * var_across;
  Q_base(0, 1) = Q_base(1, 0) = cc * sc * (var_along - var_across);
  Q_base(2, 2) = var_r;
  EkfCov Q = EkfCov::Zero();
  Q.topLeftCorner<3, 3>() = G * Q_base * G.transpose();
  if (options_.estimate_odometry_errors) {
    const double w2 = options_.odom_error_walk * options_.odom_error_walk;
    Q.bottomRightCorner<3, 3>() =
        Eigen::Vector3d(w2 * dist, w2 * std::abs(turn_yaw), w2 * dist * 0.01).asDiagonal();
  }
  s->x = compose(s->x, dc);
  s->P_full = F * s->P_full * F.transpose() + Q;
  s->P_full = 0.5 * (s->P_full + s->P_full.transpose());
  s->P = s->P_full.topLeftCorner<3, 3>();
  s->stamp_ns = t_to;
}

MeasurementOutcome EkfFilter::update(EkfState* s, const PlanarMeasurement& m, double* d2_out) {
  // A lone tag is used once the filter is sure of its position, or, before
  // that, an unambiguous one that passes the gate against the covariance
  // scaled down to lone_tag_max_sigma_m (PlanarMeasurement::unambiguous).
  if (m.tags < 2) {
    const double max_var_xy = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(s->P.topLeftCorner<2, 2>()).eigenvalues().maxCoeff();
    const double sure = options_.lone_tag_max_sigma_m * options_.lone_tag_max_sigma_m;
    if (max_var_xy > sure) {
      if (!(m.unambiguous && options_.lone_tags_while_unsure)) return MeasurementOutcome::kIgnoredLost;
      const Eigen::Vector3d nu = innovation(m.z, s->x);
      const Cov3 S_sure = s->P * (sure / max_var_xy) + m.R;
      if (!(nu.dot(S_sure.ldlt().solve(nu)) <= options_.gate_chi2)) return MeasurementOutcome::kIgnoredLost;
    }
  }
  const Eigen::Vector3d nu = innovation(m.z, s->x);
  const Cov3 S = s->P + m.R;
  const Eigen::LDLT<Cov3> S_ldlt(S);
  const double d2 = nu.dot(S_ldlt.solve(nu));
  if (d2_out) *d2_out = d2;
  if (!std::isfinite(d2) || d2 > options_.gate_chi2) return MeasurementOutcome::kGated;
  // H = [I 0]: K = P_full H^T S^-1.
  const Eigen::Matrix<double, 6, 3> PHt = s->P_full.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = S_ldlt.solve(PHt.transpose()).transpose();
  const Eigen::Matrix<double, 6, 1> dx = K * nu;
  s->x.x += dx(0);
  s->x.y += dx(1);
  s->x.yaw = wrapAngle(s->x.yaw + dx(2));
  s->odom_error += dx.tail<3>();
  EkfCov IKH = EkfCov::Identity();
  IKH.leftCols<3>() -= K;
  s->P_full = IKH * s->P_full * IKH.transpose() + K * m.R * K.transpose();  // Joseph form
  s->P_full = 0.5 * (s->P_full + s->P_full.transpose());
  s->P = s->P_full.topLeftCorner<3, 3>();
  return MeasurementOutcome::kApplied;
}

Pose2 EkfFilter::odometryAt(TimeNs t) const {
  // Interpolates the odometry samples of the history at t (holds the ends).
  const Event* before = nullptr;
  const Event* after = nullptr;
  for (const Event& e : history_) {
    if (e.kind != Event::kOdometry) continue;
    if (e.stamp_ns <= t) before = &e;
    if (e.stamp_ns >= t) {
      after = &e;
      break;
    }
  }
  if (!before) return after ? after->odom : Pose2{};
  if (!after) {
    // Past the newest sample (an image that arrived before the odometry of
    // its stamp): extrapolated at the last increment's rate, for at most
    // kMaxExtrapolation, until the next sample re-anchors it (addOdometry).
    // Held instead, a measurement 4-18 ms ahead was first gated against a
    // robot that had not moved (counted as a gated, "suspicious" tag, the
    // filter put in doubt) although applied once re-anchored.
    const Event* older = nullptr;
    for (const Event& e : history_)
      if (e.kind == Event::kOdometry && e.stamp_ns < before->stamp_ns) older = &e;
    if (!older) return before->odom;
    constexpr TimeNs kMaxExtrapolation = 200000000;  // 0.2 s
    const TimeNs ahead = std::min(t - before->stamp_ns, kMaxExtrapolation);
    const double s = static_cast<double>(ahead) / static_cast<double>(before->stamp_ns - older->stamp_ns);
    const Pose2 d = between(older->odom, before->odom);
    return compose(before->odom, Pose2{s * d.x, s * d.y, s * d.yaw});
  }
  if (after->stamp_ns == before->stamp_ns) return before->odom;
  const double s = static_cast<double>(t - before->stamp_ns) / static_cast<double>(after->stamp_ns - before->stamp_ns);
  const Pose2 d = between(before->odom, after->odom);
  return compose(before->odom, Pose2{s * d.x, s * d.y, s * d.yaw});
}

void EkfFilter::replayFrom(std::size_t index) {
  for (std::size_t k = index; k < history_.size(); ++k) {
    Event& e = history_[k];
    const Event* prev = k > 0 ? &history_[k - 1] : nullptr;
    if (e.kind == Event::kReset) {
      // The pose is fixed; the odometry-error estimate carries on.
      e.after = resetState(e.stamp_ns, e.after.x, e.after.P, prev && prev->state_valid ? &prev->after : nullptr);
      e.state_valid = true;
      continue;
    }
    if (!prev || !prev->state_valid) {
      e.state_valid = false;
      continue;
    }
    e.after = prev->after;
    predict(&e.after, prev->odom, e.odom, e.stamp_ns);
    e.state_valid = true;
    if (e.kind == Event::kMeasurement) e.outcome = update(&e.after, e.meas, &e.d2);
  }
}

void EkfFilter::trimHistory() {
  if (history_.empty()) return;
  const TimeNs cutoff = history_.back().stamp_ns - secondsToNs(options_.history_s);
  // Keep the newest event at or before the cutoff as the base of replays.
  while (history_.size() > 2 && history_[1].stamp_ns <= cutoff) history_.pop_front();
}

void EkfFilter::addOdometry(TimeNs stamp_ns, const Pose3& T_odom_base) {
  Event e;
  e.kind = Event::kOdometry;
  e.stamp_ns = stamp_ns;
  e.odom = toPose2(T_odom_base);
  if (!history_.empty() && stamp_ns <= newestOdometryStamp()) {
    ++rejected_odometry_;
    return;
  }
  if (pending_odom_base_ && !history_.empty()) {
    // The operator's pose came before any odometry: anchor it here.
    history_.back().odom = e.odom;
    history_.back().stamp_ns = std::min(history_.back().stamp_ns, stamp_ns);
    history_.back().after.stamp_ns = history_.back().stamp_ns;
    pending_odom_base_ = false;
  }
  // Events inserted past the newest odometry (an image whose stamp was ahead
  // of odometry when it arrived) got the odometry extrapolated from that
  // sample (odometryAt): now that a newer sample brackets them, each is
  // re-anchored on the odometry interpolated at its stamp, whether it lies
  // before the new sample or after it. (Only those after it were, once, and
  // the odometry was held, not extrapolated: an image fused 4-18 ms ahead of
  // the odometry was applied where the robot had been at the older sample,
  // up to 18 mm behind at 1 m/s; images arriving at their stamps, as in the
  // node, gave 14.8 mm RMSE instead of 5.4 mm on a 20 s warehouse_loop.)
  const TimeNs prev_newest = newestOdometryStamp();
  const std::size_t index = insertEvent(e);
  std::size_t first = index;
  for (std::size_t k = 0; k < history_.size(); ++k) {
    Event& x = history_[k];
    if (x.kind == Event::kOdometry || x.stamp_ns <= prev_newest) continue;
    x.odom = odometryAt(x.stamp_ns);
    first = std::min(first, k);
  }
  replayFrom(first);
  trimHistory();
}

TimeNs EkfFilter::newestOdometryStamp() const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->kind == Event::kOdometry) return it->stamp_ns;
  return std::numeric_limits<TimeNs>::min();
}

std::size_t EkfFilter::insertEvent(Event e) {
  // After every event with a stamp <= e's (stable for equal stamps).
  auto it = std::upper_bound(history_.begin(), history_.end(), e.stamp_ns,
                             [](TimeNs t, const Event& x) { return t < x.stamp_ns; });
  const std::size_t index = static_cast<std::size_t>(it - history_.begin());
  history_.insert(it, std::move(e));
  return index;
}

MeasurementOutcome EkfFilter::addMeasurement(const PlanarMeasurement& m, double* mahalanobis2) {
  if (mahalanobis2) *mahalanobis2 = std::numeric_limits<double>::quiet_NaN();
  if (history_.empty()) return MeasurementOutcome::kIgnoredLost;  // no odometry to carry it yet
  if (m.stamp_ns < history_.front().stamp_ns) {
    ++dropped_too_old_;
    return MeasurementOutcome::kTooOld;
  }
  Event e;
  e.kind = Event::kMeasurement;
  e.stamp_ns = m.stamp_ns;
  e.meas = m;
  e.odom = odometryAt(m.stamp_ns);
  const std::size_t index = insertEvent(e);
  Event& inserted = history_[index];
  const bool lost_here = index == 0 || !history_[index - 1].state_valid;

  if (lost_here) {
    if (m.tags < 2) {
      history_.erase(history_.begin() + static_cast<long>(index));
      return MeasurementOutcome::kIgnoredLost;
    }
    inserted.kind = Event::kReset;  // initialise from consistent multi-tag evidence
    inserted.after = resetState(m.stamp_ns, m.z, m.R, nullptr);
    initialized_ = true;
    gated_streak_.clear();
    last_gated_ns_.reset();
    replayFrom(index);
    return MeasurementOutcome::kInitialized;
  }

  replayFrom(index);
  const MeasurementOutcome outcome = history_[index].outcome;
  if (mahalanobis2) *mahalanobis2 = history_[index].d2;
  if (outcome == MeasurementOutcome::kApplied) {
    if (m.tags >= 2) gated_streak_.clear();
    return outcome;
  }
  // Gated: the prediction is in doubt for a while (inDoubt).
  if (outcome == MeasurementOutcome::kGated && (!last_gated_ns_ || m.stamp_ns > *last_gated_ns_))
    last_gated_ns_ = m.stamp_ns;
  // Multi-tag evidence that keeps disagreeing with the filter, but
  // agrees with itself over time (moved through odometry), means the filter
  // is wrong (kidnapped robot, wrong start): relocalize. Lone tags never do.
  if (m.tags < 2) return outcome;
  gated_streak_.push_back({m, history_[index].odom});
  while (!gated_streak_.empty() &&
         gated_streak_.front().first.stamp_ns < m.stamp_ns - secondsToNs(options_.history_s))
    gated_streak_.pop_front();
  if (static_cast<int>(gated_streak_.size()) < options_.reloc_count) return outcome;
  const Pose2 odom_now = history_[index].odom;
  for (const auto& [g, g_odom] : gated_streak_) {
    const Pose2 carried = compose(g.z, between(g_odom, odom_now));
    if (std::hypot(carried.x - m.z.x, carried.y - m.z.y) > options_.reloc_radius_m ||
        std::abs(wrapAngle(carried.yaw - m.z.yaw)) > options_.reloc_angle_rad)
      return outcome;
  }
  Event& reset = history_[index];
  reset.kind = Event::kReset;
  reset.after = resetState(m.stamp_ns, m.z, m.R, nullptr);
  reset.outcome = MeasurementOutcome::kRelocalized;
  gated_streak_.clear();
  last_gated_ns_.reset();
  ++relocalizations_;
  replayFrom(index);
  return MeasurementOutcome::kRelocalized;
}

void EkfFilter::setPose(TimeNs stamp_ns, const Pose2& T_map_base, const Cov3& P) {
  Event e;
  e.kind = Event::kReset;
  e.stamp_ns = stamp_ns;
  e.after = resetState(stamp_ns, T_map_base, P, nullptr);
  if (history_.empty() || stamp_ns < history_.front().stamp_ns) {
    // Before anything we hold: it becomes the base of the history.
    history_.clear();
    gated_streak_.clear();
    last_gated_ns_.reset();
    e.odom = Pose2{};
    e.state_valid = true;
    history_.push_back(e);
    initialized_ = true;
    pending_odom_base_ = true;
    return;
  }
  e.odom = odometryAt(stamp_ns);
  const std::size_t index = insertEvent(e);
  initialized_ = true;
  gated_streak_.clear();
  last_gated_ns_.reset();
  replayFrom(index);
}

bool EkfFilter::inDoubt(TimeNs stamp_ns) const {
  if (!gated_streak_.empty()) return true;
  return last_gated_ns_ && stamp_ns - *last_gated_ns_ <= secondsToNs(options_.doubt_s);
}

std::optional<EkfState> EkfFilter::current() const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->state_valid) return it->after;
  return std::nullopt;
}

std::optional<Pose2> EkfFilter::poseAt(TimeNs stamp_ns) const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->state_valid) return compose(it->after.x, between(it->odom, odometryAt(stamp_ns)));
  return std::nullopt;
}

std::optional<EkfState> EkfFilter::stateAt(TimeNs stamp_ns) const {
  if (history_.empty() || stamp_ns < history_.front().stamp_ns) return std::nullopt;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->stamp_ns <= stamp_ns) return it->state_valid ? std::optional<EkfState>(it->after) : std::nullopt;
  return std::nullopt;
}

std::optional<Pose2> EkfFilter::currentOdometry() const {
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->kind == Event::kOdometry) return it->odom;
  return std::nullopt;
}

}  // namespace visualloc
