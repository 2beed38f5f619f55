#include "visualloc/sim/route_trajectory.h"

#include <algorithm>
#include <cmath>

#include "visualloc/core/error.h"

namespace visualloc {

void RouteTrajectory::Profile::eval(double tau, double* s, double* v) const {
  tau = std::clamp(tau, 0.0, duration());
  if (tau < t_acc) {
    *s = v_in * tau + 0.5 * accel * tau * tau;
    *v = v_in + accel * tau;
    return;
  }
  const double s_acc = v_in * t_acc + 0.5 * accel * t_acc * t_acc;
  if (tau < t_acc + t_cruise) {
    *s = s_acc + v_peak * (tau - t_acc);
    *v = v_peak;
    return;
  }
  const double td = tau - t_acc - t_cruise;
  *s = std::min(length, s_acc + v_peak * t_cruise + v_peak * td - 0.5 * accel * td * td);
  *v = std::max(0.0, v_peak - accel * td);
}

RouteTrajectory::Profile RouteTrajectory::makeProfile(double length, double v_in, double v_out, double v_max,
                                                      double accel) {
  Profile p;
  p.length = std::max(0.0, length);
  p.accel = accel;
  p.v_in = v_in;
  p.v_out = v_out;
  p.v_peak = std::min(v_max, std::sqrt((2.0 * accel * p.length + v_in * v_in + v_out * v_out) / 2.0));
  p.v_peak = std::max({p.v_peak, v_in, v_out});
  const double d_acc = (p.v_peak * p.v_peak - v_in * v_in) / (2.0 * accel);
  const double d_dec = (p.v_peak * p.v_peak - v_out * v_out) / (2.0 * accel);
  p.t_acc = (p.v_peak - v_in) / accel;
  p.t_dec = (p.v_peak - v_out) / accel;
  const double d_cruise = std::max(0.0, p.length - d_acc - d_dec);
  p.t_cruise = p.v_peak > 1e-9 ? d_cruise / p.v_peak : 0.0;
  return p;
}

void RouteTrajectory::append(Piece p) {
  p.t0 = duration_s_;
  p.distance0 = length_m_;
  duration_s_ += p.duration;
  if (p.kind == Kind::kLine) length_m_ += p.profile.length;
  if (p.kind == Kind::kArc) length_m_ += p.radius * p.profile.length;
  pieces_.push_back(p);
}

RouteTrajectory::RouteTrajectory(const RouteSpec& route, const std::string& file) {
  if (route.waypoints.size() < 2) throw InputError(file, 0, "route.waypoints", "a route needs at least 2 waypoints");
  if (!route.closed && route.laps > 1)
    throw InputError(file, 0, "route.laps", "an open route (closed: false) is driven once; use closed: true for laps");
  std::vector<Eigen::Vector2d> pts;
  for (int lap = 0; lap < route.laps; ++lap)
    for (const auto& w : route.waypoints)
      if (pts.empty() || (pts.back() - w).norm() > 1e-9) pts.push_back(w);
  if (route.closed && (pts.back() - route.waypoints.front()).norm() > 1e-9) pts.push_back(route.waypoints.front());
  const std::size_t n_seg = pts.size() - 1;
  std::vector<double> len(n_seg), heading(n_seg);
  for (std::size_t j = 0; j < n_seg; ++j) {
    const Eigen::Vector2d d = pts[j + 1] - pts[j];
    len[j] = d.norm();
    heading[j] = std::atan2(d.y(), d.x());
  }
  const double v_max = route.max_speed_mps, a = route.max_accel_mps2;
  const double w_max = route.max_yaw_rate_deg_s * M_PI / 180.0;
  const double alpha = route.max_yaw_accel_deg_s2 * M_PI / 180.0;
  // Corner k sits at vertex k (1 .. n_seg-1); vertex 0 and n_seg are the ends.
  enum class Corner { kEnd, kNone, kArc, kSpin };
  std::vector<Corner> kind(n_seg + 1, Corner::kEnd);
  std::vector<double> turn(n_seg + 1, 0.0), radius(n_seg + 1, 0.0), tangent(n_seg + 1, 0.0), speed(n_seg + 1, 0.0);
  for (std::size_t k = 1; k < n_seg; ++k) {
    turn[k] = wrapAngle(heading[k] - heading[k - 1]);
    const double th = std::fabs(turn[k]);
    if (th < 1e-3) {
      kind[k] = Corner::kNone;
      speed[k] = v_max;
    } else if (th * 180.0 / M_PI > route.spin_above_deg || th > M_PI - 1e-3) {
      kind[k] = Corner::kSpin;
    } else {
      kind[k] = Corner::kArc;
      radius[k] = std::min(route.corner_radius_m, 0.45 * std::min(len[k - 1], len[k]) / std::tan(th / 2.0));
      tangent[k] = radius[k] * std::tan(th / 2.0);
      speed[k] = std::min(route.corner_speed_mps, w_max * radius[k]);
    }
  }
  std::vector<double> line_len(n_seg);
  for (std::size_t j = 0; j < n_seg; ++j) line_len[j] = len[j] - tangent[j] - tangent[j + 1];
  // Speeds the lines can reach between their corners.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t j = 0; j < n_seg; ++j)
      speed[j + 1] = std::min(speed[j + 1], std::sqrt(speed[j] * speed[j] + 2.0 * a * line_len[j]));
    for (std::size_t j = n_seg; j-- > 0;)
      speed[j] = std::min(speed[j], std::sqrt(speed[j + 1] * speed[j + 1] + 2.0 * a * line_len[j]));
  }

