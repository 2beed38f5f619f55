// The suspicious-tag rule (localizer/suspicious_tags.h) on counts chosen by
// hand around its two thresholds (3 rejections, 30 % of the sightings).
#include "localizer/suspicious_tags.h"

#include <gtest/gtest.h>

namespace visualloc {
namespace {

TEST(SuspiciousTags, FlaggedAfterThreeRejectionsInAtLeastThirtyPercentOfItsSightings) {
  SuspiciousTags t;
  for (int i = 0; i < 10; ++i) t.seen("tag36h11:3");
  t.disagreed("tag36h11:3");
  t.disagreed("tag36h11:3");
  EXPECT_TRUE(t.flagged().empty()) << "two rejections are not enough";
  t.disagreed("tag36h11:3");
  ASSERT_EQ(t.flagged().size(), 1u);
  EXPECT_EQ(t.flagged()[0], (std::pair<std::string, int>("tag36h11:3", 3)));
  // Seen 20 times, rejected 5 (25 %): a tag at the edge of its range, not moved.
  for (int i = 0; i < 20; ++i) t.seen("tag36h11:7");
  for (int i = 0; i < 5; ++i) t.disagreed("tag36h11:7");
  EXPECT_EQ(t.flagged().size(), 1u);
  t.disagreed("tag36h11:7");  // 6 of 20: 30 %
  EXPECT_EQ(t.flagged().size(), 2u);
}

TEST(SuspiciousTags, LoneTagsGatedWithoutBeingSeenCountAndARelocalizationClears) {
  SuspiciousTags t;
  for (int i = 0; i < 3; ++i) t.disagreed("tag36h11:1");  // never in a measured image
  EXPECT_EQ(t.flagged().size(), 1u);
  t.clear();
  EXPECT_TRUE(t.flagged().empty());
}

}  // namespace
}  // namespace visualloc
