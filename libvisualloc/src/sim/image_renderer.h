// Rendering simulated camera images (internal to the sim module; OpenCV).
//
// Each visible tag (sim/visibility.h, the same rules as the sightings) is
// drawn through the camera model INCLUDING its distortion, by inverse
// mapping: for every output pixel near the tag, the undistorted ray
// (precomputed per camera at the pixel corners) is intersected with the tag
// plane and libapriltag's own bitmap of the tag (apriltag_to_image) is
// sampled there, with a white quiet zone around it; pixels on an edge are
// supersampled n x n. Then: motion blur along the image motion of the tag
// during the exposure, partial occlusion of some tags, uneven lighting and
// sensor noise over a textured background precomputed per camera.
//
// Pixels: the centre of pixel (0,0) is at (0,0) (doc/formats.md); pixel (i,j)
// covers [i-0.5, i+0.5] x [j-0.5, j+0.5]. Output: 8-bit grey, camera size.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/random.h"
#include "visualloc/camera/camera_model.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/transform.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/world.h"

namespace visualloc {

struct RenderOptions {
  VisibilityRules visibility;     // which tags are drawn
  const World* world = nullptr;   // occluders for the visibility test; null = none
  double sensor_noise_grey = 2.5;
  double lighting_variation = 0.25;
  double occlusion_probability = 0.0;  // per drawn tag: a bar covers part of it
  int supersampling = 8;  // n x n samples in pixels on an edge: coverage error <= 1/(2n) px
  // Motion blur: the camera's pose when the shutter opens and closes.
  std::optional<Pose3> T_map_camera_open, T_map_camera_close;
  // Flat tag patterns pasted at these corners (false-positive decodes).
  std::vector<Sighting> spurious;
  std::uint64_t background_seed = 7;  // the texture (fixed per camera)
};

RenderOptions renderOptionsFromScenario(const Scenario& s);

// How many codes libapriltag's family `family` has (ids 0 .. n-1); 0 for a
// family the renderer cannot draw (tag36h11, tag25h9, tag16h5, tagStandard41h12).
int tagFamilyCodeCount(const std::string& family);

// Renders one image. Builds the per-camera tables each call (tens of ms);
// use CameraImageRenderer for many frames.
cv::Mat renderCameraImage(const CameraModel& camera, const Pose3& T_map_camera, const TagMap& tags,
                          const RenderOptions& options, sim_internal::Rng& rng);

// The per-camera tables (undistorted rays at the pixel corners, background
// variants, a noise buffer) built once; render() is const and thread-safe.
class CameraImageRenderer {
 public:
  CameraImageRenderer(const CameraModel& camera, std::uint64_t background_seed);
  ~CameraImageRenderer();
  cv::Mat render(const Pose3& T_map_camera, const TagMap& tags, const RenderOptions& options,
                 sim_internal::Rng& rng) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace visualloc
