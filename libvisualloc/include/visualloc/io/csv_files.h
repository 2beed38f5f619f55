// The CSV files of a dataset (design.md, "File formats"), strict.
//
// Readers throw InputError naming the file, the 1-based line and the column
// on: a missing or wrong header, a wrong column count, a non-numeric or
// non-finite number, a non-unit quaternion (|q| outside 1 +- 1e-3), stamps
// that go backwards (poses must be strictly increasing; sightings
// non-decreasing). An empty file (no header) is an error; a header alone is
// an empty list. Writers write atomically (io/atomic_file.h).
#pragma once

#include <string>
#include <vector>

#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/time.h"
#include "visualloc/core/transform.h"

namespace visualloc {

// One tag seen by one camera at one image stamp; corners in raw pixels of
// that camera (distorted), design.md order and pixel convention.
struct Sighting {
  TimeNs stamp_ns = 0;
  std::string camera;
  std::string family = "tag36h11";
  int tag_id = 0;
  TagCornersPx corners_px;
};

// stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y
std::vector<Sighting> readSightingsCsv(const std::string& path);
void writeSightingsCsv(const std::string& path, const std::vector<Sighting>& sightings);

struct StampedPose {
  TimeNs stamp_ns = 0;
  Pose3 pose = Pose3::Identity();
};

// stamp_ns,x,y,z,qx,qy,qz,qw[,extra...]. Extra columns after these are
// allowed (estimates.csv); if the pointers are given they receive the extra
// column names and, per row, the extra values (numbers).
std::vector<StampedPose> readPosesCsv(const std::string& path,
                                      std::vector<std::string>* extra_names = nullptr,
                                      std::vector<std::vector<double>>* extra_values = nullptr);
// extra_values, if not empty, has one row per pose with extra_names.size() values.
void writePosesCsv(const std::string& path, const std::vector<StampedPose>& poses,
                   const std::vector<std::string>& extra_names = {},
                   const std::vector<std::vector<double>>& extra_values = {});

// frames.csv: stamp_ns,camera,path (path relative to the dataset folder).
struct FrameRecord {
  TimeNs stamp_ns = 0;
  std::string camera;
  std::string path;
};
std::vector<FrameRecord> readFramesCsv(const std::string& path);
void writeFramesCsv(const std::string& path, const std::vector<FrameRecord>& frames);

}  // namespace visualloc
