// The CSV files of a dataset (doc/formats.md, "File formats"), strict.
//
// Readers throw InputError naming the file, the 1-based line and the column
// (InputError::key() is the column name) on: a missing or wrong header, a
// wrong column count, a non-numeric or non-finite number, trailing junk in a
// field, a non-integer or out-of-range stamp (int64, parsed exactly), a
// non-unit quaternion (|q| outside 1 +- 1e-3), stamps that go backwards
// (poses must be strictly increasing; sightings and frames must not decrease
// *per camera*: cameras are unsynchronized and a log interleaves them as
// images arrive, so a row may be older than the previous row of another
// camera; the real tagslam-stereo log does this), an invalid camera or
// family name (empty, whitespace, , " ' / \ #), a negative tag id, an empty
// line between rows. Tolerated: CRLF line endings, a UTF-8 BOM, spaces around
// fields, empty lines at the end. An empty file (no header) is an error; a
// header alone is an empty list. Quaternions are returned normalized.
// read*Csv(path) read the file (InputError if it is missing or not a regular
// file); parse*Csv(text, source_name) read the same format from text, errors
// calling it `source_name` (e.g. a path).
// Writers write atomically (io/atomic_file.h) with the fewest digits that
// read back bit-exact, and throw InputError (file, no line) rather than write
// a file the reader would reject (NaN, bad names, stamp order).
#pragma once

#include <string>
#include <vector>

#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/core/time.h"

namespace visualloc {

// Sighting (core/sighting.h): stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y
std::vector<Sighting> readSightingsCsv(const std::string& path);
std::vector<Sighting> parseSightingsCsv(const std::string& text, const std::string& source_name);
void writeSightingsCsv(const std::string& path, const std::vector<Sighting>& sightings);

// StampedPose (core/stamped_pose.h): stamp_ns,x,y,z,qx,qy,qz,qw[,extra...].
// Extra columns after these are allowed (estimates.csv); if the pointers are given they receive the extra
// column names and, per row, the extra values (numbers).
std::vector<StampedPose> readPosesCsv(const std::string& path,
                                      std::vector<std::string>* extra_names = nullptr,
                                      std::vector<std::vector<double>>* extra_values = nullptr);
std::vector<StampedPose> parsePosesCsv(const std::string& text, const std::string& source_name,
                                       std::vector<std::string>* extra_names = nullptr,
                                       std::vector<std::vector<double>>* extra_values = nullptr);
// extra_values, if not empty, has one row per pose with extra_names.size() values.
void writePosesCsv(const std::string& path, const std::vector<StampedPose>& poses,
                   const std::vector<std::string>& extra_names = {},
                   const std::vector<std::vector<double>>& extra_values = {});

// frames.csv: stamp_ns,camera,path (path relative to the dataset folder, or
// absolute). At most one image per (stamp, camera).
struct FrameRecord {
  TimeNs stamp_ns = 0;
  std::string camera;
  std::string path;
};
std::vector<FrameRecord> readFramesCsv(const std::string& path);
std::vector<FrameRecord> parseFramesCsv(const std::string& text, const std::string& source_name);
void writeFramesCsv(const std::string& path, const std::vector<FrameRecord>& frames);

}  // namespace visualloc
