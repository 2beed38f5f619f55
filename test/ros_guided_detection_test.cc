// Guided tag search (visualloc_ros/guided_detection.h) against references:
// the pinhole projection written out by hand for the regions, and, on frames
// rendered by the simulator, the detector run on the whole frame: searching
// only the predicted regions (from the true pose) must find the same mapped
// tags with the same corners.
#include <cstdlib>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "guided_detection.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/io/dataset.h"

namespace visualloc_ros {
namespace {

visualloc::CameraModel pinhole() {
  visualloc::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 500.0;
  k.cx = 320.0;
  k.cy = 240.0;
  return visualloc::CameraModel(k);
}

// A tag at (x, y, z) in the camera's optical frame facing the camera (its +z towards -z_camera).
visualloc::MapTag facingTag(int id, const Eigen::Vector3d& p, double size) {
  visualloc::MapTag t;
  t.id = id;
  t.size_m = size;
  // tag x = camera x, tag y = -camera y (up), tag z = -camera z (towards the camera)
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  t.T_map_tag = visualloc::makePose(p, Eigen::Quaterniond(R));
  return t;
}

TEST(GuidedDetection, RegionCoversTheProjectedTagWithItsMargin) {
  visualloc::TagMap map;
  map.add(facingTag(1, Eigen::Vector3d(0.5, 0.2, 4.0), 0.2));
  GuidedDetectionOptions o;
  o.margin_fraction = 0.5;
  o.min_margin_px = 10.0;
  o.position_margin_m = 0.0;
  const auto regions = predictTagRegions(map, pinhole(), visualloc::Pose3::Identity(), o);
  ASSERT_EQ(regions.size(), 1u);
  // By hand: centre u = 320 + 500 * 0.5 / 4 = 382.5, v = 240 + 500 * 0.2 / 4 = 265;
  // half size 500 * 0.1 / 4 = 12.5 px; extent 25 px, margin max(10, 12.5) = 12.5.
  EXPECT_EQ(regions[0].x, static_cast<int>(std::floor(382.5 - 12.5 - 12.5)));
  EXPECT_EQ(regions[0].y, static_cast<int>(std::floor(265.0 - 12.5 - 12.5)));
  EXPECT_EQ(regions[0].x + regions[0].w, static_cast<int>(std::ceil(382.5 + 12.5 + 12.5)));
  EXPECT_EQ(regions[0].y + regions[0].h, static_cast<int>(std::ceil(265.0 + 12.5 + 12.5)));
}

TEST(GuidedDetection, NoRegionForTagsBehindTurnedAwayOrOutside) {
  visualloc::TagMap map;
  map.add(facingTag(1, Eigen::Vector3d(0.0, 0.0, -3.0), 0.2));  // behind the camera
  visualloc::MapTag away = facingTag(2, Eigen::Vector3d(0.0, 0.0, 3.0), 0.2);
  away.T_map_tag.linear() = away.T_map_tag.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).matrix();
  map.add(away);                                                   // seen from behind
  map.add(facingTag(3, Eigen::Vector3d(30.0, 0.0, 3.0), 0.2));    // far outside the image
  EXPECT_TRUE(predictTagRegions(map, pinhole(), visualloc::Pose3::Identity(), {}).empty());
}

TEST(GuidedDetection, OverlappingRegionsMerge) {
  const auto merged = mergeOverlapping({{0, 0, 10, 10}, {5, 5, 10, 10}, {100, 100, 5, 5}, {14, 14, 10, 10}});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].x, 0);
  EXPECT_EQ(merged[0].w, 24);
  EXPECT_EQ(merged[0].h, 24);
  EXPECT_EQ(merged[1].x, 100);
}

TEST(GuidedDetection, FindsWhatTheWholeFrameFindsOnRenderedImages) {
  const std::string dir = std::string(VISUALLOC_ROS_TEST_TMP) + "/guided_ds";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(VISUALLOC_ROS_TEST_TMP);
  const std::string cmd = std::string(VISUALLOC_CLI) + " simulate --scenario warehouse_loop --seed 3 --duration 8 --images --out " +
                          dir + " > " + dir + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "simulator failed: see " << dir << ".log";
  const visualloc::Dataset d = visualloc::loadDataset(dir);
  ASSERT_FALSE(d.frames.empty());
  ASSERT_FALSE(d.groundtruth.empty());
  std::map<visualloc::TimeNs, visualloc::Pose3> truth;
  for (const auto& p : d.groundtruth) truth[p.stamp_ns] = p.pose;

  visualloc::TagDetector detector;
  int frames = 0, mapped_full = 0, mapped_guided = 0;
  double searched_fraction = 0.0, max_diff = 0.0;
  for (std::size_t i = 0; i < d.frames.size(); i += 3) {
    const visualloc::FrameRecord& f = d.frames[i];
    const auto t = truth.lower_bound(f.stamp_ns);  // truth at 50 Hz: within 20 ms
    if (t == truth.end()) continue;
    const int cam = d.rig.indexOf(f.camera);
    const cv::Mat img = cv::imread(dir + "/" + f.path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty());
    const visualloc::ImageView view{img.cols, img.rows, 1, static_cast<int>(img.step), img.data};
    std::map<int, visualloc::TagCornersPx> full;
    for (const auto& det : detector.detect(view)) {
      if (d.map.find(det.family, det.id)) full[det.id] = det.corners_px;
    }
    const auto regions =
        predictTagRegions(d.map, d.rig.cameras[cam].model, t->second * d.rig.cameras[cam].T_base_camera, {});
    std::map<int, visualloc::TagCornersPx> guided;
    for (const PixelRegion& r : regions) {
      searched_fraction += static_cast<double>(r.area()) / (img.cols * img.rows);
      for (const auto& det : detector.detect(view, r.x, r.y, r.w, r.h)) guided[det.id] = det.corners_px;
    }
    ++frames;
    mapped_full += static_cast<int>(full.size());
    for (const auto& [id, corners] : full) {
      const auto g = guided.find(id);
      EXPECT_NE(g, guided.end()) << f.path << ": tag " << id << " found in the whole frame, not in its region";
      if (g == guided.end()) continue;
      ++mapped_guided;
      // The crop changes libapriltag's threshold tiles a little: the corners
      // may move, but far less than the corner noise (0.2-0.3 px).
      for (int k = 0; k < 4; ++k) {
        const double diff = (g->second[k] - corners[k]).norm();
        max_diff = std::max(max_diff, diff);
        EXPECT_LT(diff, 0.15) << f.path << " tag " << id;
      }
    }
  }
  std::printf("%d frames: %d mapped tags in whole frames, %d found guided (corners within %.3f px); %.1f %% of the "
              "pixels searched\n", frames, mapped_full, mapped_guided, max_diff,
              100.0 * searched_fraction / std::max(frames, 1));
  EXPECT_GT(mapped_full, 10);
  EXPECT_LT(searched_fraction / frames, 0.35) << "the regions should be a small part of the image";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace visualloc_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
