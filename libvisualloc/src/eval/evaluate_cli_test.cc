// The command line end to end: `visualloc simulate` writes a dataset,
// `visualloc evaluate` measures estimates made from its ground truth with
// known errors, and draws the plot.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "visualloc/io/csv_files.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string out;
};

// Runs the visualloc tool with `args`; stdout and stderr captured together.
Result cli(const std::string& args) {
  const std::string log = std::string(VISUALLOC_TEST_TMP) + "/cli_output.txt";
  fs::create_directories(VISUALLOC_TEST_TMP);
  const int rc = std::system((std::string(VISUALLOC_CLI) + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::ostringstream s;
  s << in.rdbuf();
  return Result{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, s.str()};
}

std::string lastLine(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  return t.substr(t.rfind('\n') == std::string::npos ? 0 : t.rfind('\n') + 1);
}

// The number after "key": in a one-line JSON object; NaN for null.
double jsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return -12345.0;
  const std::string rest = json.substr(at + key.size() + 3);
  if (rest.rfind("null", 0) == 0) return std::nan("");
  return std::stod(rest);
}

TEST(EvaluateCli, SimulateThenEvaluateKnownErrorsAcrossAKidnap) {
  const std::string dir = std::string(VISUALLOC_TEST_TMP) + "/cli_kidnapped";
  fs::remove_all(dir);
  const Result sim = cli("simulate --scenario kidnapped --out " + dir + " --duration 110 --seed 2");
  ASSERT_EQ(sim.status, 0) << sim.out;
  for (const char* f : {"map.yaml", "rig.yaml", "odometry.csv", "groundtruth.csv", "sightings.csv", "initial_pose.csv"})
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  // A second run into the same folder is refused.
  EXPECT_NE(cli("simulate --scenario kidnapped --out " + dir + " --duration 5").status, 0);

  // Estimates: the truth moved 0.2 m sideways until 2.5 s after the kidnap
  // (at 100 s), exact afterwards; with extra columns, as a localizer writes.
  const auto truth = readPosesCsv(dir + "/groundtruth.csv");
  const TimeNs t0 = truth.front().stamp_ns, back_at = t0 + 102'500'000'000LL;
  std::vector<StampedPose> est;
  std::vector<std::vector<double>> extra;
  std::size_t off = 0;
  for (const auto& p : truth) {
    StampedPose e = p;
    if (p.stamp_ns < back_at) {
      e.pose.translation().y() += 0.2;
      ++off;
    }
    est.push_back(e);
    extra.push_back({0.01, 3.0});
  }
  writePosesCsv(dir + "/estimates.csv", est, {"var_x", "tags"}, extra);
  const std::string plot = dir + "/plot.png";
  const Result ev = cli("evaluate --truth " + dir + "/groundtruth.csv --estimates " + dir + "/estimates.csv --map " +
                        dir + "/map.yaml --odometry " + dir + "/odometry.csv --plot " + plot);
  ASSERT_EQ(ev.status, 0) << ev.out;
  const std::string json = lastLine(ev.out);
  ASSERT_EQ(json.front(), '{') << ev.out;
  // The truth sample at the jump cannot be matched across it; it is at 100 s exactly, so it is.
  const double n = jsonNumber(json, "n");
  EXPECT_EQ(n, static_cast<double>(truth.size()));
  EXPECT_NEAR(jsonNumber(json, "pos_rmse_m"), 0.2 * std::sqrt(off / n), 1e-4);
  EXPECT_NEAR(jsonNumber(json, "pos_max_m"), 0.2, 1e-6);
  EXPECT_NEAR(jsonNumber(json, "yaw_rmse_deg"), 0.0, 1e-6);
  EXPECT_NEAR(jsonNumber(json, "converge_s"), 2.5, 1e-6);
  EXPECT_NEAR(jsonNumber(json, "jump_at_ns"), static_cast<double>(t0 + 100'000'000'000LL), 1.0);
  EXPECT_GT(jsonNumber(json, "odom_pos_max_m"), 4.0);  // odometry never saw the kidnap
  const cv::Mat png = cv::imread(plot);
  ASSERT_FALSE(png.empty()) << ev.out;
  EXPECT_GE(png.cols, 1200);
}

TEST(EvaluateCli, ClearErrorsOnBadInput) {
  const Result unknown = cli("simulate --scenario no_such_place --out " + std::string(VISUALLOC_TEST_TMP) + "/x");
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.out.find("warehouse_loop"), std::string::npos) << unknown.out;  // lists the built-ins
  EXPECT_NE(cli("evaluate --truth /nonexistent.csv --estimates /nonexistent.csv").status, 0);
  EXPECT_NE(cli("evaluate --estimates x.csv").status, 0);
  EXPECT_EQ(cli("evaluate --help").status, 0);
  EXPECT_EQ(cli("simulate --help").status, 0);
}

}  // namespace
}  // namespace visualloc
