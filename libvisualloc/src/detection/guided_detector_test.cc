// Guided detection (detection/guided_detector.h) against independent
// references: the pinhole projection written out by hand for the regions, a
// brute-force range search for the tag grid, and, on frames rendered by the
// simulator, libapriltag run on the whole frame: the guided search must find
// the same tags with the same corners. Correctness only; its speed is
// `visualloc bench localize`'s business.
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "visualloc/core/error.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/detection/guided_detector.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

CameraModel pinhole() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 500.0;
  k.cx = 320.0;
  k.cy = 240.0;
  return CameraModel(k);
}

// A tag at p in the camera's optical frame (= the map here) facing the camera:
// tag x = camera x, tag y = -camera y (up), tag z = -camera z (towards the camera).
MapTag facingTag(int id, const Eigen::Vector3d& p, double size) {
  MapTag t;
  t.id = id;
  t.size_m = size;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  t.T_map_tag = makePose(p, Eigen::Quaterniond(R));
  return t;
}

TEST(GuidedRegions, CoverTheProjectedTagWithItsMargin) {
  TagMap map;
  map.add(facingTag(1, Eigen::Vector3d(0.5, 0.2, 4.0), 0.2));
  GuidedDetectionOptions o;
  o.margin_fraction = 0.5;
  o.min_margin_px = 10.0;
  o.position_margin_m = 0.0;
  const auto regions = predictTagRegions(map, pinhole(), Pose3::Identity(), o);
  ASSERT_EQ(regions.size(), 1u);
  // By hand: centre u = 320 + 500 * 0.5 / 4 = 382.5, v = 240 + 500 * 0.2 / 4 = 265;
  // half size 500 * 0.1 / 4 = 12.5 px; extent 25 px, margin max(10, 12.5) = 12.5.
  EXPECT_EQ(regions[0].x, static_cast<int>(std::floor(382.5 - 12.5 - 12.5)));
  EXPECT_EQ(regions[0].y, static_cast<int>(std::floor(265.0 - 12.5 - 12.5)));
  EXPECT_EQ(regions[0].x + regions[0].w, static_cast<int>(std::ceil(382.5 + 12.5 + 12.5)));
  EXPECT_EQ(regions[0].y + regions[0].h, static_cast<int>(std::ceil(265.0 + 12.5 + 12.5)));
}

TEST(GuidedRegions, GrowWithThePriorsUncertainty) {
  TagMap map;
  map.add(facingTag(1, Eigen::Vector3d(0.0, 0.0, 5.0), 0.2));
  GuidedDetectionOptions o;
  o.margin_fraction = 0.0;
  o.min_margin_px = 0.0;
  o.position_margin_m = 0.05;
  o.n_sigma = 3.0;
  // A level camera (its y axis down the map's z): a heading error turns the
  // view about the image's vertical. The tag was placed in the camera frame.
  Pose3 level = Pose3::Identity();
  level.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  TagMap level_map;
  MapTag t = map.tags()[0];
  t.T_map_tag = level * t.T_map_tag;
  level_map.add(t);
  // By hand: half size 500 * 0.1 / 5 = 10 px around (320, 240); margin
  // 500 * (0.05 + 3 * 0.1) / 5 + 500 * 3 * 0.01 = 35 + 15 = 50 px.
  const auto r = predictTagRegions(level_map, pinhole(), level, o, 0.1, 0.01);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].x, 320 - 10 - 50);
  EXPECT_EQ(r[0].y, 240 - 10 - 50);
  EXPECT_EQ(r[0].w, 2 * 60);
  EXPECT_EQ(r[0].h, 2 * 60);
}

TEST(GuidedRegions, NoneForTagsBehindTurnedAwayOutsideTooFarOrTooSmall) {
  TagMap map;
  map.add(facingTag(1, Eigen::Vector3d(0.0, 0.0, -3.0), 0.2));  // behind the camera
  MapTag away = facingTag(2, Eigen::Vector3d(0.0, 0.0, 3.0), 0.2);
  away.T_map_tag.linear() = away.T_map_tag.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).matrix();
  map.add(away);                                                  // seen from behind
  map.add(facingTag(3, Eigen::Vector3d(30.0, 0.0, 3.0), 0.2));   // far outside the image
  map.add(facingTag(4, Eigen::Vector3d(0.0, 0.0, 16.0), 0.4));   // beyond max_range_m (15 m)
  map.add(facingTag(5, Eigen::Vector3d(0.0, 0.0, 10.0), 0.2));   // 500 * 0.2 / 10 = 10 px < min_tag_px
  EXPECT_TRUE(predictTagRegions(map, pinhole(), Pose3::Identity(), {}).empty());
}

TEST(GuidedRegions, OverlappingRegionsMerge) {
  std::vector<PixelRegion> r{{0, 0, 10, 10}, {5, 5, 10, 10}, {100, 100, 5, 5}, {14, 14, 10, 10}};
  mergeOverlapping(&r);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].x, 0);
  EXPECT_EQ(r[0].w, 24);
  EXPECT_EQ(r[0].h, 24);
  EXPECT_EQ(r[1].x, 100);
}

