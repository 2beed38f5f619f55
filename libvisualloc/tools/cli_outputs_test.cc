// The tools never lose a user's files (issue 9): every output of simulate,
// localize, evaluate and calibrate is refused when it exists (unless
// --force), when it is one of the command's inputs (even with --force, and
// under another spelling or through a link), when two outputs are one file,
// or when its folder is missing -- all before any work is done; outputs are
// written whole (a temporary file or folder renamed into place), so none is
// left half-written and no temporary is left behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "testing/cli_runner.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using testing::runTool;
using testing::ToolRun;

const std::string kBase = std::string(VISUALLOC_REPO_ROOT) + "/test/corpus/base";

std::string freshDir(const std::string& name) {
  const std::string d = std::string(VISUALLOC_TEST_TMP) + "/cli_outputs/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A copy of the small good dataset of the corpus.
std::string dataset(const std::string& name) {
  const std::string d = freshDir(name);
  fs::copy(kBase, d + "/data", fs::copy_options::recursive);
  return d;
}

ToolRun run(const std::string& scratch, const std::vector<std::string>& args) {
  return runTool(args, scratch + "/run", 120.0);
}

// No temporary file or folder of an atomic write is left in `dir` (recursively).
void expectNoTemporaries(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    EXPECT_EQ(n.find(".tmp"), std::string::npos) << e.path();
    EXPECT_EQ(n.find(".partial"), std::string::npos) << e.path();
  }
}

void expectRefused(const ToolRun& r, const std::string& says, const std::string& what) {
  EXPECT_TRUE(r.exitedWith(2)) << what << ": " << r.describe() << "\n" << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << what << ": " << r.err << "\n  lacks: " << says;
}

TEST(CliOutputs, LocalizeRefusesExistingOutputsAndNeverTouchesItsInputs) {
  const std::string d = dataset("localize"), data = d + "/data";
  const std::string odometry_before = readWholeFile(data + "/odometry.csv");
  const std::string sightings_before = readWholeFile(data + "/sightings.csv");

  ASSERT_TRUE(run(d, {"localize", data, "--out", d + "/estimates.csv"}).exitedWith(0));
  const std::string first = readWholeFile(d + "/estimates.csv");
  ASSERT_FALSE(readPosesCsv(d + "/estimates.csv").empty());

  // Exists: refused, untouched; --force replaces it.
  std::ofstream(d + "/mine.csv") << "my own file\n";
  expectRefused(run(d, {"localize", data, "--out", d + "/mine.csv"}), "exists (use --force", "--out exists");
  EXPECT_EQ(readWholeFile(d + "/mine.csv"), "my own file\n");
  expectRefused(run(d, {"localize", data, "--out", d + "/e2.csv", "--timing", d + "/mine.csv"}), "--timing",
                "--timing exists");
  EXPECT_FALSE(fs::exists(d + "/e2.csv")) << "refused before the run: nothing written";
  ASSERT_TRUE(run(d, {"localize", data, "--out", d + "/mine.csv", "--force"}).exitedWith(0));
  EXPECT_EQ(readWholeFile(d + "/mine.csv"), first);

  // The inputs: never, not with --force, not by another spelling or a link.
  expectRefused(run(d, {"localize", data, "--out", data + "/odometry.csv", "--force"}), "never overwritten",
                "--out = odometry.csv");
  expectRefused(run(d, {"localize", data, "--out", data + "/../data/./sightings.csv", "--force"}),
                "never overwritten", "--out = sightings.csv spelt otherwise");
  fs::create_symlink(data + "/odometry.csv", d + "/link.csv");
  expectRefused(run(d, {"localize", data, "--out", d + "/link.csv", "--force"}), "never overwritten",
                "--out = a link to odometry.csv");
  expectRefused(run(d, {"localize", data, "--out", d + "/e3.csv", "--sightings-out", data + "/sightings.csv",
                        "--force"}),
                "never overwritten", "--sightings-out = the dataset's sightings.csv");
  expectRefused(run(d, {"localize", data, "--out", d + "/e4.csv", "--sightings", d + "/other.csv",
                        "--sightings-out", d + "/other.csv", "--force"}),
                "never overwritten", "--sightings-out = the --sightings input");
  expectRefused(run(d, {"localize", data, "--out", data + "/groundtruth.csv", "--force"}), "never overwritten",
                "--out = groundtruth.csv");
  EXPECT_EQ(readWholeFile(data + "/odometry.csv"), odometry_before);
  EXPECT_EQ(readWholeFile(data + "/sightings.csv"), sightings_before);

  // Two outputs that are one file; a folder that does not exist; a folder as the file.
  expectRefused(run(d, {"localize", data, "--out", d + "/same.csv", "--timing", d + "/./same.csv"}),
                "also the file of --out", "--timing = --out");
  expectRefused(run(d, {"localize", data, "--out", d + "/no_such_folder/e.csv"}), "does not exist",
                "--out in a missing folder");
  expectRefused(run(d, {"localize", data, "--out", d, "--force"}), "is a folder", "--out a folder");
  expectNoTemporaries(d);
}

