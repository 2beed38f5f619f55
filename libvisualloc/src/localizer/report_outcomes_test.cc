// The names of TagReason and ImageOutcome: what ~detections, the debug image
// and the CLI print, and what monitors match on (the strings of the files
// and messages before the enums: "used", "outlier", "no_tags", "bad_image: ...").
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "visualloc/localizer/report_outcomes.h"

namespace visualloc {
namespace {

TEST(ReportOutcomes, EveryImageOutcomeHasItsOwnName) {
  std::set<std::string> names;
  for (int i = static_cast<int>(ImageOutcome::kNotProcessed); i <= static_cast<int>(ImageOutcome::kFailed); ++i) {
    const std::string n = imageOutcomeName(static_cast<ImageOutcome>(i));
    EXPECT_FALSE(n.empty());
    EXPECT_NE(n, "?") << i;
    EXPECT_TRUE(names.insert(n).second) << "two outcomes named " << n;
  }
  EXPECT_EQ(names.size(), 17u);
}

TEST(ReportOutcomes, EveryTagReasonHasItsOwnName) {
  std::set<std::string> names;
  for (int i = static_cast<int>(TagReason::kUsed); i <= static_cast<int>(TagReason::kWithheld); ++i) {
    const std::string n = tagReasonName(static_cast<TagReason>(i));
    EXPECT_NE(n, "?") << i;
    EXPECT_TRUE(names.insert(n).second) << "two reasons named " << n;
  }
  EXPECT_EQ(names.size(), 9u);
}

TEST(ReportOutcomes, FilterOutcomesAndVerdictsKeepTheirNames) {
  for (MeasurementOutcome m : {MeasurementOutcome::kApplied, MeasurementOutcome::kGated, MeasurementOutcome::kInitialized,
                               MeasurementOutcome::kRelocalized, MeasurementOutcome::kTooOld,
                               MeasurementOutcome::kIgnoredLost})
    EXPECT_STREQ(imageOutcomeName(imageOutcomeOf(m)), measurementOutcomeName(m));
  for (TagVerdict v : {TagVerdict::kUsed, TagVerdict::kNotInMap, TagVerdict::kNoPose, TagVerdict::kImplausible,
                       TagVerdict::kOutlierCluster, TagVerdict::kHighResidual, TagVerdict::kTooFar})
    EXPECT_STREQ(tagReasonName(tagReasonOf(v)), tagVerdictName(v));
  EXPECT_STREQ(tagReasonName(TagReason::kOutlierCluster), "outlier");
}

TEST(ReportOutcomes, TextIsTheNameAndTheDetail) {
  EXPECT_EQ(outcomeText(ImageOutcome::kNoTags, ""), "no_tags");
  EXPECT_EQ(outcomeText(ImageOutcome::kBadImage, "image 320x240, camera left expects 640x480"),
            "bad_image: image 320x240, camera left expects 640x480");
  EXPECT_EQ(outcomeText(ImageOutcome::kNotFused, "no odometry yet"), "not fused: no odometry yet");
  EXPECT_EQ(reasonText(TagReason::kWithheld, "not fused: no odometry yet"), "withheld: not fused: no odometry yet");
  EXPECT_EQ(reasonText(TagReason::kGated, ""), "gated");
}

}  // namespace
}  // namespace visualloc