TEST(TagGrid, FindsEveryTagInRangeLikeABruteForceSearch) {
  TagMap map;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  for (int i = 0; i < 5000; ++i) {
    const double y = u(rng);  // (one by one, y first: argument order is unspecified)
    const double x = u(rng);
    map.add(facingTag(i, Eigen::Vector3d(x, y, 1.5), 0.2));
  }
  const TagGrid grid(map, 5.0);
  std::vector<std::size_t> got;
  for (int q = 0; q < 50; ++q) {
    const double x = u(rng), y = u(rng);
    grid.query(x, y, 15.0, &got);
    const std::set<std::size_t> got_set(got.begin(), got.end());
    EXPECT_EQ(got_set.size(), got.size()) << "a tag returned twice";
    std::size_t in_range = 0;
    for (std::size_t i = 0; i < map.size(); ++i) {
      const Eigen::Vector3d p = map.tags()[i].T_map_tag.translation();
      if (std::hypot(p.x() - x, p.y() - y) <= 15.0) {
        ++in_range;
        EXPECT_TRUE(got_set.count(i)) << "tag " << i << " in range but not returned";
      }
    }
    // A superset, but a tight one: cells meeting the disc, not the whole map.
    EXPECT_LT(got.size(), 3 * in_range + 20);
  }
}

// A range wider than the map (a user's max_range_m of 1e9 m) must neither
// hang (walking 1e16 empty cells) nor miss tags; far-off and negative
// coordinates must land in their own cells.
TEST(TagGrid, HugeRadiusAndFarCoordinatesStillMatchABruteForceSearch) {
  TagMap map;
  map.add(facingTag(0, Eigen::Vector3d(-12.0, -7.0, 1.5), 0.2));
  map.add(facingTag(1, Eigen::Vector3d(3.0, 4.0, 1.5), 0.2));
  map.add(facingTag(2, Eigen::Vector3d(-4.0e6, 2.0e6, 1.5), 0.2));
  const TagGrid grid(map, 5.0);
  std::vector<std::size_t> got;
  grid.query(0.0, 0.0, 1.0e9, &got);
  EXPECT_EQ(std::set<std::size_t>(got.begin(), got.end()), (std::set<std::size_t>{0, 1, 2}));
  grid.query(-10.0, -10.0, 5.0, &got);
  EXPECT_EQ(std::set<std::size_t>(got.begin(), got.end()), (std::set<std::size_t>{0}));
  grid.query(-4.0e6, 2.0e6, 1.0, &got);
  EXPECT_EQ(std::set<std::size_t>(got.begin(), got.end()), (std::set<std::size_t>{2}));
  grid.query(std::nan(""), 0.0, 10.0, &got);
  EXPECT_TRUE(got.empty());
}

TEST(GuidedDetectorOptions, RejectsBadValuesNamingTheKey) {
  TagMap map;
  GuidedDetectionOptions o;
  o.max_sigma_m = 0.0;
  try {
    GuidedDetector g(map, {}, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_sigma_m"), std::string::npos) << e.what();
  }
  o = {};
  o.full_frame_period_s = -1.0;
  EXPECT_THROW(GuidedDetector(map, {}, o), InputError);
}

// A short warehouse_loop with rendered images, written once for the tests below.
class GuidedOnRenderedImages : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (fs::path(VISUALLOC_TEST_TMP) / "guided_detector_ds").string();
    fs::remove_all(dir_);
    SimulationOptions sim;
    sim.seed = 3;
    sim.duration_s = 10.0;
    const SimulatedRun run = simulate(loadScenario(resolveScenarioPath("warehouse_loop")), sim);
    DatasetWriteOptions w;
    w.images = true;
    w.threads = 1;
    writeSimulatedDataset(run, dir_, w);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string dir_;
};
std::string GuidedOnRenderedImages::dir_;

