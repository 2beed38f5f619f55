// The bad-input corpus (test/corpus, issue 9): every case a user could hand
// to visualloc by mistake gives a clear error naming the file, the line and
// the key, through the core readers and through the command-line tool, and
// never a crash, a hang or an output file. test/corpus/cases.yaml says, per
// case, which file it plays and what the error must name; the cases under
// `rejections:` are readable files whose bad rows must be reported as
// rejected (and the run must still finish).
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "testing/cli_runner.h"
#include "visualloc/core/error.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/dataset.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using testing::runTool;
using testing::ToolRun;

const std::string kCorpus = std::string(VISUALLOC_REPO_ROOT) + "/test/corpus";
const std::string kTmp = std::string(VISUALLOC_TEST_TMP) + "/bad_input_corpus";
constexpr double kToolTimeoutS = 60.0;  // an error case takes well under a second

struct Case {
  std::string path;   // relative to test/corpus
  std::string as;     // the dataset file it plays: map.yaml, rig.yaml, ..., "dataset", "scenario"
  std::string names;  // the file the error must name
  int line = 0;       // the line it must name; kAnyLine: some line; 0: none
  std::string key, says, what;
  bool dataset_level = false;  // a rule of the dataset folder, not of the file's reader
  bool tool_level = false;     // a rule of `visualloc localize` only
};
constexpr int kAnyLine = -1;

std::string str(const YAML::Node& n, const char* key, const std::string& fallback = "") {
  return n[key] ? n[key].as<std::string>() : fallback;
}

std::vector<Case> loadCases(const char* section) {
  const YAML::Node root = YAML::LoadFile(kCorpus + "/cases.yaml");
  std::vector<Case> out;
  for (const YAML::Node& n : root[section]) {
    Case c;
    c.path = str(n, "case");
    c.as = str(n, "as");
    c.names = str(n, "names", c.as == "scenario" ? fs::path(c.path).filename().string() : c.as);
    const std::string line = str(n, "line", "0");
    c.line = line == "any" ? kAnyLine : std::stoi(line);
    c.key = str(n, "key");
    c.says = str(n, "says");
    c.what = str(n, "what");
    c.dataset_level = str(n, "level") == "dataset";
    c.tool_level = str(n, "level") == "tool";
    out.push_back(c);
  }
  return out;
}

