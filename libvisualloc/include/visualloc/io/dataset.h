// A dataset folder (design.md): map.yaml, rig.yaml, odometry.csv, optionally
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

}  // namespace visualloc
