// Camera time offsets (visualloc/calibration/time_offset.h).
#include "visualloc/calibration/time_offset.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "visualloc/core/error.h"

#include <Eigen/Dense>

namespace visualloc {

namespace {

constexpr double kSteps_s[] = {0.020, 0.008, 0.004, 0.002};  // difference steps, one Newton step each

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

  // Newton steps on a quadratic fitted to the cost around d: the gradient
  // and the Hessian from central differences over the cameras that have
  // sightings (the common offset of all cameras and their differences are
  // determined very differently: a per-camera search would crawl along the
  // valley). The marginal sigmas come from the inverse of the last Hessian.
  std::vector<int> free;
  for (std::size_t c = 0; c < n; ++c)
    if (seen[c] > 0) free.push_back(static_cast<int>(c));
  const int m = static_cast<int>(free.size());
  std::vector<double> d = out.offset_s;
  double c0 = cost(d);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, m);
  bool have_hessian = false;
  for (double h : kSteps_s) {
    auto at = [&](int i, double si, int j, double sj) {
      std::vector<double> x = d;
      x[free[i]] += si * h;
      if (j >= 0) x[free[j]] += sj * h;
      return cost(x);
    };
    Eigen::VectorXd g(m), fp(m), fm(m);
    for (int i = 0; i < m; ++i) {
      fp[i] = at(i, 1.0, -1, 0.0);
      fm[i] = at(i, -1.0, -1, 0.0);
      g[i] = (fp[i] - fm[i]) / (2.0 * h);
      H(i, i) = (fp[i] - 2.0 * c0 + fm[i]) / (h * h);
    }
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        const double fpp = at(i, 1.0, j, 1.0);
        H(i, j) = H(j, i) = (fpp - fp[i] - fp[j] + c0) / (h * h);
      }
    if (!g.allFinite() || !H.allFinite()) break;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    have_hessian = eig.eigenvalues().minCoeff() > 0.0;
    Eigen::VectorXd step = have_hessian ? Eigen::VectorXd(-H.ldlt().solve(g)) : Eigen::VectorXd(-g.normalized() * h);
    for (int i = 0; i < m; ++i) step[i] = std::clamp(step[i], -3.0 * h, 3.0 * h);
    std::vector<double> dn = d;
    for (int i = 0; i < m; ++i) dn[free[i]] += step[i];
    const double cn = cost(dn);
    if (cn < c0) {
      d = dn;
      c0 = cn;
    }
  }
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(m, m, std::numeric_limits<double>::quiet_NaN());
  if (have_hessian) cov = H.inverse();
  std::vector<double> curvature(n, 0.0);
  for (int i = 0; i < m; ++i) curvature[free[i]] = have_hessian ? 1.0 / cov(i, i) : 0.0;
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
