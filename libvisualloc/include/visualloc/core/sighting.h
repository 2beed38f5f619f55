// The domain type of a tag sighting: what the detector produces, what a
// sightings log stores (io/csv_files.h reads and writes it as sightings.csv),
// what the calibration, the survey and the localizer consume.
#pragma once

#include <string>

#include "visualloc/core/tag_geometry.h"
#include "visualloc/core/time.h"

namespace visualloc {

// One tag seen by one camera at one image stamp; corners in raw pixels of
// that camera (distorted), doc/formats.md order and pixel convention.
struct Sighting {
  TimeNs stamp_ns = 0;           // the image's stamp [ns]
  std::string camera;            // the camera's name in the rig
  std::string family = "tag36h11";
  int tag_id = 0;
  TagCornersPx corners_px;       // raw (distorted) pixels of `camera`
};

}  // namespace visualloc