  Piece dwell;
  dwell.kind = Kind::kDwell;
  dwell.p0 = pts[0];
  dwell.heading0 = heading[0];
  dwell.duration = route.start_dwell_s;
  append(dwell);
  for (std::size_t j = 0; j < n_seg; ++j) {
    const Eigen::Vector2d dir(std::cos(heading[j]), std::sin(heading[j]));
    Piece line;
    line.kind = Kind::kLine;
    line.p0 = pts[j] + tangent[j] * dir;
    line.heading0 = heading[j];
    line.profile = makeProfile(line_len[j], speed[j], speed[j + 1], v_max, a);
    line.duration = line.profile.duration();
    append(line);
    const std::size_t k = j + 1;
    if (kind[k] == Corner::kArc) {
      Piece arc;
      arc.kind = Kind::kArc;
      arc.sign = turn[k] > 0 ? 1.0 : -1.0;
      arc.radius = radius[k];
      arc.heading0 = heading[j];
      const Eigen::Vector2d start = pts[k] - tangent[k] * dir;
      arc.p0 = start + arc.sign * radius[k] * Eigen::Vector2d(-std::sin(heading[j]), std::cos(heading[j]));
      arc.speed = speed[k];
      arc.profile.length = std::fabs(turn[k]);  // the angle turned
      arc.duration = radius[k] * std::fabs(turn[k]) / speed[k];
      append(arc);
    } else if (kind[k] == Corner::kSpin) {
      Piece spin;
      spin.kind = Kind::kSpin;
      spin.sign = turn[k] > 0 ? 1.0 : -1.0;
      spin.p0 = pts[k];
      spin.heading0 = heading[j];
      spin.profile = makeProfile(std::fabs(turn[k]), 0.0, 0.0, w_max, alpha);
      spin.duration = spin.profile.duration();
      append(spin);
    }
  }
  dwell.p0 = pts.back();
  dwell.heading0 = heading.back();
  dwell.duration = route.end_dwell_s;
  append(dwell);
}

RobotState RouteTrajectory::at(double t_s) const {
  t_s = std::clamp(t_s, 0.0, duration_s_);
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t_s,
                             [](double t, const Piece& p) { return t < p.t0; });
  const Piece& p = *std::prev(it == pieces_.begin() ? std::next(it) : it);
  const double tau = t_s - p.t0;
  RobotState st;
  st.distance_m = p.distance0;
  switch (p.kind) {
    case Kind::kDwell:
      st.pose = Pose2{p.p0.x(), p.p0.y(), wrapAngle(p.heading0)};
      break;
    case Kind::kLine: {
      double s, v;
      p.profile.eval(tau, &s, &v);
      st.pose = Pose2{p.p0.x() + s * std::cos(p.heading0), p.p0.y() + s * std::sin(p.heading0), wrapAngle(p.heading0)};
      st.speed_mps = v;
      st.distance_m += s;
      break;
    }
    case Kind::kArc: {
      const double s = std::min(p.speed * tau, p.radius * p.profile.length);
      const double h = p.heading0 + p.sign * s / p.radius;
      const Eigen::Vector2d pos = p.p0 + p.sign * p.radius * Eigen::Vector2d(std::sin(h), -std::cos(h));
      st.pose = Pose2{pos.x(), pos.y(), wrapAngle(h)};
      st.speed_mps = p.speed;
      st.yaw_rate_rad_s = p.sign * p.speed / p.radius;
      st.distance_m += s;
      break;
    }
    case Kind::kSpin: {
      double ang, w;
      p.profile.eval(tau, &ang, &w);
      st.pose = Pose2{p.p0.x(), p.p0.y(), wrapAngle(p.heading0 + p.sign * ang)};
      st.yaw_rate_rad_s = p.sign * w;
      break;
    }
  }
  return st;
}

}  // namespace visualloc
