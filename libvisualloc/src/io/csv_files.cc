// sightings.csv, poses (odometry / groundtruth / estimates / initial_pose)
// and frames.csv (doc/formats.md "File formats"). Readers are strict
// (io/csv_reader.h); writers check what they write against the same rules,
// so that a file this project writes is always one it reads back.
#include "visualloc/io/csv_files.h"

#include <cmath>
#include <set>
#include <unordered_map>
#include <utility>

#include "io/csv_reader.h"
#include "io/text_format.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

using io_internal::CsvReader;

const std::vector<std::string> kSightingsHeader = {"stamp_ns", "camera", "family", "tag_id",
                                                   "c0x", "c0y", "c1x", "c1y",
                                                   "c2x", "c2y", "c3x", "c3y"};
const std::vector<std::string> kPosesHeader = {"stamp_ns", "x", "y", "z", "qx", "qy", "qz", "qw"};
const std::vector<std::string> kFramesHeader = {"stamp_ns", "camera", "path"};

constexpr double kQuaternionNormTolerance = 1e-3;  // |q| must lie in 1 +- this

std::string joinHeader(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out + "\n";
}

// Writers report the data row (1-based, as the file's line minus the header).
[[noreturn]] void failWrite(const std::string& path, std::size_t row, const std::string& column,
                            const std::string& message) {
  throw InputError(path, 0, column,
                   "cannot write row " + std::to_string(row + 1) + " (file line " +
                       std::to_string(row + 2) + "): " + message);
}

void checkWritableName(const std::string& path, std::size_t row, const std::string& column,
                       const std::string& value) {
  if (!io_internal::isValidName(value))
    failWrite(path, row, column, std::string(io_internal::validNameRule()) + ", got '" + value + "'");
}

void appendFinite(std::string* out, double v, const std::string& path, std::size_t row,
                  const std::string& column) {
  if (!std::isfinite(v)) failWrite(path, row, column, "not a finite number");
  io_internal::appendDouble(out, v);
}

// Cameras are not synchronized and a log interleaves them as images arrive
// (late, out of order between cameras): stamps may only not decrease within
// one camera. The tagslam-stereo log goes back in time between cameras.
class StampOrderPerCamera {
 public:
  // Records `stamp` for `camera`; returns the camera's previous stamp if
  // `stamp` is smaller than it (an order violation), else nullptr.
  const TimeNs* update(const std::string& camera, TimeNs stamp) {
    auto it = last_.find(camera);
    if (it == last_.end()) {
      last_.emplace(camera, stamp);
      return nullptr;
    }
    if (stamp < it->second) {
      violated_ = it->second;
      return &violated_;
    }
    it->second = stamp;
    return nullptr;
  }

 private:
  std::unordered_map<std::string, TimeNs> last_;
  TimeNs violated_ = 0;
};

}  // namespace

// ---------------------------------------------------------------- sightings

std::vector<Sighting> readSightingsCsv(const std::string& path) {
  return parseSightingsCsv(readWholeFile(path), path);
}

std::vector<Sighting> parseSightingsCsv(const std::string& text, const std::string& path) {
  CsvReader csv(text, path, kSightingsHeader);
  std::vector<Sighting> out;
  StampOrderPerCamera order;
  while (csv.nextRow()) {
    Sighting s;
    s.stamp_ns = csv.int64Field(0);
    s.camera = csv.nameField(1);
    if (const TimeNs* previous = order.update(s.camera, s.stamp_ns))
      csv.fail(0, "stamps of camera '" + s.camera + "' must not decrease: " +
                      std::to_string(s.stamp_ns) + " after " + std::to_string(*previous));
    s.family = csv.nameField(2);
    s.tag_id = csv.intField(3);
    if (s.tag_id < 0) csv.fail(3, "tag ids are >= 0, got " + std::to_string(s.tag_id));
    for (int k = 0; k < 4; ++k)
      s.corners_px[k] = Eigen::Vector2d(csv.finiteDoubleField(4 + 2 * k),
                                        csv.finiteDoubleField(5 + 2 * k));
    out.push_back(std::move(s));
  }
  return out;
}

