// The split-half consistency check (visualloc/calibration/split_half.h).
#include "visualloc/calibration/split_half.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "visualloc/core/error.h"

namespace visualloc {

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

}  // namespace

SplitHalfCheck splitHalfCheck(const TagMap& map, const Rig& rig, const std::vector<Sighting>& sightings,
                              const std::vector<StampedPose>& odometry, const CalibrationOptions& options,
                              double max_sigmas) {
  SplitHalfCheck check;
  check.max_sigmas = max_sigmas;
  std::vector<TimeNs> stamps;
  for (const Sighting& s : sightings) stamps.push_back(s.stamp_ns);
  std::sort(stamps.begin(), stamps.end());
  stamps.erase(std::unique(stamps.begin(), stamps.end()), stamps.end());
  if (stamps.size() < 2) {
    check.message = "fewer than two stamps in the log";
    return check;
  }
  check.split_stamp_ns = stamps[stamps.size() / 2];
  std::vector<Sighting> first, second;
  for (const Sighting& s : sightings) (s.stamp_ns < check.split_stamp_ns ? first : second).push_back(s);

  CalibrationOptions opt = options;
  opt.progress = nullptr;
  CalibrationResult a, b;
  try {
    a = calibrateExtrinsics(map, rig, first, odometry, opt);
    b = calibrateExtrinsics(map, rig, second, odometry, opt);
  } catch (const InputError& e) {
    check.message = std::string("a half could not be calibrated: ") + e.what();
    return check;
  }
  if (!a.errors.empty() || !b.errors.empty()) {
    check.message = "a half failed a check: " + (a.errors.empty() ? b.errors : a.errors).front();
    return check;
  }
  check.frames_first = a.frames_used;
  check.frames_second = b.frames_used;
  check.available = true;
  check.passed = true;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const CameraCalibration& ca = a.cameras[c];
    const CameraCalibration& cb = b.cameras[c];
    if (ca.fixed || !ca.has_stddev || !cb.has_stddev) continue;
    SplitHalfCamera s;
    s.name = ca.name;
    s.difference.head<3>() = cb.T_base_camera.translation() - ca.T_base_camera.translation();
    const Eigen::AngleAxisd aa(cb.T_base_camera.linear() * ca.T_base_camera.linear().transpose());
    s.difference.tail<3>() = aa.angle() * aa.axis();
    s.sigma = (ca.stddev.cwiseAbs2() + cb.stddev.cwiseAbs2()).cwiseSqrt();
    for (int i = 0; i < 6; ++i) s.max_ratio = std::max(s.max_ratio, std::abs(s.difference[i]) / s.sigma[i]);
    s.within = s.max_ratio <= max_sigmas;  // NaN (zero sigma and zero difference) is not within
    check.passed = check.passed && s.within;
    check.cameras.push_back(s);
  }
  if (check.cameras.empty()) {
    check.available = false;
    check.passed = false;
    check.message = "no camera was estimated with standard deviations in both halves";
  }
  return check;
}

std::string splitHalfMarkdown(const SplitHalfCheck& check) {
  std::ostringstream md;
  md << "## Split-half consistency\n\n";
  if (!check.available) {
    md << "Not available: " << check.message << "\n";
    return md.str();
  }
  md << "The drive cut at stamp " << check.split_stamp_ns << " ns (" << check.frames_first << " / "
     << check.frames_second << " frames used), each half calibrated alone: second minus first half, and the "
     << "combined 1-sigma sqrt(sigma_1^2 + sigma_2^2) of their honest standard deviations (mm, deg about the base "
        "axes). **"
     << (check.passed ? "Passed" : "FAILED") << "**: every DOF " << (check.passed ? "within " : "must lie within ")
     << fmt("%.0f", check.max_sigmas) << " sigma.\n\n";
  md << "| camera | dx | dy | dz | drot x | drot y | drot z | max |diff|/sigma | within |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const SplitHalfCamera& c : check.cameras) {
    md << "| " << c.name << " |";
    for (int i = 0; i < 3; ++i)
      md << " " << fmt("%.3f", c.difference[i] * 1e3) << " +- " << fmt("%.3f", c.sigma[i] * 1e3) << " |";
    for (int i = 3; i < 6; ++i)
      md << " " << fmt("%.4f", c.difference[i] * kDeg) << " +- " << fmt("%.4f", c.sigma[i] * kDeg) << " |";
    md << " " << fmt("%.2f", c.max_ratio) << " | " << (c.within ? "yes" : "NO") << " |\n";
  }
  return md.str();
}

}  // namespace visualloc
