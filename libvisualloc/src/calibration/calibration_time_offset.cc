// Camera time offsets (visualloc/calibration/time_offset.h).
#include "visualloc/calibration/time_offset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "visualloc/core/error.h"

namespace visualloc {

namespace {

constexpr double kSteps_s[] = {0.020, 0.005, 0.002};  // search half-widths, one round each

}  // namespace

TimeOffsetEstimate estimateTimeOffsets(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                                       const std::vector<StampedPose>& odometry, const CalibrationOptions& options) {
  if (odometry.empty())
    throw InputError("", 0, "estimate-time-offset",
                     "camera time offsets are measured against the odometry: the dataset has none (odometry.csv)");
  TimeOffsetEstimate out;
  const std::size_t n = rig.cameras.size();
  out.offset_s.assign(n, 0.0);
  out.sigma_s.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.estimated.assign(n, false);
  for (std::size_t c = 0; c < n; ++c) out.offset_s[c] = rig.cameras[c].time_offset_s;

  CalibrationOptions fast = options;
  fast.progress = nullptr;
  fast.bootstrap_replicates = 0;
  fast.compute_covariance = false;
  const CalibrationResult first = calibrateExtrinsics(map, rig, sightings, odometry, fast);
  ++out.evaluations;
  // Costs comparable across offsets: the weights of the first solution.
  CalibrationOptions inner = fast;
  inner.pixel_sigma_px = first.pixel_sigma_px;
  inner.estimate_odometry_noise = false;
  inner.odom_sigma_per_sqrt_m = first.odometry_noise.distance_m_per_sqrt_m;
  inner.odom_sigma_m_per_sqrt_rad = first.odometry_noise.distance_m_per_sqrt_rad;
  inner.odom_sigma_rad_per_sqrt_rad = first.odometry_noise.heading_rad_per_sqrt_rad;
  inner.odom_sigma_rad_per_sqrt_m = first.odometry_noise.heading_rad_per_sqrt_m;
  // Start every re-calibration from the first solution (it converges in a
  // few iterations); the guards still compare with that start.
  Rig start = first.rig;

  std::vector<int> seen(n, 0);
  for (const CameraCalibration& c : first.cameras) seen[&c - first.cameras.data()] = c.sightings_used;

  auto cost = [&](const std::vector<double>& d) {
    Rig r = start;
    for (std::size_t c = 0; c < n; ++c) r.cameras[c].time_offset_s = d[c];
    ++out.evaluations;
    try {
      const CalibrationResult res = calibrateExtrinsics(map, r, sightings, odometry, inner);
      if (!res.errors.empty()) return std::numeric_limits<double>::infinity();
      return res.final_cost;
    } catch (const InputError&) {
      return std::numeric_limits<double>::infinity();
    }
  };

  std::vector<double> d = out.offset_s;
  std::vector<double> curvature(n, 0.0);
  double c0 = cost(d);
  for (double h : kSteps_s) {
    for (std::size_t c = 0; c < n; ++c) {
      if (seen[c] == 0) continue;
      std::vector<double> dm = d, dp = d;
      dm[c] -= h;
      dp[c] += h;
      const double cm = cost(dm), cp = cost(dp);
      const double a = (cp - 2.0 * c0 + cm) / (h * h);
      curvature[c] = a;
      if (!(a > 0.0) || !std::isfinite(a)) {  // no minimum within +-h: step to the lower side
        if (cm < c0 && cm <= cp) {
          d = dm;
          c0 = cm;
        } else if (cp < c0) {
          d = dp;
          c0 = cp;
        }
        continue;
      }
      const double step = std::clamp(-(cp - cm) / (2.0 * h * a), -2.0 * h, 2.0 * h);
      std::vector<double> dn = d;
      dn[c] += step;
      const double cn = cost(dn);
      if (cn <= std::min({c0, cm, cp})) {
        d = dn;
        c0 = cn;
      } else if (cm < c0 && cm <= cp) {
        d = dm;
        c0 = cm;
      } else if (cp < c0) {
        d = dp;
        c0 = cp;
      }
    }
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (seen[c] == 0) {
      out.warnings.push_back("camera " + rig.cameras[c].name + ": no sightings used, its time offset is left at " +
                             std::to_string(rig.cameras[c].time_offset_s) + " s");
      continue;
    }
    out.offset_s[c] = d[c];
    if (curvature[c] > 0.0 && std::isfinite(curvature[c])) {
      out.estimated[c] = true;
      out.sigma_s[c] = 1.0 / std::sqrt(curvature[c]);
    } else {
      out.warnings.push_back("camera " + rig.cameras[c].name +
                             ": the calibration's cost shows no minimum in its time offset (the drive neither "
                             "accelerates nor turns in view of tags?): left at " + std::to_string(d[c]) + " s");
    }
  }
  return out;
}

}  // namespace visualloc