void writeSightingsCsv(const std::string& path, const std::vector<Sighting>& sightings) {
  std::string out = joinHeader(kSightingsHeader);
  StampOrderPerCamera order;
  out.reserve(out.size() + sightings.size() * 128);
  for (std::size_t i = 0; i < sightings.size(); ++i) {
    const Sighting& s = sightings[i];
    checkWritableName(path, i, "camera", s.camera);
    if (order.update(s.camera, s.stamp_ns))
      failWrite(path, i, "stamp_ns", "stamps of camera '" + s.camera + "' must not decrease");
    checkWritableName(path, i, "family", s.family);
    if (s.tag_id < 0) failWrite(path, i, "tag_id", "tag ids are >= 0");
    io_internal::appendInt64(&out, s.stamp_ns);
    out += ',';
    out += s.camera;
    out += ',';
    out += s.family;
    out += ',';
    io_internal::appendInt64(&out, s.tag_id);
    for (int k = 0; k < 4; ++k) {
      out += ',';
      appendFinite(&out, s.corners_px[k].x(), path, i, kSightingsHeader[4 + 2 * k]);
      out += ',';
      appendFinite(&out, s.corners_px[k].y(), path, i, kSightingsHeader[5 + 2 * k]);
    }
    out += '\n';
  }
  writeFileAtomically(path, out);
}

// ---------------------------------------------------------------- poses

std::vector<StampedPose> readPosesCsv(const std::string& path, std::vector<std::string>* extra_names,
                                      std::vector<std::vector<double>>* extra_values) {
  return parsePosesCsv(readWholeFile(path), path, extra_names, extra_values);
}

std::vector<StampedPose> parsePosesCsv(const std::string& text, const std::string& path,
                                       std::vector<std::string>* extra_names,
                                       std::vector<std::vector<double>>* extra_values) {
  CsvReader csv(text, path, kPosesHeader, /*allow_extra_columns=*/true);
  const std::size_t n_fixed = kPosesHeader.size();
  const std::size_t n_extra = csv.columnCount() - n_fixed;
  if (extra_names) *extra_names = csv.extraNames();
  if (extra_values) extra_values->clear();
  std::vector<StampedPose> out;
  std::vector<double> extra(n_extra);
  while (csv.nextRow()) {
    StampedPose p;
    p.stamp_ns = csv.int64Field(0);
    if (!out.empty() && p.stamp_ns <= out.back().stamp_ns)
      csv.fail(0, "stamps must be strictly increasing: " + std::to_string(p.stamp_ns) +
                      " after " + std::to_string(out.back().stamp_ns));
    const Eigen::Vector3d t(csv.finiteDoubleField(1), csv.finiteDoubleField(2),
                            csv.finiteDoubleField(3));
    const Eigen::Quaterniond q = quaternionFromXyzw(
        {csv.finiteDoubleField(4), csv.finiteDoubleField(5), csv.finiteDoubleField(6),
         csv.finiteDoubleField(7)});
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance))
      csv.fail(4, "quaternion (qx,qy,qz,qw) must have unit norm (within 1e-3), got norm " +
                      io_internal::formatDouble(norm));
    p.pose = makePose(t, q);  // normalizes q
    for (std::size_t j = 0; j < n_extra; ++j) extra[j] = csv.finiteDoubleField(n_fixed + j);
    if (extra_values) extra_values->push_back(extra);
    out.push_back(p);
  }
  return out;
}

