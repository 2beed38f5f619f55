// The survey on real data (../shared/data; skipped where absent), anchor
// free, aligned rigidly onto the reference layout:
//   euroc-stereo-grid: a hand-held stereo rig in front of a Kalibr
//     AprilGrid; the reference is the grid itself (tag size 0.088 m, pitch
//     0.1144 m: map.yaml of the data set), i.e. the relative layout is known;
//   tagslam-stereo: a hand-held fisheye stereo rig, 16 tags; the reference
//     is TagSLAM's own optimized tag poses (which differ between TagSLAM's
//     own sessions by up to 2 cm).
// The rigs are the data sets' published calibrations (expected_rig.yaml);
// no odometry (hand-held).
// Their figures are the last rows of the README's table survey_maps
// (doc/figures.yaml survey_maps.euroc.* / survey_maps.tagslam.*, producer
// survey_maps_real of scripts/benchmark): checked against it here
// (testing/figures.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "testing/figures.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/survey/map_comparison.h"
#include "visualloc/survey/tag_survey.h"

namespace visualloc {
namespace {

struct Agreement {
  int tags = 0;
  double rms_m = 0.0, max_m = 0.0, max_rad = 0.0;
};

Agreement surveyAndCompare(const std::string& dir, double tag_size_m) {
  const TagMap reference = loadTagMap(dir + "/map.yaml");
  const Rig rig = loadRig(dir + "/expected_rig.yaml");
  SurveyOptions o;
  o.default_tag_size_m = tag_size_m;
  const SurveyResult r = surveyTags(rig, readSightingsCsv(dir + "/sightings.csv"), {}, {}, o);
  EXPECT_TRUE(r.relative);
  std::vector<Eigen::Vector3d> a, b;
  for (const SurveyedTag& t : r.tags)
    if (const MapTag* ref = reference.find(t.family, t.id))
      for (const Eigen::Vector3d& c : tagCornersInTag(t.size_m)) {
        a.push_back(ref->T_map_tag * c);
        b.push_back(t.T_map_tag_surveyed * c);
      }
  const Pose3 T = fitRigidTransform(a, b);
  Agreement g;
  double sum = 0.0;
  for (const SurveyedTag& t : r.tags) {
    const MapTag* ref = reference.find(t.family, t.id);
    EXPECT_TRUE(ref) << "tag " << t.id << " is not in the reference";
    if (!ref) continue;
    const Pose3 s = T * t.T_map_tag_surveyed;
    const double d = (s.translation() - ref->T_map_tag.translation()).norm();
    sum += d * d;
    g.max_m = std::max(g.max_m, d);
    g.max_rad = std::max(g.max_rad, rotationAngleBetween(s.linear(), ref->T_map_tag.linear()));
    ++g.tags;
  }
  g.rms_m = g.tags ? std::sqrt(sum / g.tags) : 0.0;
  std::printf("%s: %d tags surveyed (%zu not placed), agreement with the reference after a rigid fit: RMS %.2f mm, "
              "max %.2f mm, max %.3f deg; residual %.3f px; %.2f s\n",
              dir.c_str(), g.tags, r.unplaced.size(), g.rms_m * 1e3, g.max_m * 1e3, g.max_rad * 180 / M_PI, r.rms_px,
              r.solve_time_s);
  return g;
}

// The figures of one data set: doc/figures.yaml survey_maps.KEY.*.
void checkAgreementFigures(const std::string& key, const Agreement& g) {
  using testing::Band;
  const std::string k = "survey_maps." + key + ".";
  testing::checkFigure(k + "tags", g.tags, Band::kCount);
  testing::checkFigure(k + "rms_pos_m", g.rms_m, Band::kError);
  testing::checkFigure(k + "max_pos_m", g.max_m, Band::kError);
  testing::checkFigure(k + "max_rot_deg", g.max_rad * 180 / M_PI, Band::kError);
}

TEST(SurveyRealData, EurocGridLayout) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/euroc-stereo-grid";
  if (!fileExists(dir + "/sightings.csv")) GTEST_SKIP() << dir << " is absent (real data, ../shared/data)";
  const Agreement g = surveyAndCompare(dir, 0.088);
  EXPECT_EQ(g.tags, 36);      // the whole 6x6 grid
  EXPECT_LT(g.rms_m, 0.003);  // 8.8 cm tags, 30 frames; the measured figures: README, survey_maps
  EXPECT_LT(g.max_m, 0.008);
  EXPECT_LT(g.max_rad, 3.0 * M_PI / 180);
  checkAgreementFigures("euroc", g);
}

TEST(SurveyRealData, TagslamTagPoses) {
  const std::string dir = std::string(VISUALLOC_SHARED_DATA) + "/tagslam-stereo";
  if (!fileExists(dir + "/sightings.csv")) GTEST_SKIP() << dir << " is absent (real data, ../shared/data)";
  const Agreement g = surveyAndCompare(dir, 0.16);
  EXPECT_EQ(g.tags, 13);     // the 13 of its 16 tags that sightings.csv shows
  EXPECT_LT(g.max_m, 0.02);  // TagSLAM's own sessions differ by up to 2 cm; the measured figures: README, survey_maps
  EXPECT_LT(g.max_rad, 2.0 * M_PI / 180);
  checkAgreementFigures("tagslam", g);
}

}  // namespace
}  // namespace visualloc