// From the true pose, the regions hold every tag a whole-frame detection
// finds, at the same corners: the ROI path keeps libapriltag's tile grid. Not
// always to the bit: where a tag's white quiet zone is connected only through
// pixels outside its region (a partly occluded or badly lit tag), libapriltag
// segments it differently and a corner may move by a few hundredths of a
// pixel (measured: at most 0.07 px; the corner noise is 0.2-0.3 px).
TEST_F(GuidedOnRenderedImages, SameTagsAndCornersAsTheWholeFrame) {
  const Dataset d = loadDataset(dir_);
  ASSERT_FALSE(d.frames.empty());
  DetectorOptions det;
  const TagDetector whole(det);
  GuidedDetectionOptions o;
  o.full_frame_period_s = 1e9;  // after the first image, regions only
  o.retry_full_frame_s = 1e9;
  o.min_tag_px = 0.0;           // every mapped tag is searched: compare with all that the whole frame finds
  std::vector<std::unique_ptr<GuidedDetector>> guided;
  for (std::size_t c = 0; c < d.rig.cameras.size(); ++c)
    guided.push_back(std::make_unique<GuidedDetector>(d.map, det, o));
  int frames = 0, guided_frames = 0, found_whole = 0, found_guided = 0, n_corners = 0, corners_same = 0;
  double searched = 0.0, worst_px = 0.0;
  for (const FrameRecord& f : d.frames) {
    const auto truth = interpolatePoses(d.groundtruth, f.stamp_ns);
    ASSERT_TRUE(truth);
    const int cam = d.rig.indexOf(f.camera);
    const cv::Mat img = cv::imread(d.dir + "/" + f.path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << f.path;
    const ImageView view{img.cols, img.rows, 1, static_cast<int>(img.step), img.data};
    std::map<int, TagCornersPx> ref;
    for (const auto& t : whole.detect(view))
      if (d.map.find(t.family, t.id)) ref[t.id] = t.corners_px;
    GuidedPrior prior{*truth, 0.0, 0.0};
    GuidedFrameInfo info;
    std::map<int, TagCornersPx> got;
    for (const auto& t : guided[cam]->detect(view, f.stamp_ns, d.rig.cameras[cam].model,
                                             d.rig.cameras[cam].T_base_camera, prior, &info))
      got[t.id] = t.corners_px;
    ++frames;
    if (info.full_frame) continue;  // each camera's first image
    ++guided_frames;
    searched += info.searched_fraction;
    for (const auto& [id, corners] : ref) {
      ++found_whole;
      const auto g = got.find(id);
      EXPECT_NE(g, got.end()) << f.path << ": tag " << id << " found in the whole frame, not guided";
      if (g == got.end()) continue;
      ++found_guided;
      for (int k = 0; k < kTagCorners; ++k) {
        const double diff = (g->second[k] - corners[k]).norm();
        worst_px = std::max(worst_px, diff);
        ++n_corners;
        corners_same += diff <= 0.05;
        EXPECT_LT(diff, 0.15) << f.path << " tag " << id << " corner " << k;
      }
    }
    for (const auto& [id, corners] : got) EXPECT_TRUE(ref.count(id)) << f.path << ": tag " << id << " only guided";
  }
  std::printf("%d frames (%d guided): %d mapped tags in whole frames, %d found guided, corners within %.4f px; "
              "%.1f %% of the pixels searched\n",
              frames, guided_frames, found_whole, found_guided, worst_px, 100.0 * searched / std::max(guided_frames, 1));
  EXPECT_GE(corners_same, 0.99 * n_corners) << "corners within 0.05 px of the whole frame's";
  EXPECT_GT(guided_frames, frames / 2);
  EXPECT_GT(found_whole, 50);
  EXPECT_LT(searched / guided_frames, 0.35) << "the regions should be a small part of the image";
}

// The localizer's own guided path (its predicted pose, its schedule) against
// whole-frame detection of the same images in the same replay: it keeps the
// whole frame's detections (same image, id, corners within 0.05 px) and
// localizes as well.
TEST_F(GuidedOnRenderedImages, LocalizerKeepsTheWholeFramesDetections) {
  const Dataset d = loadDataset(dir_);
  std::vector<ReplayVariant> v(2);
  v[0].options.detection = DetectionMode::kFull;
  v[1].options.detection = DetectionMode::kGuided;
  const std::vector<ReplayResult> r = replayDataset(d, v);
  std::map<std::tuple<TimeNs, std::string, int>, TagCornersPx> guided;
  for (const Sighting& s : r[1].detected) guided[{s.stamp_ns, s.camera, s.tag_id}] = s.corners_px;
  int n = 0, kept = 0;
  for (const Sighting& s : r[0].detected) {
    ++n;
    const auto g = guided.find({s.stamp_ns, s.camera, s.tag_id});
    if (g == guided.end()) continue;
    double worst = 0.0;
    for (int k = 0; k < kTagCorners; ++k) worst = std::max(worst, (g->second[k] - s.corners_px[k]).norm());
    kept += worst <= 0.05;
  }
  double guided_frames = 0;
  for (double f : r[1].searched_fraction) guided_frames += f < 1.0;
  std::printf("whole frames: %d detections; guided kept %d (%.1f %%), %.0f of %zu images searched in regions\n", n,
              kept, 100.0 * kept / std::max(n, 1), guided_frames, r[1].searched_fraction.size());
  for (const auto& [why, count] : r[1].searches) std::printf("  %s: %ld images\n", why.c_str(), count);
  ASSERT_GT(n, 100);
  EXPECT_GE(kept, 0.98 * n);
  // Once localized (not lost, not uncertain), mostly regions.
  auto count = [&](const char* why) { return r[1].searches.count(why) ? r[1].searches.at(why) : 0L; };
  const double localized = static_cast<double>(r[1].searched_fraction.size() - count("lost") - count("uncertain"));
  EXPECT_GT(count("guided"), 0.8 * localized) << "guided should mostly search regions once localized";
  const TrajectoryMetrics full = evaluateTrajectory(d.groundtruth, r[0].estimates);
  const TrajectoryMetrics g = evaluateTrajectory(d.groundtruth, r[1].estimates);
  EXPECT_LT(g.pos_rmse_m, 1.2 * full.pos_rmse_m + 0.002) << "full " << full.pos_rmse_m << " m";
}

}  // namespace
}  // namespace visualloc
