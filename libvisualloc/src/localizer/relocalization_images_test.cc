// Relocalization from images is as fast as from sightings: the robot of
// scenarios/kidnapped.yaml carried 5 m away (here at 20 s, so that 30 s of
// images suffice; seed 4242), localized by `visualloc localize` with guided
// detection (the default) from the rendered images and, on the same run,
// from the simulator's sightings (every visible tag, no detector). Measured
// from the first mapped tag in view after the kidnap (the simulator's
// sightings) to when the estimate is back under 10 cm of the truth for good.
// While the filter rejects several-tag measurements in a row (relocalizing),
// the localizer searches whole frames (Localizer::predict): without that,
// the guided search looks where the lost prediction says, and recovery took
// 3.6 s here instead of 1.1 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "testing/cli_runner.h"
#include "visualloc/core/transform.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
const std::string kDir = std::string(VISUALLOC_TEST_TMP) + "/relocalization_images";
constexpr double kKidnapS = 20.0;

// When the estimates of `est_path` come back under 10 cm of the truth for
// good, after `after` (-1: never).
TimeNs backUnder10cm(const std::vector<StampedPose>& truth, const std::string& est_path, TimeNs after) {
  TimeNs back = -1;
  for (const StampedPose& e : readPosesCsv(est_path)) {
    if (e.stamp_ns < after) continue;
    const auto it = std::lower_bound(truth.begin(), truth.end(), e.stamp_ns,
                                     [](const StampedPose& p, TimeNs s) { return p.stamp_ns < s; });
    if (it == truth.begin() || it == truth.end()) continue;
    const double s = double(e.stamp_ns - (it - 1)->stamp_ns) / double(it->stamp_ns - (it - 1)->stamp_ns);
    const Pose2 t = toPose2(interpolate((it - 1)->pose, it->pose, s)), p = toPose2(e.pose);
    if (std::hypot(p.x - t.x, p.y - t.y) >= 0.10) back = -1;
    else if (back < 0) back = e.stamp_ns;
  }
  return back;
}

TEST(RelocalizationFromImages, AfterAKidnapAsFastAsFromSightings) {
  fs::remove_all(kDir);
  fs::create_directories(kDir);
  const std::string scenario = kDir + "/kidnapped_at_20s.yaml";
  std::ofstream(scenario) << "extends: kidnapped\n"
                             "description: kidnapped.yaml, carried away at 20 s\n"
                             "events:\n  kidnap:\n    at: "
                          << kKidnapS << "\n    distance: 5.0\n";
  const std::string data = kDir + "/data";
  const testing::ToolRun sim = testing::runTool(
      {"simulate", "--scenario", scenario, "--seed", "4242", "--duration", "30", "--images", "--out", data},
      kDir + "/simulate", 600.0);
  ASSERT_TRUE(sim.exitedWith(0)) << sim.describe() << "\n" << sim.err;
  for (const char* how : {"images", "sightings"}) {
    std::vector<std::string> args = {"localize", data, "--out", kDir + "/" + how + ".csv"};
    if (std::string(how) == "sightings") args.push_back("--from-sightings");
    const testing::ToolRun r = testing::runTool(args, kDir + "/localize_" + how, 600.0);
    ASSERT_TRUE(r.exitedWith(0)) << how << ": " << r.describe() << "\n" << r.err;
  }
  const std::vector<StampedPose> truth = readPosesCsv(data + "/groundtruth.csv");
  ASSERT_FALSE(truth.empty());
  const TimeNs kidnap = truth.front().stamp_ns + secondsToNs(kKidnapS);
  const TagMap map = loadTagMap(data + "/map.yaml");
  TimeNs seen = -1;
  for (const Sighting& s : readSightingsCsv(data + "/sightings.csv")) {
    if (s.stamp_ns > kidnap && map.find(s.family, s.tag_id) && (seen < 0 || s.stamp_ns < seen)) seen = s.stamp_ns;
  }
  ASSERT_GT(seen, 0) << "no mapped tag in view after the kidnap";
  const TimeNs images = backUnder10cm(truth, kDir + "/images.csv", kidnap);
  const TimeNs sightings = backUnder10cm(truth, kDir + "/sightings.csv", kidnap);
  ASSERT_GT(sightings, 0) << "from sightings: never back under 10 cm";
  ASSERT_GT(images, 0) << "from images: never back under 10 cm";
  const double images_s = nsToSeconds(images - seen), sightings_s = nsToSeconds(sightings - seen);
  std::printf("first mapped tag in view %.2f s after the kidnap; back under 10 cm %.2f s after that from images "
              "(guided detection), %.2f s from sightings\n",
              nsToSeconds(seen - kidnap), images_s, sightings_s);
  EXPECT_LE(images_s, sightings_s + 0.25) << "relocalization from images slower than from sightings";
  EXPECT_LE(images_s, 1.5);
}

}  // namespace
}  // namespace visualloc
