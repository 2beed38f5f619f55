// Internal: renders AprilTags with known poses into a camera image, for
// tests of detection and pose (not the project's simulator).
//
// Inverse mapping: for each output pixel (several sub-samples per pixel, box
// filtered), undistort through the camera model -> ray in the optical frame
// -> intersect each tag's plane -> sample libapriltag's own bitmap of the tag
// (apriltag_to_image) at that point. The undistortion is exact (OpenCV) at the
// pixel corners and bilinear inside a pixel; no interpolation of the bitmap,
// so edges are as sharp as the sub-sampling. Straight tag edges come out
// curved under distortion, as in a real lens.
// Pixel convention: the centre of pixel (u, v) is at (u, v) (doc/formats.md).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "visualloc/camera/camera_model.h"
#include "visualloc/core/transform.h"

namespace visualloc::synthetic {

struct SyntheticTag {
  std::string family = "tag36h11";
  int id = 0;
  double size_m = 0.2;                     // black-border edge [m] (doc/formats.md)
  Pose3 T_camera_tag = Pose3::Identity();  // tag frame in the optical frame
};

struct RenderOptions {
  int background = 128;      // grey level away from the tags, 0..255
  double quiet_zone_cells = 2.0;  // white margin around each tag bitmap, in tag cells
  int supersample = 4;       // sub-samples per pixel along each axis (>= 1)
  double noise_sigma = 0.0;  // additive Gaussian noise [grey levels]
  unsigned seed = 1;         // of the noise
};

// A CV_8UC1 image of the camera's size. Only the front face of a tag is
// drawn (rays hitting it from behind see the background). Throws InputError on
// an unknown family, an id out of the family's range or a bad option.
cv::Mat renderTags(const CameraModel& camera, const std::vector<SyntheticTag>& tags,
                   const RenderOptions& options = {});

// The cell counts of a family: width_at_border (the black square, spanning
// size_m) and total_width (the whole bitmap apriltag_to_image returns).
void familyGeometry(const std::string& family, int* width_at_border, int* total_width);

}  // namespace visualloc::synthetic
