// End to end, as a user runs it: `visualloc simulate`, `visualloc localize`,
// then figures computed here from groundtruth.csv and estimates.csv (truth
// interpolated at each estimate's stamp), against the targets (fixed bounds)
// and against the README's claims (testing/figures.h: doc/figures.yaml, made
// by scripts/benchmark, which runs this test over several seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "visualloc/core/covariance.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "testing/figures.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using testing::Band;
using testing::checkFigure;

std::string tmpDir(const std::string& name) {
  const fs::path p = fs::path(VISUALLOC_TEST_TMP) / ("localize_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// Runs the tool; returns its exit code and stdout.
int run(const std::string& args, std::string* out = nullptr) {
  const std::string cmd = std::string(VISUALLOC_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string text;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof(buf), p)) text.append(buf, n);
  const int rc = pclose(p);
  if (out) *out = text;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct Figures {
  double rmse_m = 0, max_m = 0, yaw_rmse_deg = 0, nees = 0;
  std::vector<std::pair<TimeNs, double>> error_m;  // per estimate
  std::vector<std::pair<TimeNs, Eigen::Vector2d>> error_xy;
  std::vector<double> sigma_m;  // the estimate's own position sigma, sqrt(var x + var y)
  int matched = 0;              // estimates compared with the truth (after skip_until)
  double longest_gap_s = 0;     // between matched estimates, and from the last one to the truth's end
};

Figures compare(const std::string& truth_csv, const std::string& est_csv, TimeNs skip_until = 0) {
  const auto truth = readPosesCsv(truth_csv);
  std::vector<std::string> names;
  std::vector<std::vector<double>> extra;
  const auto est = readPosesCsv(est_csv, &names, &extra);
  Figures f;
  double se = 0, sy = 0, sn = 0;
  int n = 0;
  TimeNs previous = -1;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const TimeNs t = est[i].stamp_ns;
    auto it = std::lower_bound(truth.begin(), truth.end(), t,
                               [](const StampedPose& p, TimeNs s) { return p.stamp_ns < s; });
    if (it == truth.end() || it == truth.begin()) continue;
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double s = double(t - a.stamp_ns) / double(b.stamp_ns - a.stamp_ns);
    const Pose3 T = interpolate(a.pose, b.pose, s);
    const Pose2 pt = toPose2(T), pe = toPose2(est[i].pose);
    const Eigen::Vector3d e(pe.x - pt.x, pe.y - pt.y, wrapAngle(pe.yaw - pt.yaw));
    f.error_m.emplace_back(t, e.head<2>().norm());
    f.error_xy.emplace_back(t, e.head<2>());
    f.sigma_m.push_back(extra.size() == est.size() && extra[i].size() >= 4 ? std::sqrt(extra[i][0] + extra[i][3]) : 0.0);
    if (t < skip_until) continue;
    if (previous >= 0) f.longest_gap_s = std::max(f.longest_gap_s, nsToSeconds(t - previous));
    previous = t;
    se += e.head<2>().squaredNorm();
    sy += e.z() * e.z();
    f.max_m = std::max(f.max_m, e.head<2>().norm());
    if (extra.size() == est.size() && extra[i].size() >= 6) {
      Cov3 P;
      P << extra[i][0], extra[i][1], extra[i][2], extra[i][1], extra[i][3], extra[i][4], extra[i][2], extra[i][4],
          extra[i][5];
      sn += e.dot(P.ldlt().solve(e));
    }
    ++n;
  }
  if (previous >= 0 && !truth.empty())
    f.longest_gap_s = std::max(f.longest_gap_s, nsToSeconds(truth.back().stamp_ns - previous));
  f.matched = n;
  f.rmse_m = std::sqrt(se / std::max(1, n));
  f.yaw_rmse_deg = std::sqrt(sy / std::max(1, n)) * 180.0 / M_PI;
  f.nees = sn / std::max(1, n);
  return f;
}

// The estimates cover the run: some, and no gap of more than a second
// between them or before the truth ends (an empty or truncated estimates.csv
// would otherwise score well).
void expectCoverage(const Figures& f, const std::string& what) {
  EXPECT_GT(f.matched, 100) << what << ": too few estimates matched the truth";
  EXPECT_LE(f.longest_gap_s, 1.0) << what << ": the estimates stop for " << f.longest_gap_s << " s";
}

// Simulates a scenario into DIR (sightings only, or with images), with the
// figures' seed (testing/figures.h: 3 unless scripts/benchmark says).
void simulate(const std::string& scenario, const std::string& dir, const std::string& more = "") {
  ASSERT_EQ(run("simulate --scenario " + scenario + " --seed " + std::to_string(testing::figuresSeed()) + " --out " +
                dir + "/data --force " + more),
            0);
}

void localize(const std::string& dir, const std::string& mode, const std::string& more = "", std::string* out = nullptr) {
  ASSERT_EQ(run("localize " + dir + "/data --fusion " + mode + " --out " + dir + "/" + mode + ".csv --force " + more, out), 0);
}

// The first image stamp after `after` with two or more mapped tags in one camera.
TimeNs firstMultiTagView(const std::string& dir, TimeNs after) {
  const TagMap map = loadTagMap(dir + "/data/map.yaml");
  std::map<std::pair<TimeNs, std::string>, int> mapped;
  for (const auto& s : readSightingsCsv(dir + "/data/sightings.csv"))
    if (s.stamp_ns > after && map.find(s.family, s.tag_id)) ++mapped[{s.stamp_ns, s.camera}];
  TimeNs first = -1;
  for (const auto& [key, n] : mapped)
    if (n >= 2 && (first < 0 || key.first < first)) first = key.first;
  return first;
}

// When the error comes back under `limit_m` for good (after `after`).
TimeNs convergedAt(const Figures& f, TimeNs after, double limit_m) {
  TimeNs t = -1;
  for (const auto& [s, e] : f.error_m) {
    if (s < after) continue;
    if (e >= limit_m) t = -1;
    else if (t < 0) t = s;
  }
  return t;
}

// A number of the JSON object `json` (NaN when the key is absent or null).
double jsonNumber(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\":";
  const std::size_t at = json.find(k);
  if (at == std::string::npos) return NAN;
  char* end = nullptr;
  const char* start = json.c_str() + at + k.size();
  const double v = std::strtod(start, &end);
  return end == start ? NAN : v;
}

// The README's accuracy figures of one run: pos RMSE, max, yaw RMSE.
void checkAccuracy(const std::string& prefix, const Figures& f) {
  checkFigure(prefix + ".pos_rmse_m", f.rmse_m, Band::kError);
  checkFigure(prefix + ".pos_max_m", f.max_m, Band::kError);
  checkFigure(prefix + ".yaw_rmse_deg", f.yaw_rmse_deg, Band::kError);
}

TEST(LocalizeEndToEnd, WarehouseLoopFromImagesBeatsTheSeedByFourTimes) {
  const std::string dir = tmpDir("loop_images");
  simulate("warehouse_loop", dir, "--images --duration 90");
  if (HasFailure()) return;
  localize(dir, "ekf", "--sightings-out " + dir + "/detected.csv");
  // The seed on the same detections (the same run).
  localize(dir, "seed", "--sightings " + dir + "/detected.csv");
  if (HasFailure()) return;
  const Figures ekf = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  const Figures seed = compare(dir + "/data/groundtruth.csv", dir + "/seed.csv");
  std::printf("ekf: rmse %.4f m max %.4f m yaw %.3f deg NEES %.2f; seed: rmse %.4f m\n", ekf.rmse_m, ekf.max_m,
              ekf.yaw_rmse_deg, ekf.nees, seed.rmse_m);
  expectCoverage(ekf, "ekf");
  expectCoverage(seed, "seed");
  EXPECT_LE(ekf.rmse_m, 0.03);
  EXPECT_LE(ekf.max_m, 0.10);
  EXPECT_LE(ekf.yaw_rmse_deg, 0.5);
  EXPECT_LE(4.0 * ekf.rmse_m, seed.rmse_m);
  // Honest covariance: NEES averages within [1/3, 2] x 3 (never
  // over-confident by more than 2x in variance; the filter is conservative,
  // README "What it achieves": its claim is bound tighter by the figure).
  EXPECT_GE(ekf.nees, 1.0);
  EXPECT_LE(ekf.nees, 6.0);
  checkAccuracy("loop90_images.ekf", ekf);
  checkAccuracy("loop90_images.seed", seed);
  checkFigure("loop90_images.ekf.nees", ekf.nees, Band::kRatio);

  // The README's Performance figures, on the same images: the ways of
  // detecting in one lockstep run (so that their ratio holds on any load),
  // and a map padded to 5,000 tags (absolute milliseconds depend on the
  // machine's load and are not claimed).
  std::string out;
  ASSERT_EQ(run("bench localize " + dir + "/data --map-size 5000", &out), 0) << out;
  const std::string json = out.substr(out.rfind('{'));
  std::printf("%s", out.c_str());
  // Guided detection: a fraction of whole-frame detection's cost for (nearly)
  // all of its detections; the padded map costs what the real one does.
  EXPECT_LT(jsonNumber(json, "guided_ratio"), 0.3);
  EXPECT_GT(jsonNumber(json, "guided_same_id"), 0.98);
  EXPECT_LT(jsonNumber(json, "guided_padded_ratio"), 1.2 * jsonNumber(json, "guided_ratio"));
  for (const std::string v : {"d2", "guided", "guided_padded"}) {
    checkFigure("bench.images90." + v + "_ratio", jsonNumber(json, v + "_ratio"), Band::kRatio);
    checkFigure("bench.images90." + v + "_kept", jsonNumber(json, v + "_kept"), Band::kFraction);
    checkFigure("bench.images90." + v + "_same_id", jsonNumber(json, v + "_same_id"), Band::kFraction);
  }
  for (const std::string v : {"full", "d2", "guided"})
    checkFigure("bench.images90." + v + "_pos_rmse_m", jsonNumber(json, v + "_pos_rmse_m"), Band::kError);
}

TEST(LocalizeEndToEnd, WarehouseLoopThreeLapsFromSightings) {
  const std::string dir = tmpDir("loop");
  simulate("warehouse_loop", dir);
  localize(dir, "ekf");
  localize(dir, "seed");
  localize(dir, "odometry");
  if (HasFailure()) return;
  const Figures ekf = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  const Figures seed = compare(dir + "/data/groundtruth.csv", dir + "/seed.csv");
  const Figures odo = compare(dir + "/data/groundtruth.csv", dir + "/odometry.csv");
  for (const auto* f : {&ekf, &seed, &odo}) expectCoverage(*f, "3 laps");
  EXPECT_LE(ekf.rmse_m, 0.03);
  EXPECT_LE(ekf.max_m, 0.10);
  EXPECT_GE(ekf.nees, 1.0);
  EXPECT_LE(ekf.nees, 6.0);
  EXPECT_LE(4.0 * ekf.rmse_m, seed.rmse_m);
  checkAccuracy("loop_sightings.ekf", ekf);
  checkAccuracy("loop_sightings.seed", seed);
  checkAccuracy("loop_sightings.odometry", odo);
  checkFigure("loop_sightings.ekf.nees", ekf.nees, Band::kRatio);
}

TEST(LocalizeEndToEnd, FalsePositivesAndAMovedTag) {
  const std::string dir = tmpDir("false_positives");
  simulate("false_positives", dir);
  std::string out;
  localize(dir, "ekf", "", &out);
  if (HasFailure()) return;
  const Figures ekf = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  expectCoverage(ekf, "false_positives");
  EXPECT_LE(ekf.max_m, 0.15);
  checkFigure("false_positives.ekf.pos_max_m", ekf.max_m, Band::kError);
  // The scenario moves tag 3 (scenarios/false_positives.yaml): flagged, and only it.
  const std::string json = out.substr(out.rfind('{'));
  EXPECT_NE(json.find("\"suspicious_tags\":[\"tag36h11:3\"]"), std::string::npos) << json;
}

void expectRecovery(const std::string& scenario, TimeNs jump_after) {
  const std::string dir = tmpDir(scenario);
  simulate(scenario, dir);
  localize(dir, "ekf");
  if (::testing::Test::HasFailure()) return;
  const auto truth = readPosesCsv(dir + "/data/groundtruth.csv");
  const TimeNs jump = truth.front().stamp_ns + jump_after;
  const Figures ekf = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  const TimeNs seen = firstMultiTagView(dir, jump);
  const TimeNs back = convergedAt(ekf, jump, 0.10);
  ASSERT_GT(seen, 0);
  ASSERT_GT(back, 0) << "never back under 10 cm";
  const double recovery_s = std::max(0.0, nsToSeconds(back - seen));
  std::printf("%s: two tags seen %.2f s after the jump, back under 10 cm %.2f s after that\n", scenario.c_str(),
              nsToSeconds(seen - jump), recovery_s);
  EXPECT_LE(recovery_s, 0.5);
  checkFigure(scenario + ".ekf.recovery_s", recovery_s, Band::kRecovery);
}

TEST(LocalizeEndToEnd, KidnappedRobotRecovers) {
  expectRecovery("kidnapped", secondsToNs(100.0));  // scenarios/kidnapped.yaml: at 100 s
}

TEST(LocalizeEndToEnd, BadStartRecovers) { expectRecovery("bad_start", 0); }

TEST(LocalizeEndToEnd, SparseTagsBoundedDriftAndNoJump) {
  const std::string dir = tmpDir("sparse");
  simulate("sparse", dir);
  localize(dir, "ekf");
  localize(dir, "odometry");
  if (HasFailure()) return;
  const Figures ekf = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  const Figures odo = compare(dir + "/data/groundtruth.csv", dir + "/odometry.csv");
  std::printf("sparse: ekf rmse %.3f m max %.3f m, odometry max %.3f m\n", ekf.rmse_m, ekf.max_m, odo.max_m);
  expectCoverage(ekf, "sparse");
  // Bounded drift between tags (about 30 m of aisle without any): an order
  // of magnitude below odometry alone.
  EXPECT_LT(ekf.max_m, 1.0);
  EXPECT_LT(ekf.max_m, 0.1 * odo.max_m);
  // No jump when tags come back: from the first fix on (the estimate's own
  // sigma under 15 cm for the first time; before it the start pose is only
  // the operator's guess), every step of the estimate differs from the true
  // step by < 10 cm, in the aisles without tags and where they come back.
  double worst_jump = 0;
  bool fixed = false;
  for (std::size_t i = 1; i < ekf.error_xy.size(); ++i) {
    fixed = fixed || ekf.sigma_m[i - 1] < 0.15;
    if (fixed) worst_jump = std::max(worst_jump, (ekf.error_xy[i].second - ekf.error_xy[i - 1].second).norm());
  }
  std::printf("sparse: largest correction in one step %.3f m\n", worst_jump);
  EXPECT_LT(worst_jump, 0.10);
  checkFigure("sparse.ekf.pos_rmse_m", ekf.rmse_m, Band::kError);
  checkFigure("sparse.ekf.pos_max_m", ekf.max_m, Band::kError);
  checkFigure("sparse.odometry.pos_max_m", odo.max_m, Band::kError);
  checkFigure("sparse.ekf.largest_step_correction_m", worst_jump, Band::kError);
}

// `bench localize` on images: its figures are there and sane (their values
// are the README's, measured on the 90 s drive by
// WarehouseLoopFromImagesBeatsTheSeedByFourTimes).
TEST(BenchLocalize, ComparesTheDetectionModesInOneRun) {
  const std::string dir = tmpDir("bench_images");
  simulate("warehouse_loop", dir, "--images --duration 6 --threads 1");
  if (HasFailure()) return;
  std::string out;
  ASSERT_EQ(run("bench localize " + dir + "/data --map-size 500", &out), 0) << out;
  const std::string json = out.substr(out.rfind('{'));
  std::printf("%s", out.c_str());
  EXPECT_EQ(jsonNumber(json, "padded_map_tags"), 500.0) << json;
  for (const std::string v : {"full", "d2", "guided", "guided_padded"}) {
    EXPECT_GT(jsonNumber(json, v + "_detect_ms"), 0.0) << v << ": " << json;
    EXPECT_GT(jsonNumber(json, v + "_cycle_ms"), jsonNumber(json, v + "_detect_ms")) << v;  // 2 cameras
    const double kept = jsonNumber(json, v + "_kept");
    EXPECT_GE(kept, 0.0) << v;
    EXPECT_LE(kept, 1.0) << v;
    EXPECT_NE(json.find("\"" + v + "_rate_by_2m\":["), std::string::npos) << v;
  }
  EXPECT_EQ(jsonNumber(json, "full_kept"), 1.0);
  EXPECT_EQ(jsonNumber(json, "full_ratio"), 1.0);
  EXPECT_NE(run("bench localize " + dir + "/data --map-size -1"), 0);
  EXPECT_NE(run("bench localize " + dir + "/nowhere"), 0);
}

// --config takes the node's parameter file (config/visualloc.yaml): the same
// estimates as the built-in defaults (the file holds them), accurate; a
// mistyped key in a copy fails naming the file, the line and the key.
TEST(LocalizeEndToEnd, TheNodesConfigFileRunsAndAMistypedKeyIsNamed) {
  const std::string dir = tmpDir("config");
  simulate("warehouse_loop", dir, "--duration 40");
  const std::string config = std::string(VISUALLOC_REPO_ROOT) + "/config/visualloc.yaml";
  localize(dir, "ekf", "--config " + config);
  ASSERT_EQ(run("localize " + dir + "/data --out " + dir + "/defaults.csv --force"), 0);
  std::ifstream a(dir + "/ekf.csv"), b(dir + "/defaults.csv");
  const std::string with_config((std::istreambuf_iterator<char>(a)), {}), defaults((std::istreambuf_iterator<char>(b)), {});
  EXPECT_GT(with_config.size(), 1000u);
  EXPECT_EQ(with_config, defaults) << "config/visualloc.yaml does not hold the defaults";
  const Figures f = compare(dir + "/data/groundtruth.csv", dir + "/ekf.csv");
  expectCoverage(f, "--config");
  EXPECT_LT(f.rmse_m, 0.05);

  // The copy with one key misspelt, at a line found here.
  std::ifstream in(config);
  std::string text, line;
  int bad_line = 0, n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("odom_timeout_s:", 0) == 0) {
      line = "odom_timeout_sec:" + line.substr(15);
      bad_line = n;
    }
    text += line + "\n";
  }
  ASSERT_GT(bad_line, 0);
  const std::string bad = dir + "/bad.yaml";
  std::ofstream(bad) << text;
  const std::string cmd = std::string(VISUALLOC_CLI) + " localize " + dir + "/data --config " + bad + " --out " + dir +
                          "/bad.csv --force 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string err;
  char buf[4096];
  while (std::size_t k = fread(buf, 1, sizeof(buf), p)) err.append(buf, k);
  const int rc = pclose(p);
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 1) << err;
  EXPECT_NE(err.find(bad + ":" + std::to_string(bad_line)), std::string::npos) << err;
  EXPECT_NE(err.find("'odom_timeout_sec'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir + "/bad.csv"));
}

TEST(LocalizeEndToEnd, BadInputIsAClearError) {
  const std::string dir = tmpDir("bad");
  std::string out;
  EXPECT_EQ(run("localize " + dir + "/nowhere --out " + dir + "/e.csv", &out), 1);
  EXPECT_NE(run("localize " + dir + " --fusion kalman --out " + dir + "/e.csv"), 0);
  EXPECT_NE(run("localize " + dir + " --detection everywhere --out " + dir + "/e.csv"), 0);
  EXPECT_NE(run("localize " + dir), 0);  // no --out
}

}  // namespace
}  // namespace visualloc
