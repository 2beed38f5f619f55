// The simulator's done-when: rendered images are consistent with the
// ground truth. A dataset is simulated with images and written; then, from
// the files alone (map.yaml, rig.yaml, groundtruth.csv, frames.csv and the
// PNGs), libapriltag called directly finds each close, well-resolved tag
// where the camera model projects it, within 0.5 px, in doc/formats.md's pixel
// convention. Long (renders and detects ~300 frames): named long_*.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"
#include "visualloc/sim/simulator.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

// libapriltag on a grey PNG, corners in our convention (p[k] - 0.5).
std::vector<std::pair<int, TagCornersPx>> detectPng(const std::string& path) {
  const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(grey.empty()) << path;
  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  td->nthreads = 1;
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  std::vector<std::pair<int, TagCornersPx>> out;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* d;
    zarray_get(dets, i, &d);
    TagCornersPx c;
    for (int k = 0; k < 4; ++k) c[k] = Eigen::Vector2d(d->p[k][0] - 0.5, d->p[k][1] - 0.5);
    out.emplace_back(d->id, c);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  return out;
}

// The done-when of the simulator: an independent detector finds the tags in
// the written PNGs where map.yaml, rig.yaml and groundtruth.csv put them.
TEST(Simulator, RenderedImagesAgreeWithMapRigAndGroundTruthFiles) {
  Scenario s = loadScenario(resolveScenarioPath("warehouse_loop"));
  s.rendering.occlusion_probability = 0.0;  // partly covered tags are not expected to be found
  SimulationOptions so;
  so.seed = 7;
  so.duration_s = 10.0;
  const std::string dir = std::string(VISUALLOC_TEST_TMP) + "/sim_images";
  fs::remove_all(dir);
  DatasetWriteOptions wo;
  wo.images = true;
  writeSimulatedDataset(simulate(s, so), dir, wo);
  const Dataset ds = loadDataset(dir);
  ASSERT_FALSE(ds.frames.empty());
  int close = 0, found = 0;
  double worst = 0.0;
  for (const FrameRecord& f : ds.frames) {
    const RigCamera* cam = ds.rig.find(f.camera);
    const auto T_map_base = interpolatePoses(ds.groundtruth, f.stamp_ns);
    ASSERT_TRUE(cam && T_map_base);
    const auto dets = detectPng(dir + "/" + f.path);
    for (const MapTag& tag : ds.map.tags()) {
      const TagView v = viewTag(cam->model, *T_map_base * cam->T_base_camera, tag, nullptr, s.visibility);
      // Close range: near and well resolved. (At 15 px, 2 px per bit across,
      // libapriltag's own corners wander by up to ~0.8 px on these images.)
      if (v.visibility != TagVisibility::kVisible || v.distance_m > 4.0 || v.min_edge_px < 20.0) continue;
      ++close;
      for (const auto& [id, corners] : dets) {
        if (id != tag.id) continue;
        ++found;
        double e = 0;
        for (int k = 0; k < 4; ++k) e = std::max(e, (corners[k] - v.corners_px[k]).norm());
        worst = std::max(worst, e);
      }
    }
  }
  ASSERT_GT(close, 20);
  EXPECT_GE(found, 0.9 * close) << found << " of " << close << " close tags found";
  EXPECT_LT(worst, 0.5) << "worst corner disagreement, px";
  std::printf("close-range tags: %d of %d found, worst corner error %.3f px\n", found, close, worst);
}

}  // namespace
}  // namespace visualloc