TEST(CliOutputs, CalibrateNeverWritesItsInputsNorTwoOutputsInOne) {
  const std::string d = dataset("calibrate"), data = d + "/data";
  const std::string rig_before = readWholeFile(data + "/rig.yaml");
  expectRefused(run(d, {"calibrate", data, "--out", data + "/rig.yaml", "--force"}), "never overwritten",
                "--out = the dataset's rig.yaml");
  fs::create_symlink(data + "/rig.yaml", d + "/rig_link.yaml");
  expectRefused(run(d, {"calibrate", data, "--out", d + "/rig_link.yaml", "--force"}), "never overwritten",
                "--out = a link to rig.yaml");
  expectRefused(run(d, {"calibrate", data, "--out", d + "/rig.yaml", "--report", data + "/map.yaml", "--force"}),
                "never overwritten", "--report = map.yaml");
  expectRefused(run(d, {"calibrate", data, "--out", d + "/r.yaml", "--report", d + "/r.yaml"}),
                "also the file of --out", "--report = --out");
  EXPECT_EQ(readWholeFile(data + "/rig.yaml"), rig_before);

  const ToolRun ok = run(d, {"calibrate", data, "--out", d + "/refined.yaml", "--report", d + "/report.md", "--quiet"});
  ASSERT_TRUE(ok.exitedWith(0)) << ok.describe() << "\n" << ok.err;
  expectRefused(run(d, {"calibrate", data, "--out", d + "/refined.yaml", "--quiet"}), "exists (use --force",
                "--out exists");
  EXPECT_TRUE(run(d, {"calibrate", data, "--out", d + "/refined.yaml", "--quiet", "--force"}).exitedWith(0));
  EXPECT_EQ(readWholeFile(data + "/rig.yaml"), rig_before);
  expectNoTemporaries(d);
}

TEST(CliOutputs, EvaluateRefusesAnExistingPlotAndNeverPlotsOverItsInputs) {
  const std::string d = dataset("evaluate"), data = d + "/data";
  const std::string truth = data + "/groundtruth.csv", truth_before = readWholeFile(truth);
  const std::vector<std::string> base = {"evaluate", "--truth", truth, "--estimates", truth};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> a = base;
    a.insert(a.end(), more.begin(), more.end());
    return run(d, a);
  };
  ASSERT_TRUE(with({"--plot", d + "/plot.png"}).exitedWith(0));
  expectRefused(with({"--plot", d + "/plot.png"}), "exists (use --force", "--plot exists");
  EXPECT_TRUE(with({"--plot", d + "/plot.png", "--force"}).exitedWith(0));
  expectRefused(with({"--plot", truth, "--force"}), "never overwritten", "--plot = the truth");
  expectRefused(with({"--plot", data + "/map.yaml", "--map", data + "/map.yaml", "--force"}), "never overwritten",
                "--plot = the map");
  expectRefused(with({"--plot", d + "/missing/plot.png"}), "does not exist", "--plot in a missing folder");
  EXPECT_EQ(readWholeFile(truth), truth_before);
  expectNoTemporaries(d);
}

TEST(CliOutputs, SimulateBuildsTheFolderAsideAndKeepsTheUsersFiles) {
  const std::string d = freshDir("simulate");
  const std::vector<std::string> sim = {"simulate", "--scenario", "warehouse_loop", "--duration", "2", "--out"};
  auto simulate = [&](const std::string& out, std::vector<std::string> more = {}) {
    std::vector<std::string> a = sim;
    a.push_back(out);
    a.insert(a.end(), more.begin(), more.end());
    return run(d, a);
  };
  // A new folder: complete, nothing else beside it.
  ASSERT_TRUE(simulate(d + "/new").exitedWith(0));
  for (const char* f : {"map.yaml", "rig.yaml", "odometry.csv", "groundtruth.csv", "sightings.csv", "world.yaml"})
    EXPECT_TRUE(fs::exists(d + "/new/" + f)) << f;

  // A folder holding the user's files: refused before simulating; with
  // --force the dataset's files are replaced and the user's stay.
  fs::create_directories(d + "/mine");
  std::ofstream(d + "/mine/notes.txt") << "my notes\n";
  std::ofstream(d + "/mine/map.yaml") << "an old map\n";
  expectRefused(simulate(d + "/mine"), "is not empty (use --force", "--out not empty");
  EXPECT_EQ(readWholeFile(d + "/mine/map.yaml"), "an old map\n");
  ASSERT_TRUE(simulate(d + "/mine", {"--force"}).exitedWith(0));
  EXPECT_EQ(readWholeFile(d + "/mine/notes.txt"), "my notes\n");
  EXPECT_EQ(readWholeFile(d + "/mine/map.yaml"), readWholeFile(d + "/new/map.yaml"));

  // A file as --out; a failing simulation leaves no folder; the scenario
  // itself inside --out under a dataset file's name is never overwritten.
  std::ofstream(d + "/a_file") << "x\n";
  expectRefused(simulate(d + "/a_file", {"--force"}), "not a folder", "--out a file");
  fs::copy_file(std::string(VISUALLOC_REPO_ROOT) + "/libvisualloc/scenarios/warehouse_loop.yaml",
                d + "/mine/world.yaml", fs::copy_options::overwrite_existing);
  const std::string scenario_before = readWholeFile(d + "/mine/world.yaml");
  expectRefused(run(d, {"simulate", "--scenario", d + "/mine/world.yaml", "--out", d + "/mine", "--force"}),
                "never overwritten", "the scenario is a file the dataset writes");
  EXPECT_EQ(readWholeFile(d + "/mine/world.yaml"), scenario_before);
  // A trailing slash names the same folder (the temporary one is beside it, not in it).
  ASSERT_TRUE(simulate(d + "/slash/").exitedWith(0));
  EXPECT_TRUE(fs::exists(d + "/slash/map.yaml"));
  const ToolRun bad = run(d, {"simulate", "--scenario", std::string(VISUALLOC_REPO_ROOT) +
                                  "/test/corpus/scenario/one_waypoint.yaml", "--out", d + "/failed"});
  EXPECT_TRUE(bad.exitedWith(1)) << bad.describe();
  EXPECT_FALSE(fs::exists(d + "/failed"));
  expectNoTemporaries(d);
}

}  // namespace
}  // namespace visualloc
