// Relocalization from images is as fast as from sightings: after a kidnap
// (scenarios/kidnapped.yaml, here carried 5 m away at 20 s so that 30 s of
// images suffice) or a bad start (scenarios/bad_start.yaml: the operator's
// pose 3 m and 40 deg off), `visualloc localize` with guided detection (the
// default) from the rendered images is back under 10 cm of the simulator's
// truth, for good, within 0.5 s of robot time after the first image with two
// mapped tags in view (the simulator's sightings: every visible tag, no
// detector), as it is from those sightings on the same run.
// Why from two tags: a lone tag never relocalizes the filter (a moved tag is
// consistent with itself; ekf_filter.h), so from the first tag in view the
// time is that of the drive to the second one (1.6 s after the kidnap of
// seed 4242), the same from sightings and from images.
// What made images slower (before EkfFilter::inDoubt): the guided search
// looked where the lost prediction said, so the tags at the new place were
// found only by the retry / period whole frames (kidnapped seed 1: 0.53 s
// from two tags in view, against 0.19 s from sightings). Takes ~3 min.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "testing/cli_runner.h"
#include "visualloc/core/transform.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/map/tag_map.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
const std::string kRoot = std::string(VISUALLOC_TEST_TMP) + "/relocalization_images";
constexpr double kBackWithinS = 0.5;   // the claim: back within 10 cm in this much robot time
constexpr double kBackUnderM = 0.10;

// When the estimates of `est_path` come back under 10 cm of the truth for
// good (to the end of the run), after `after` (-1: never).
TimeNs backUnder10cm(const std::vector<StampedPose>& truth, const std::string& est_path, TimeNs after) {
  TimeNs back = -1;
  for (const StampedPose& e : readPosesCsv(est_path)) {
    if (e.stamp_ns < after) continue;
    const auto it = std::lower_bound(truth.begin(), truth.end(), e.stamp_ns,
                                     [](const StampedPose& p, TimeNs s) { return p.stamp_ns < s; });
    if (it == truth.begin() || it == truth.end()) continue;
    const double s = double(e.stamp_ns - (it - 1)->stamp_ns) / double(it->stamp_ns - (it - 1)->stamp_ns);
    const Pose2 t = toPose2(interpolate((it - 1)->pose, it->pose, s)), p = toPose2(e.pose);
    if (std::hypot(p.x - t.x, p.y - t.y) >= kBackUnderM) back = -1;
    else if (back < 0) back = e.stamp_ns;
  }
  return back;
}

struct Case {
  std::string name;      // test name and folder
  std::string scenario;  // scenario file text
  int seed;
  double duration_s;     // of the simulated run
  double jump_s;         // when the estimate is made wrong (kidnap, or the start)
};

class RelocalizationFromImages : public ::testing::TestWithParam<Case> {};

TEST_P(RelocalizationFromImages, BackWithin10cmIn05sAfterTwoTagsInView) {
  const Case& c = GetParam();
  const std::string dir = kRoot + "/" + c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = dir + "/scenario.yaml";
  std::ofstream(scenario) << c.scenario;
  const std::string data = dir + "/data";
  const testing::ToolRun sim = testing::runTool({"simulate", "--scenario", scenario, "--seed", std::to_string(c.seed),
                                                 "--duration", std::to_string(c.duration_s), "--images", "--out", data},
                                                dir + "/simulate", 600.0);
  ASSERT_TRUE(sim.exitedWith(0)) << sim.describe() << "\n" << sim.err;
  for (const char* how : {"images", "sightings"}) {
    std::vector<std::string> args = {"localize", data, "--out", dir + "/" + how + ".csv"};
    if (std::string(how) == "sightings") args.push_back("--from-sightings");
    const testing::ToolRun r = testing::runTool(args, dir + "/localize_" + how, 600.0);
    ASSERT_TRUE(r.exitedWith(0)) << how << ": " << r.describe() << "\n" << r.err;
    // No relocalization beyond the one the jump calls for (a false one
    // would be a second).
    EXPECT_EQ(r.out.find("\"relocalizations\":2"), std::string::npos) << how << ": " << r.out;
  }
  const std::vector<StampedPose> truth = readPosesCsv(data + "/groundtruth.csv");
  ASSERT_FALSE(truth.empty());
  const TimeNs jump = truth.front().stamp_ns + secondsToNs(c.jump_s);
  const TagMap map = loadTagMap(data + "/map.yaml");
  // The truth's view: mapped tags per image after the jump.
  std::map<std::pair<TimeNs, std::string>, std::set<int>> in_view;
  for (const Sighting& s : readSightingsCsv(data + "/sightings.csv"))
    if (s.stamp_ns > jump && map.find(s.family, s.tag_id)) in_view[{s.stamp_ns, s.camera}].insert(s.tag_id);
  TimeNs one = -1, two = -1;
  for (const auto& [key, ids] : in_view) {
    if (one < 0) one = key.first;
    if (two < 0 && ids.size() >= 2) two = key.first;
  }
  ASSERT_GT(two, 0) << "no image with two mapped tags in view after the jump";
  const TimeNs images = backUnder10cm(truth, dir + "/images.csv", jump);
  const TimeNs sightings = backUnder10cm(truth, dir + "/sightings.csv", jump);
  ASSERT_GT(sightings, 0) << "from sightings: never back under 10 cm";
  ASSERT_GT(images, 0) << "from images: never back under 10 cm";
  const double images_s = nsToSeconds(images - two), sightings_s = nsToSeconds(sightings - two);
  std::printf("%s: first mapped tag in view %.2f s after the jump, two %.2f s; back under 10 cm %.3f s after two "
              "from images (guided detection), %.3f s from sightings (%.2f / %.2f s after the first tag)\n",
              c.name.c_str(), nsToSeconds(one - jump), nsToSeconds(two - jump), images_s, sightings_s,
              nsToSeconds(images - one), nsToSeconds(sightings - one));
  EXPECT_LE(images_s, kBackWithinS) << "from images";
  EXPECT_LE(sightings_s, kBackWithinS) << "from sightings";
  // Not more than two camera periods (15 Hz) behind the sightings.
  EXPECT_LE(images_s, sightings_s + 0.14) << "relocalization from images slower than from sightings";
}

std::string kidnappedAt20s() {
  return "extends: kidnapped\n"
         "description: kidnapped.yaml, carried away at 20 s\n"
         "events:\n  kidnap:\n    at: 20.0\n    distance: 5.0\n";
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, RelocalizationFromImages,
    ::testing::Values(
        // At 20 s: 30 s of images suffice.
        Case{"kidnapped_at_20s_seed4242", kidnappedAt20s(), 4242, 30.0, 20.0},
        // scenarios/kidnapped.yaml as it is (at 100 s), seed 1: the case the
        // lost prediction made slow (0.53 s from images, 0.19 s from sightings).
        Case{"kidnapped_seed1", "extends: kidnapped\ndescription: kidnapped.yaml\n", 1, 106.0, 100.0},
        Case{"bad_start_seed1", "extends: bad_start\ndescription: bad_start.yaml\n", 1, 8.0, 0.0}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace visualloc
