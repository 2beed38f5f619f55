// Loading a dataset folder (doc/formats.md "A dataset folder").
#include "visualloc/io/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc {
namespace {

std::string joinPath(const std::string& dir, const std::string& name) {
  if (!name.empty() && name.front() == '/') return name;  // absolute: as given
  if (dir.empty()) return name;
  return dir.back() == '/' ? dir + name : dir + "/" + name;
}

std::string requireFile(const std::string& dir, const std::string& name, const std::string& why) {
  const std::string path = joinPath(dir, name);
  if (!fileExists(path))
    throw InputError(path, 0, "", "missing file: a dataset folder needs " + name + " (" + why + ")");
  return path;
}

// Data rows start at line 2 (line 1 is the header) and the readers allow no
// empty line between rows, so row i sits on line i + 2.
int lineOfRow(std::size_t row) { return static_cast<int>(row) + 2; }

}  // namespace

void checkOdometryContinuity(const std::string& path, const std::vector<StampedPose>& odometry) {
  for (std::size_t i = 1; i < odometry.size(); ++i) {
    const Pose2 a = toPose2(odometry[i - 1].pose), b = toPose2(odometry[i].pose);
    const double dt = nsToSeconds(odometry[i].stamp_ns - odometry[i - 1].stamp_ns);
    const double step = std::hypot(b.x - a.x, b.y - a.y), turn = std::abs(wrapAngle(b.yaw - a.yaw));
    char what[160];
    if (step > std::max(kMaxOdometryStepM, kMaxOdometrySpeedMps * dt)) {
      std::snprintf(what, sizeof(what), "the robot moves %.6g m in %.6g s (more than %g m/s)", step, dt,
                    kMaxOdometrySpeedMps);
      throw InputError(path, lineOfRow(i), "x", std::string(what) + ": an odometry reset or a corrupt row");
    }
    if (turn > std::max(kMaxOdometryStepRad, kMaxOdometryRateRadS * dt)) {
      std::snprintf(what, sizeof(what), "the robot turns %.6g rad in %.6g s (more than %g rad/s)", turn, dt,
                    kMaxOdometryRateRadS);
      throw InputError(path, lineOfRow(i), "qz", std::string(what) + ": an odometry reset or a corrupt row");
    }
  }
}

Dataset loadDataset(const std::string& dir, const DatasetLoadOptions& options) {
  if (!directoryExists(dir)) throw InputError(dir, 0, "", "dataset folder not found");
  Dataset ds;
  ds.dir = dir;
  ds.map = loadTagMap(requireFile(dir, "map.yaml", "the tags"));
  ds.rig = loadRig(requireFile(dir, "rig.yaml", "the cameras"));

  const std::string odometry_path = joinPath(dir, "odometry.csv");
  if (options.require_odometry) requireFile(dir, "odometry.csv", "the wheel odometry");
  if (fileExists(odometry_path)) {
    ds.odometry = readPosesCsv(odometry_path);
    checkOdometryContinuity(odometry_path, ds.odometry);
  }
  if (options.require_odometry && ds.odometry.empty())
    throw InputError(odometry_path, 1, "",
                     "no odometry samples (a header alone): the localizer estimates at the odometry's stamps");

  const std::string truth_path = joinPath(dir, "groundtruth.csv");
  if (fileExists(truth_path)) ds.groundtruth = readPosesCsv(truth_path);

  const std::string sightings_path = joinPath(dir, "sightings.csv");
  const std::string frames_path = joinPath(dir, "frames.csv");
  const bool has_sightings = fileExists(sightings_path);
  const bool has_frames = fileExists(frames_path);
  if (!has_sightings && !has_frames)
    throw InputError(sightings_path, 0, "",
                     "missing file: a dataset folder needs sightings.csv or frames.csv (+ images/)");

  if (has_sightings && options.load_sightings) {
    ds.sightings = readSightingsCsv(sightings_path);
    for (std::size_t i = 0; i < ds.sightings.size(); ++i)
      if (ds.rig.indexOf(ds.sightings[i].camera) < 0)
        throw InputError(sightings_path, lineOfRow(i), "camera",
                         "camera '" + ds.sightings[i].camera + "' is not in rig.yaml");
  }
  if (has_frames) {
    ds.frames = readFramesCsv(frames_path);
    for (std::size_t i = 0; i < ds.frames.size(); ++i) {
      const FrameRecord& f = ds.frames[i];
      if (ds.rig.indexOf(f.camera) < 0)
        throw InputError(frames_path, lineOfRow(i), "camera",
                         "camera '" + f.camera + "' is not in rig.yaml");
      const std::string image = joinPath(dir, f.path);
      if (!fileExists(image))
        throw InputError(frames_path, lineOfRow(i), "path", "image not found: " + image);
    }
  }

  const std::string initial_path = joinPath(dir, "initial_pose.csv");
  if (fileExists(initial_path)) {
    const std::vector<StampedPose> initial = readPosesCsv(initial_path);
    if (initial.size() != 1)
      throw InputError(initial_path, initial.empty() ? 1 : lineOfRow(1), "",
                       "initial_pose.csv must hold exactly one pose (T_map_base), got " +
                           std::to_string(initial.size()));
    ds.initial_pose = initial[0];
  }
  return ds;
}

}  // namespace visualloc
