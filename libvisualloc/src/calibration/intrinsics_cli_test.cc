// `visualloc calibrate --refine-intrinsics` end to end, as a user runs it,
// on a dataset written from the synthetic scene of calibration_test_scene.h
// whose rig.yaml carries a poor factory calibration of "right" (f +2 %,
// centre +5 px, k1 -0.08 -> -0.05): the refined rig.yaml, the JSON line and
// the report against the scene's truth; an unknown camera name.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "calibration/calibration_test_scene.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using namespace calib_test;

struct CliRun {
  int code = -1;
  std::string out, err;
  std::string json() const {  // the last line of stdout
    std::string s = out;
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s.substr(s.rfind('\n') == std::string::npos ? 0 : s.rfind('\n') + 1);
  }
};

CliRun run(const std::string& args) {
  static int n = 0;
  const std::string err_path = std::string(VISUALLOC_TEST_TMP) + "/intrinsics_stderr_" + std::to_string(n++) + ".txt";
  CliRun r;
  FILE* p = popen((std::string(VISUALLOC_CLI) + " " + args + " 2>" + err_path).c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t k = fread(buf, 1, sizeof(buf), p)) r.out.append(buf, k);
  const int rc = pclose(p);
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

// The number after "key": in `json`, searching from the object "after".
double jsonNumber(const std::string& json, const std::string& key, const std::string& after) {
  const std::size_t from = json.find("\"" + after + "\":");
  if (from == std::string::npos) return std::nan("");
  const std::size_t at = json.find("\"" + key + "\":", from);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

struct Dataset {
  std::string dir;
  Rig truth = sceneRig();
};

// The scene's drive as a dataset folder; rig.yaml: "right" 5 cm / 5 deg off
// and its intrinsics a poor factory calibration.
Dataset writeDataset(const std::string& name) {
  Dataset d;
  const fs::path p = fs::path(VISUALLOC_TEST_TMP) / ("intrinsics_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  d.dir = p.string();
  const TagMap map = sceneMap();
  const SceneOptions o;
  Rig rig = d.truth;
  rig.cameras[1].T_base_camera = perturbed(d.truth.cameras[1].T_base_camera, 0.05, 5 * M_PI / 180.0, 21);
  CameraIntrinsics k = d.truth.cameras[1].model.intrinsics();
  k.fx *= 1.02;
  k.fy *= 1.02;
  k.cx += 5.0;
  k.cy += 5.0;
  k.coefficients[0] = -0.05;
  rig.cameras[1].model = CameraModel(k);
  saveTagMap(map, d.dir + "/map.yaml");
  saveRig(rig, d.dir + "/rig.yaml");
  writeSightingsCsv(d.dir + "/sightings.csv", sceneSightings(map, d.truth, o));
  writePosesCsv(d.dir + "/odometry.csv", sceneOdometry(o.duration_s + 1.0));
  return d;
}

TEST(IntrinsicsCli, UnknownCameraIsAUsageError) {
  const Dataset d = writeDataset("unknown");
  const CliRun r = run("calibrate " + d.dir + " --out " + d.dir + "/out.yaml --fix left --refine-intrinsics right,middle");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("'middle'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cameras: left, right"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.dir + "/out.yaml"));
}

TEST(IntrinsicsCli, RefinedIntrinsicsWrittenReportedAndNearTheTruth) {
  const Dataset d = writeDataset("refine");
  const std::string out = d.dir + "/out.yaml", report = d.dir + "/report.md";
  const CliRun r = run("calibrate " + d.dir + " --out " + out + " --report " + report +
                       " --fix left --refine-intrinsics right --bootstrap 10 --no-split-half");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const std::string json = r.json();
  const CameraIntrinsics truth = d.truth.cameras[1].model.intrinsics();
  // The JSON line: the value and std of each intrinsic, the truth within 3 std.
  const double fx = jsonNumber(json, "fx", "intrinsics"), std_fx = jsonNumber(json, "std_fx", "intrinsics");
  const double cx = jsonNumber(json, "cx", "intrinsics"), std_cx = jsonNumber(json, "std_cx", "intrinsics");
  const double k1 = jsonNumber(json, "k1", "intrinsics"), std_k1 = jsonNumber(json, "std_k1", "intrinsics");
  std::printf("fx %.3f (std %.3f), cx %.3f (std %.3f), k1 %.5f (std %.5f); truth %.1f %.1f %.3f\n", fx, std_fx, cx,
              std_cx, k1, std_k1, truth.fx, truth.cx, truth.coefficients[0]);
  EXPECT_LT(std::abs(fx - truth.fx), 3 * std_fx);
  EXPECT_LT(std::abs(cx - truth.cx), 3 * std_cx);
  EXPECT_LT(std::abs(k1 - truth.coefficients[0]), 3 * std_k1);
  EXPECT_NEAR(jsonNumber(json, "fx_initial", "intrinsics"), 1.02 * truth.fx, 1e-6);
  // The refined rig.yaml: loads, with the refined values and their std.
  const Rig refined = loadRig(out);
  const CameraIntrinsics& k = refined.cameras[1].model.intrinsics();
  EXPECT_NEAR(k.fx, fx, 1e-3);
  EXPECT_LT(std::abs(k.fx / truth.fx - 1.0), 0.005);
  EXPECT_LT(std::abs(k.coefficients[0] - truth.coefficients[0]), 3 * std_k1);
  ASSERT_EQ(refined.cameras[1].intrinsics_sigma.size(), 9u);
  EXPECT_NEAR(refined.cameras[1].intrinsics_sigma[0], std_fx, 1e-6 + 1e-3 * std_fx);
  EXPECT_TRUE(refined.cameras[0].intrinsics_sigma.empty());  // left: not refined, as given
  EXPECT_EQ(refined.cameras[0].model.intrinsics().fx, truth.fx);
  // The report's section and the printed table.
  std::ifstream f(report);
  std::stringstream md;
  md << f.rdbuf();
  EXPECT_NE(md.str().find("## Intrinsics (--refine-intrinsics)"), std::string::npos);
  EXPECT_NE(md.str().find("| fx | 428.400 |"), std::string::npos) << md.str();
  EXPECT_NE(r.out.find("intrinsics right: refined"), std::string::npos);
}

}  // namespace
}  // namespace visualloc
