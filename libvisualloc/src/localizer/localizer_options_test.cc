// The one options check and the one options loader (localizer/localizer_options.h):
// the shipped config/visualloc.yaml (the node's parameter file) holds the
// defaults; a mistyped key, a wrong type or a bad value names file, line and key.
#include "visualloc/localizer/localizer_options.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/synthetic_scene.h"
#include "visualloc/core/error.h"
#include "visualloc/localizer/online_localizer.h"

namespace visualloc {
namespace {

TagMap sceneMap() {
  TagMap map;
  map.add(testing::wallTag(0, 6.0, 0.0, 1.2));
  return map;
}

// The error of parsing `text` (empty if none).
struct ParseError {
  int line = -1;
  std::string key, what;
};
ParseError parseError(const std::string& text) {
  try {
    parseLocalizerOptions(text, "test.yaml");
  } catch (const InputError& e) {
    return ParseError{e.line(), e.key(), e.what()};
  }
  return ParseError{};
}

TEST(LocalizerOptions, EveryBadValueIsNamedByItsKey) {
  LocalizerOptions o;
  EXPECT_TRUE(localizerOptionProblems(o).empty());
  o.ekf.gate_chi2 = -1;
  o.online.odom_timeout_s = 0;
  o.measurement.max_range_m = std::nan("");
  const auto p = localizerOptionProblems(o);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NE(p[0].find("measurement/max_range_m"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("ekf/gate_chi2: must be > 0 (got -1)"), std::string::npos) << p[1];
  EXPECT_NE(p[2].find("odom_timeout_s"), std::string::npos) << p[2];
  EXPECT_THROW(OnlineLocalizer(sceneMap(), testing::testRig(), o), InputError);
}

TEST(LocalizerOptions, TheShippedConfigHoldsTheDefaults) {
  const LocalizerOptions o = loadLocalizerOptions(std::string(VISUALLOC_REPO_ROOT) + "/config/visualloc.yaml");
  const LocalizerOptions d;
  EXPECT_EQ(o.mode, d.mode);
  EXPECT_EQ(o.detection, DetectionMode::kGuided);
  EXPECT_EQ(o.detector.families, d.detector.families);
  EXPECT_EQ(o.detector.decimate, d.detector.decimate);
  EXPECT_EQ(o.guided.full_frame_period_s, d.guided.full_frame_period_s);
  EXPECT_EQ(o.guided.max_range_m, d.measurement.max_range_m);
  EXPECT_EQ(o.measurement.pixel_sigma_px, d.measurement.pixel_sigma_px);
  EXPECT_EQ(o.ekf.a_tt, d.ekf.a_tt);
  EXPECT_EQ(o.ekf.history_s, d.ekf.history_s);
  EXPECT_NEAR(o.seed.disk_angle_rad, d.seed.disk_angle_rad, 1e-15);
  EXPECT_EQ(o.online.odom_timeout_s, d.online.odom_timeout_s);
  EXPECT_EQ(o.online.stale_odom_speed_mps, d.online.stale_odom_speed_mps);
  EXPECT_EQ(o.online.max_image_rate_hz, d.online.max_image_rate_hz);
  EXPECT_EQ(o.online.nominal_sigma_m, d.online.nominal_sigma_m);
  EXPECT_EQ(o.online.output_delay_s, d.online.output_delay_s);
  EXPECT_FALSE(o.online.wait_for_intrinsics);
}

TEST(LocalizerOptions, ValuesAreRead) {
  const LocalizerOptions o = parseLocalizerOptions(
      "fusion: seed\nodom_timeout_s: 0.8\nguided_detection:\n  enabled: false\nekf:\n  gate_chi2: 9.5\n"
      "detector:\n  families: [tag36h11, tag25h9]\n  refine_edges: false\ntf_rate_hz: 10\n",
      "test.yaml");
  EXPECT_EQ(o.mode, FusionMode::kSeed);
  EXPECT_EQ(o.online.odom_timeout_s, 0.8);
  EXPECT_EQ(o.detection, DetectionMode::kFull);
  EXPECT_EQ(o.ekf.gate_chi2, 9.5);
  EXPECT_EQ(o.detector.families, (std::vector<std::string>{"tag36h11", "tag25h9"}));
  EXPECT_FALSE(o.detector.refine_edges);
}

TEST(LocalizerOptions, AMistypedKeyIsNamedWithItsLine) {
  const ParseError e = parseError("fusion: ekf\nekf:\n  a_tt: 0.01\n  gate_chi: 3\n");
  EXPECT_EQ(e.line, 4) << e.what;
  EXPECT_EQ(e.key, "ekf.gate_chi") << e.what;
  EXPECT_NE(e.what.find("test.yaml"), std::string::npos) << e.what;
  const ParseError top = parseError("odom_timout_s: 0.5\n");
  EXPECT_EQ(top.line, 1) << top.what;
  EXPECT_EQ(top.key, "odom_timout_s") << top.what;
}

TEST(LocalizerOptions, WrongTypesAndBadValuesAreNamedWithTheirLine) {
  ParseError e = parseError("ekf:\n  reloc_count: 2.5\n");
  EXPECT_EQ(e.line, 2) << e.what;
  EXPECT_NE(e.what.find("integer"), std::string::npos) << e.what;
  e = parseError("fusion: kalman\n");
  EXPECT_EQ(e.line, 1) << e.what;
  EXPECT_NE(e.what.find("got 'kalman'"), std::string::npos) << e.what;
  e = parseError("\n\nekf:\n  gate_chi2: -1\n");
  EXPECT_EQ(e.line, 4) << e.what;
  EXPECT_EQ(e.key, "ekf/gate_chi2") << e.what;
  EXPECT_NE(e.what.find("must be > 0"), std::string::npos) << e.what;
  e = parseError("detector:\n  families: [tag99h1]\n");
  EXPECT_EQ(e.line, 2) << e.what;
  EXPECT_NE(e.what.find("tag99h1"), std::string::npos) << e.what;
  e = parseError("guided_detection:\n  enabled: maybe\n");
  EXPECT_EQ(e.line, 2) << e.what;
  EXPECT_NE(e.what.find("true or false"), std::string::npos) << e.what;
}

}  // namespace
}  // namespace visualloc
