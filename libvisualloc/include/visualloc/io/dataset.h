// A dataset folder (doc/formats.md): map.yaml, rig.yaml, odometry.csv, optionally
// groundtruth.csv and initial_pose.csv, and either sightings.csv or
// frames.csv + images/<camera>/<stamp_ns>.png.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {

struct Dataset {
  std::string dir;
  TagMap map;
  Rig rig;
  std::vector<StampedPose> odometry;     // T_odom_base, may be empty (hand-held rigs)
  std::vector<StampedPose> groundtruth;  // T_map_base, may be empty
  std::vector<Sighting> sightings;       // empty when the dataset has images only
  std::vector<FrameRecord> frames;       // empty when the dataset has sightings only
  std::optional<StampedPose> initial_pose;  // T_map_base as an operator gave it

  bool hasImages() const { return !frames.empty(); }
};

struct DatasetLoadOptions {
  bool require_odometry = true;   // localize needs it; calibrate does not
  bool load_sightings = true;     // read sightings.csv when present
};

// Throws InputError naming the missing or bad file (and line and key where
// there is one): a missing folder, map.yaml or rig.yaml; a missing
// odometry.csv (or one without samples) when options.require_odometry;
// neither sightings.csv nor
// frames.csv; any reader error (io/yaml_files.h, io/csv_files.h); a
// sighting's or frame's camera that is not in the rig; a frame whose image
// file does not exist (only existence is checked, not the content); an
// initial_pose.csv without exactly one row. Sightings and frames keep the
// file order (per camera non-decreasing stamps, see io/csv_files.h).
Dataset loadDataset(const std::string& dir, const DatasetLoadOptions& options = {});

// Wheel odometry cannot jump: between two samples the robot moves at most
// max(kMaxOdometryStepM, kMaxOdometrySpeedMps * dt) and turns at most
// max(kMaxOdometryStepRad, kMaxOdometryRateRadS * dt) (far above what a
// warehouse vehicle does). A larger step (an odometry reset, a corrupt row)
// would move every estimate with it: throws InputError naming `path`, the
// line of the second sample and the column (x or qz). loadDataset applies it
// to odometry.csv.
constexpr double kMaxOdometryStepM = 0.5, kMaxOdometrySpeedMps = 20.0;
constexpr double kMaxOdometryStepRad = 0.5, kMaxOdometryRateRadS = 20.0;
void checkOdometryContinuity(const std::string& path, const std::vector<StampedPose>& odometry);

}  // namespace visualloc