void writePosesCsv(const std::string& path, const std::vector<StampedPose>& poses,
                   const std::vector<std::string>& extra_names,
                   const std::vector<std::vector<double>>& extra_values) {
  std::vector<std::string> header = kPosesHeader;
  for (std::size_t j = 0; j < extra_names.size(); ++j) {
    const std::string& name = extra_names[j];
    if (!io_internal::isValidName(name))
      throw InputError(path, 0, name, std::string("cannot write extra column name: ") +
                                          io_internal::validNameRule());
    for (const auto& h : header)
      if (h == name) throw InputError(path, 0, name, "cannot write: duplicate column name");
    header.push_back(name);
  }
  if (!extra_values.empty() && extra_values.size() != poses.size())
    throw InputError(path, 0, "", "cannot write: " + std::to_string(extra_values.size()) +
                                      " rows of extra values for " + std::to_string(poses.size()) +
                                      " poses");
  if (extra_values.empty() && !extra_names.empty() && !poses.empty())
    throw InputError(path, 0, extra_names[0], "cannot write: extra columns named but no values given");

  std::string out = joinHeader(header);
  out.reserve(out.size() + poses.size() * (160 + 24 * extra_names.size()));
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& p = poses[i];
    if (i > 0 && p.stamp_ns <= poses[i - 1].stamp_ns)
      failWrite(path, i, "stamp_ns", "stamps must be strictly increasing");
    const Eigen::Matrix3d R = p.pose.linear();
    if (!R.allFinite() || !((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6) ||
        !(R.determinant() > 0))
      failWrite(path, i, "qx", "the pose's rotation is not a rotation matrix");
    Eigen::Quaterniond q(R);
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1.0;  // same rotation; w >= 0 reads more easily
    io_internal::appendInt64(&out, p.stamp_ns);
    const double values[7] = {p.pose.translation().x(), p.pose.translation().y(),
                              p.pose.translation().z(), q.x(), q.y(), q.z(), q.w()};
    for (int c = 0; c < 7; ++c) {
      out += ',';
      appendFinite(&out, values[c], path, i, kPosesHeader[1 + c]);
    }
    if (!extra_values.empty()) {
      if (extra_values[i].size() != extra_names.size())
        failWrite(path, i, "", std::to_string(extra_values[i].size()) + " extra values for " +
                                   std::to_string(extra_names.size()) + " extra columns");
      for (std::size_t j = 0; j < extra_names.size(); ++j) {
        out += ',';
        appendFinite(&out, extra_values[i][j], path, i, extra_names[j]);
      }
    }
    out += '\n';
  }
  writeFileAtomically(path, out);
}

// ---------------------------------------------------------------- frames

std::vector<FrameRecord> readFramesCsv(const std::string& path) {
  return parseFramesCsv(readWholeFile(path), path);
}

std::vector<FrameRecord> parseFramesCsv(const std::string& text, const std::string& path) {
  CsvReader csv(text, path, kFramesHeader);
  std::vector<FrameRecord> out;
  StampOrderPerCamera order;
  std::set<std::pair<TimeNs, std::string>> seen;
  while (csv.nextRow()) {
    FrameRecord f;
    f.stamp_ns = csv.int64Field(0);
    f.camera = csv.nameField(1);
    if (const TimeNs* previous = order.update(f.camera, f.stamp_ns))
      csv.fail(0, "stamps of camera '" + f.camera + "' must not decrease: " +
                      std::to_string(f.stamp_ns) + " after " + std::to_string(*previous));
    f.path = csv.textField(2);
    if (f.path.find('"') != std::string::npos) csv.fail(2, "paths are not quoted in this file");
    if (!seen.emplace(f.stamp_ns, f.camera).second)
      csv.failRow("a second image of camera '" + f.camera + "' at stamp " +
                  std::to_string(f.stamp_ns));
    out.push_back(std::move(f));
  }
  return out;
}

void writeFramesCsv(const std::string& path, const std::vector<FrameRecord>& frames) {
  std::string out = joinHeader(kFramesHeader);
  StampOrderPerCamera order;
  std::set<std::pair<TimeNs, std::string>> seen;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    checkWritableName(path, i, "camera", f.camera);
    if (order.update(f.camera, f.stamp_ns))
      failWrite(path, i, "stamp_ns", "stamps of camera '" + f.camera + "' must not decrease");
    const bool bad_path = f.path.empty() || f.path.find_first_of(",\"\n\r") != std::string::npos ||
                          f.path.front() == ' ' || f.path.front() == '\t' ||
                          f.path.back() == ' ' || f.path.back() == '\t';
    if (bad_path)
      failWrite(path, i, "path", "a path must be non-empty, without commas, quotes, line breaks "
                                 "or leading/trailing spaces, got '" + f.path + "'");
    if (!seen.emplace(f.stamp_ns, f.camera).second)
      failWrite(path, i, "", "a second image of camera '" + f.camera + "' at the same stamp");
    io_internal::appendInt64(&out, f.stamp_ns);
    out += ',';
    out += f.camera;
    out += ',';
    out += f.path;
    out += '\n';
  }
  writeFileAtomically(path, out);
}

}  // namespace visualloc
