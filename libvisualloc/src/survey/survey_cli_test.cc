// `visualloc survey` end to end, as a user runs it: a simulated dataset
// surveyed with anchors (the written map against the simulator's map), and
// bad input (clear errors naming file, line and key; outputs refused).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "testing/cli_runner.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using testing::runTool;

std::string tmpDir(const std::string& name) {
  const fs::path p = fs::path(VISUALLOC_TEST_TMP) / ("survey_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string lastLine(std::string s) {
  while (!s.empty() && s.back() == '\n') s.pop_back();
  const auto k = s.rfind('\n');
  return k == std::string::npos ? s : s.substr(k + 1);
}

// A 40 s drive and an anchors file with three of its tags.
struct Scene {
  std::string dir, data, anchors;
};

Scene makeScene() {
  Scene s;
  s.dir = tmpDir("cli");
  s.data = s.dir + "/data";
  const auto sim = runTool({"simulate", "--scenario", "warehouse_loop", "--out", s.data, "--duration", "40"},
                           s.dir + "/sim", 120);
  EXPECT_TRUE(sim.exitedWith(0)) << sim.describe() << sim.err;
  const TagMap map = loadTagMap(s.data + "/map.yaml");
  TagMap anchors;
  for (int id : {2, 4, 46}) anchors.add(*map.find("tag36h11", id));
  s.anchors = s.dir + "/anchors.yaml";
  saveTagMap(anchors, s.anchors);
  return s;
}

TEST(SurveyCli, SurveysASimulatedDriveWithAnchors) {
  const Scene s = makeScene();
  const std::string out = s.dir + "/surveyed.yaml", report = s.dir + "/report.md";
  const auto r = runTool({"survey", s.data, "--out", out, "--anchor", s.anchors, "--report", report, "--quiet"},
                         s.dir + "/survey", 300);
  ASSERT_TRUE(r.exitedWith(0)) << r.describe() << r.err;
  EXPECT_EQ(lastLine(r.out).front(), '{') << r.out;
  EXPECT_NE(lastLine(r.out).find("\"anchors_used\":3"), std::string::npos) << lastLine(r.out);
  const TagMap truth = loadTagMap(s.data + "/map.yaml");
  const TagMap surveyed = loadTagMap(out);  // the map reader accepts it
  ASSERT_GT(surveyed.size(), 5u);
  for (const MapTag& t : surveyed.tags()) {
    const MapTag* ref = truth.find(t.family, t.id);
    ASSERT_TRUE(ref) << t.id;
    EXPECT_LT((t.T_map_tag.translation() - ref->T_map_tag.translation()).norm(), 0.10) << "tag " << t.id;
  }
  const std::string md = readWholeFile(report);
  EXPECT_NE(md.find("## Moved tags"), std::string::npos);
  EXPECT_NE(md.find("## Tags seen too little to place"), std::string::npos);
  EXPECT_NE(md.find("## Residuals per camera"), std::string::npos);
}

// The help names every output a user reads, the ambiguity check's included
// (a tag in either of its two planar poses: what it says and what to do).
TEST(SurveyCli, HelpSaysWhatTheOutputsMean) {
  const std::string dir = tmpDir("help");
  const auto r = runTool({"survey", "--help"}, dir + "/help", 30);
  ASSERT_TRUE(r.exitedWith(0)) << r.describe() << r.err;
  for (const char* what : {"--anchor", "--map", "only relative", "moved beyond 3 sigma", "new tags added", "\"ambiguous\"",
                           "orientation_ambiguous", "from another direction", "JSON object"})
    EXPECT_NE(r.out.find(what), std::string::npos) << "the help does not say " << what << ":\n" << r.out;
}

TEST(SurveyCli, BadInputIsAClearError) {
  const Scene s = makeScene();
  // An unknown key in the anchors file: file, line, key.
  std::string text = readWholeFile(s.anchors);
  text.replace(text.find("    orientation"), 4, "    sigma_mm: 2\n    ");
  const std::string bad = s.dir + "/bad_anchors.yaml";
  std::ofstream(bad) << text;
  auto r = runTool({"survey", s.data, "--out", s.dir + "/m.yaml", "--anchor", bad}, s.dir + "/bad", 60);
  EXPECT_TRUE(r.exitedWith(1)) << r.describe();
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(":7:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sigma_mm"), std::string::npos) << r.err;
  // No size for the tags: the error names one and says how to give it.
  r = runTool({"survey", s.data, "--out", s.dir + "/m.yaml"}, s.dir + "/nosize", 60);
  EXPECT_TRUE(r.exitedWith(1)) << r.describe();
  EXPECT_NE(r.err.find("--tag-size"), std::string::npos) << r.err;
  // The dataset's own map is never an output, even with --force.
  const std::string map_before = readWholeFile(s.data + "/map.yaml");
  r = runTool({"survey", s.data, "--out", s.data + "/map.yaml", "--tag-size", "0.2", "--force"}, s.dir + "/self", 60);
  EXPECT_TRUE(r.exitedWith(2)) << r.describe();
  EXPECT_EQ(readWholeFile(s.data + "/map.yaml"), map_before);
}

}  // namespace
}  // namespace visualloc
