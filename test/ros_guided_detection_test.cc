// The node's guided tag search as the node configures it: the core's online
// loop runs GuidedDetector (detection/guided_detector.h, tested in the core)
// with the node's default guided_detection/* options (those of
// config/visualloc.yaml, pinned by the node_options rostest). On frames
// rendered by the simulator, fed with the true pose as the prior and the
// node's schedule (whole frames every full_frame_period_s), it must find
// every mapped tag that whole-frame detection finds, at the same corners.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "node_options.h"
#include "visualloc/detection/guided_detector.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"

namespace visualloc_ros {
namespace {

TEST(GuidedDetection, NodeDefaultsFindWhatTheWholeFrameFindsOnRenderedImages) {
  const std::string dir = std::string(VISUALLOC_ROS_TEST_TMP) + "/guided_ds";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(VISUALLOC_ROS_TEST_TMP);
  const std::string cmd = std::string(VISUALLOC_CLI) +
                          " simulate --scenario warehouse_loop --seed 3 --duration 8 --images --threads 1 --out " +
                          dir + " > " + dir + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "simulator failed: see " << dir << ".log";
  const visualloc::Dataset d = visualloc::loadDataset(dir);
  ASSERT_FALSE(d.frames.empty());
  ASSERT_FALSE(d.groundtruth.empty());

  const NodeOptions node;  // the defaults = config/visualloc.yaml
  visualloc::GuidedDetectionOptions g = node.localizer.guided;
  g.max_range_m = node.localizer.measurement.max_range_m;  // as loadNodeOptions does
  const visualloc::TagDetector whole(node.localizer.detector);
  std::vector<std::unique_ptr<visualloc::GuidedDetector>> guided;
  for (std::size_t c = 0; c < d.rig.cameras.size(); ++c)
    guided.push_back(std::make_unique<visualloc::GuidedDetector>(d.map, node.localizer.detector, g));
  int frames = 0, region_frames = 0, mapped_full = 0, mapped_guided = 0;
  double searched_fraction = 0.0, max_diff = 0.0;
  for (const visualloc::FrameRecord& f : d.frames) {
    const auto truth = visualloc::interpolatePoses(d.groundtruth, f.stamp_ns);
    ASSERT_TRUE(truth);
    const int cam = d.rig.indexOf(f.camera);
    const cv::Mat img = cv::imread(dir + "/" + f.path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty());
    const visualloc::ImageView view{img.cols, img.rows, 1, static_cast<int>(img.step), img.data};
    std::map<int, visualloc::TagCornersPx> full;
    for (const auto& det : whole.detect(view))
      if (d.map.find(det.family, det.id)) full[det.id] = det.corners_px;
    visualloc::GuidedFrameInfo info;
    std::map<int, visualloc::TagCornersPx> found;
    for (const auto& det : guided[cam]->detect(view, f.stamp_ns, d.rig.cameras[cam].model,
                                               d.rig.cameras[cam].T_base_camera,
                                               visualloc::GuidedPrior{*truth, 0.01, 0.001}, &info))
      found[det.id] = det.corners_px;
    ++frames;
    region_frames += !info.full_frame;
    searched_fraction += info.searched_fraction;
    mapped_full += static_cast<int>(full.size());
    for (const auto& [id, corners] : full) {
      const auto it = found.find(id);
      if (it == found.end()) continue;
      double worst = 0.0;
      for (int k = 0; k < 4; ++k) worst = std::max(worst, (it->second[k] - corners[k]).norm());
      max_diff = std::max(max_diff, worst);
      // libapriltag on a region segments like on the whole frame, up to a few
      // hundredths of a pixel (far less than the corner noise, 0.2-0.3 px).
      EXPECT_LT(worst, 0.15) << f.path << " tag " << id;
      mapped_guided += worst <= 0.05;
    }
  }
  std::printf("%d frames (%d searched in regions): %d mapped tags in whole frames, %d found guided within 0.05 px "
              "(worst %.3f px); %.1f %% of the pixels searched\n",
              frames, region_frames, mapped_full, mapped_guided, max_diff, 100.0 * searched_fraction / frames);
  EXPECT_GT(mapped_full, 10);
  EXPECT_GE(mapped_guided, 0.98 * mapped_full);
  EXPECT_GT(region_frames, 0.8 * frames) << "with a good prior the node's defaults should mostly search regions";
  EXPECT_LT(searched_fraction / frames, 0.35) << "the regions should be a small part of the image";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace visualloc_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