// What the message lacks of the case's expectation ("" when it has it all).
std::string missingParts(const std::string& message, const Case& c) {
  std::string missing;
  if (c.line > 0) {
    const std::string where = c.names + ":" + std::to_string(c.line) + ":";
    if (message.find(where) == std::string::npos) missing += " [file:line " + where + "]";
  } else if (c.line == kAnyLine) {
    const std::regex where(std::regex_replace(c.names, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                           ":[0-9]+:");
    if (!std::regex_search(message, where)) missing += " [" + c.names + ":<line>:]";
  } else if (message.find(c.names) == std::string::npos) {
    missing += " [file " + c.names + "]";
  }
  if (!c.key.empty() && message.find("key '" + c.key + "'") == std::string::npos)
    missing += " [key '" + c.key + "']";
  if (!c.says.empty() && message.find(c.says) == std::string::npos) missing += " [text '" + c.says + "']";
  return missing;
}

// The base dataset with the case in place, in a fresh folder.
std::string materialize(const Case& c) {
  const std::string name = std::regex_replace(c.path, std::regex("[/.]"), "_");
  const fs::path dir = fs::path(kTmp) / name;
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  const fs::path data = dir / "dataset";
  fs::copy(kCorpus + "/base", data, fs::copy_options::recursive);
  const fs::path src = fs::path(kCorpus) / c.path;
  if (fs::is_directory(src)) {
    for (const auto& e : fs::directory_iterator(src)) {
      if (e.path().filename() == "REMOVE") {
        std::ifstream in(e.path());
        for (std::string f; std::getline(in, f);)
          if (!f.empty()) fs::remove_all(data / f);
      } else {
        fs::copy(e.path(), data / e.path().filename(), fs::copy_options::overwrite_existing);
      }
    }
  } else if (c.as != "scenario") {
    fs::copy_file(src, data / c.as, fs::copy_options::overwrite_existing);
  }
  return dir.string();
}

// Runs `read`; the InputError it must throw has to name what the case says.
void expectInputError(const Case& c, const std::string& reader, const std::function<void()>& read) {
  try {
    read();
    ADD_FAILURE() << c.path << " (" << c.what << "): " << reader << " accepted it";
  } catch (const InputError& e) {
    const std::string missing = missingParts(e.what(), c);
    EXPECT_EQ(missing, "") << c.path << " (" << c.what << "): " << reader << " said\n  " << e.what()
                           << "\n  which lacks" << missing;
    if (c.line > 0) EXPECT_EQ(e.line(), c.line) << c.path << ": " << e.what();
    if (!c.key.empty()) EXPECT_EQ(e.key(), c.key) << c.path << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << c.path << " (" << c.what << "): " << reader << " threw a " << typeid(e).name()
                  << ", not an InputError: " << e.what();
  }
}

// The tool must exit 1 with the error on stderr and write nothing.
void expectToolError(const Case& c, const std::string& dir, const std::vector<std::string>& args,
                     const std::string& output) {
  static int n = 0;
  const ToolRun r = runTool(args, dir + "/out/run" + std::to_string(n++), kToolTimeoutS);
  const std::string cmd = "visualloc " + args.front();
  EXPECT_TRUE(r.exitedWith(1)) << c.path << " (" << c.what << "): " << cmd << ": " << r.describe() << "\n" << r.err;
  const std::string missing = missingParts(r.err, c);
  EXPECT_EQ(missing, "") << c.path << ": " << cmd << " printed\n  " << r.err << "  which lacks" << missing;
  EXPECT_FALSE(fs::exists(output)) << c.path << ": " << cmd << " wrote " << output << " from bad input";
}

bool isOneOf(const std::string& s, const std::vector<std::string>& set) {
  for (const auto& x : set)
    if (s == x) return true;
  return false;
}

// ---------------------------------------------------------------------------

TEST(BadInputCorpus, HasAtLeastFiftyCasesEachOnDisk) {
  const std::vector<Case> cases = loadCases("cases");
  EXPECT_GE(cases.size(), 50u);
  for (const Case& c : cases) {
    EXPECT_TRUE(fs::exists(fs::path(kCorpus) / c.path)) << c.path;
    EXPECT_FALSE(c.as.empty()) << c.path;
    EXPECT_TRUE(c.line != 0 || !c.says.empty() || !c.key.empty()) << c.path << ": expects nothing";
  }
  std::printf("[ corpus ] %zu error cases, %zu rejection cases in %s\n", cases.size(),
              loadCases("rejections").size(), kCorpus.c_str());
}

// The control: the base dataset is good, so that every failure below comes
// from the case and not from the base.
TEST(BadInputCorpus, TheBaseDatasetIsGood) {
  const std::string dir = kTmp + "/base_control";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Dataset ds = loadDataset(kCorpus + "/base");
  EXPECT_EQ(ds.map.size(), 4u);
  EXPECT_EQ(ds.rig.cameras.size(), 2u);
  EXPECT_EQ(ds.sightings.size(), 40u);
  const ToolRun r = runTool({"localize", kCorpus + "/base", "--out", dir + "/estimates.csv"}, dir + "/localize");
  EXPECT_TRUE(r.exitedWith(0)) << r.describe() << "\n" << r.err;
  EXPECT_FALSE(readPosesCsv(dir + "/estimates.csv").empty()) << r.out;
}

TEST(BadInputCorpus, EveryCaseIsAClearErrorOfTheReaderAndTheTool) {
  const std::vector<Case> cases = loadCases("cases");
  ASSERT_GE(cases.size(), 50u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    const std::string dir = materialize(c);
    const std::string data = dir + "/dataset", out = dir + "/out";
    const std::string file = data + "/" + c.as;

    if (c.as == "scenario") {
      const std::string path = kCorpus + "/" + c.path;
      expectInputError(c, "loadScenario", [&] { loadScenario(path); });
      expectToolError(c, dir, {"simulate", "--scenario", path, "--out", out + "/simulated", "--duration", "1"},
                      out + "/simulated");
      continue;
    }
    if (c.tool_level) {
      expectToolError(c, dir, {"localize", data, "--out", out + "/estimates.csv"}, out + "/estimates.csv");
      continue;
    }
    // The file's own reader.
    if (!c.dataset_level) {
      if (c.as == "map.yaml") expectInputError(c, "loadTagMap", [&] { loadTagMap(file); });
      if (c.as == "rig.yaml") expectInputError(c, "loadRig", [&] { loadRig(file); });
      if (c.as == "sightings.csv") expectInputError(c, "readSightingsCsv", [&] { readSightingsCsv(file); });
      if (c.as == "frames.csv") expectInputError(c, "readFramesCsv", [&] { readFramesCsv(file); });
      if (isOneOf(c.as, {"odometry.csv", "groundtruth.csv", "initial_pose.csv"}))
        expectInputError(c, "readPosesCsv", [&] { readPosesCsv(file); });
    }
    // The dataset folder, as localize loads it, and the tools that read the file.
    expectInputError(c, "loadDataset", [&] { loadDataset(data); });
    expectToolError(c, dir, {"localize", data, "--out", out + "/estimates.csv"}, out + "/estimates.csv");
    if (!c.dataset_level && isOneOf(c.as, {"map.yaml", "rig.yaml", "sightings.csv", "odometry.csv"}))
      expectToolError(c, dir, {"calibrate", data, "--out", out + "/rig_refined.yaml", "--quiet"},
                      out + "/rig_refined.yaml");
    if (c.as == "groundtruth.csv")
      expectToolError(c, dir,
                      {"evaluate", "--truth", file, "--estimates", kCorpus + "/base/groundtruth.csv", "--plot",
                       out + "/plot.png"},
                      out + "/plot.png");
  }
}

// Readable files with bad rows: the run finishes (exit 0) and says how many
// it rejected; the estimates stay finite and near the truth of the base.
TEST(BadInputCorpus, BadRowsAreReportedRejections) {
  const YAML::Node root = YAML::LoadFile(kCorpus + "/cases.yaml");
  const std::vector<Case> cases = loadCases("rejections");
  ASSERT_FALSE(cases.empty());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.path);
    const YAML::Node n = root["rejections"][i];
    const std::string dir = materialize(c);
    const std::string data = dir + "/dataset", out = dir + "/out";
    const ToolRun r = runTool({"localize", data, "--out", out + "/estimates.csv"}, out + "/localize", kToolTimeoutS);
    ASSERT_TRUE(r.exitedWith(0)) << c.what << ": " << r.describe() << "\n" << r.err;
    const std::string report = str(n, "localize_reports");
    EXPECT_NE(r.out.find(report), std::string::npos) << c.what << ": localize printed\n" << r.out
                                                     << "without '" << report << "'";
    for (const StampedPose& p : readPosesCsv(out + "/estimates.csv"))
      EXPECT_LT(std::abs(p.pose.translation().x() - nsToSeconds(p.stamp_ns - 1000000000) * 0.2), 0.1)
          << c.what << ": an estimate at " << p.stamp_ns << " ns jumped to x = " << p.pose.translation().x();
    if (n["calibrate_reports"]) {
      const ToolRun k = runTool({"calibrate", data, "--out", out + "/rig.yaml", "--quiet"}, out + "/calibrate",
                                kToolTimeoutS);
      EXPECT_FALSE(k.timed_out || k.signal != 0) << c.what << ": calibrate: " << k.describe();
      const std::string said = k.out + k.err;
      EXPECT_NE(said.find(str(n, "calibrate_reports")), std::string::npos)
          << c.what << ": calibrate (" << k.describe() << ") printed\n" << said;
    }
  }
}

}  // namespace
}  // namespace visualloc
