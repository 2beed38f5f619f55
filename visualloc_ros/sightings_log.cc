#include "sightings_log.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <sys/stat.h>

namespace visualloc_ros {
namespace {

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string firstFreePath(const std::string& path) {
  if (!exists(path)) return path;
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  const std::string stem = has_ext ? path.substr(0, dot) : path;
  const std::string ext = has_ext ? path.substr(dot) : "";
  for (int n = 1; n < 100000; ++n) {
    const std::string candidate = stem + "_" + std::to_string(n) + ext;
    if (!exists(candidate)) return candidate;
  }
  throw std::runtime_error(path + ": no free file name for a new sightings log");
}

// The odometry log beside the sightings log `path` (see the header).
std::string odometryPathFor(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t at = name.rfind("sightings");
  if (at != std::string::npos) return dir + name.replace(at, 9, "odometry");
  const std::size_t dot = name.find_last_of('.');
  return dir + (dot == std::string::npos || dot == 0 ? name + "_odometry" : name.substr(0, dot) + "_odometry" + name.substr(dot));
}

}  // namespace

std::string SightingsLog::start(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (file_) return path_;
  const std::string chosen = firstFreePath(path);
  std::FILE* f = std::fopen(chosen.c_str(), "w");
  if (!f) throw std::runtime_error(chosen + ": cannot open for writing: " + std::strerror(errno));
  std::fputs("stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\n", f);
  std::fflush(f);
  const std::string odometry = firstFreePath(odometryPathFor(chosen));
  std::FILE* o = std::fopen(odometry.c_str(), "w");
  if (!o) {
    std::fclose(f);
    throw std::runtime_error(odometry + ": cannot open for writing: " + std::strerror(errno));
  }
  std::fputs("stamp_ns,x,y,z,qx,qy,qz,qw\n", o);
  odometry_file_ = o;
  for (const auto& [stamp_ns, T] : recent_odometry_) writeOdometryLocked(stamp_ns, T);
  odometry_path_ = odometry;
  file_ = f;
  path_ = chosen;
  held_.clear();
  newest_ns_ = 0;
  last_written_ns_ = std::numeric_limits<visualloc::TimeNs>::min();
  written_ = 0;
  dropped_ = 0;
  return chosen;
}

void SightingsLog::stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!file_) return;
  writeLocked(true);
  std::fclose(file_);
  file_ = nullptr;
  std::fclose(odometry_file_);
  odometry_file_ = nullptr;
}

bool SightingsLog::active() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return file_ != nullptr;
}

std::string SightingsLog::path() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return path_;
}

void SightingsLog::add(const std::vector<visualloc::Sighting>& rows) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!file_) return;
  for (const visualloc::Sighting& s : rows) {
    if (s.stamp_ns < last_written_ns_) {
      ++dropped_;
      continue;
    }
    held_.push_back(s);
    newest_ns_ = std::max(newest_ns_, s.stamp_ns);
  }
}

void SightingsLog::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!file_) return;
  writeLocked(false);
  std::fflush(file_);
  std::fflush(odometry_file_);
}

void SightingsLog::addOdometry(visualloc::TimeNs stamp_ns, const visualloc::Pose3& T) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!recent_odometry_.empty() && stamp_ns <= recent_odometry_.back().first) recent_odometry_.clear();  // time went back
  recent_odometry_.emplace_back(stamp_ns, T);
  while (!recent_odometry_.empty() && recent_odometry_.front().first < stamp_ns - hold_ns_) recent_odometry_.pop_front();
  if (odometry_file_) writeOdometryLocked(stamp_ns, T);
}

void SightingsLog::writeOdometryLocked(visualloc::TimeNs stamp_ns, const visualloc::Pose3& T) {
  const Eigen::Quaterniond q(T.rotation());
  const Eigen::Vector3d& t = T.translation();
  std::fprintf(odometry_file_, "%lld,%.9g,%.9g,%.9g,%.12g,%.12g,%.12g,%.12g\n", static_cast<long long>(stamp_ns),
               t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
}

std::string SightingsLog::odometryPath() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return odometry_path_;
}

void SightingsLog::writeLocked(bool all) {
  std::stable_sort(held_.begin(), held_.end(),
                   [](const visualloc::Sighting& a, const visualloc::Sighting& b) { return a.stamp_ns < b.stamp_ns; });
  const visualloc::TimeNs limit = all ? std::numeric_limits<visualloc::TimeNs>::max() : newest_ns_ - hold_ns_;
  std::size_t n = 0;
  for (; n < held_.size() && held_[n].stamp_ns <= limit; ++n) {
    const visualloc::Sighting& s = held_[n];
    std::fprintf(file_, "%lld,%s,%s,%d", static_cast<long long>(s.stamp_ns), s.camera.c_str(),
                 s.family.c_str(), s.tag_id);
    for (int k = 0; k < 4; ++k) std::fprintf(file_, ",%.6f,%.6f", s.corners_px[k].x(), s.corners_px[k].y());
    std::fputc('\n', file_);
    last_written_ns_ = s.stamp_ns;
    ++written_;
  }
  held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(n));
}

long SightingsLog::rowsWritten() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

long SightingsLog::rowsDropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

}  // namespace visualloc_ros
