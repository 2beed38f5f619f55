// The colour state of a tag in the 3-D view: used beats rejected while fresh,
// everything fades to "not seen" after the decay time.
#include "visualloc/viz/tag_sighting_memory.h"

#include <gtest/gtest.h>

namespace visualloc {
namespace {

constexpr TimeNs kSecond = 1000000000;

TEST(TagSightingMemory, UnknownTagIsNotSeen) {
  TagSightingMemory m(2 * kSecond);
  EXPECT_EQ(TagViewState::kNotSeen, m.state("tag36h11", 3, 10 * kSecond));
  EXPECT_EQ(-1, m.ageOfLastSighting("tag36h11", 3, 10 * kSecond));
}

TEST(TagSightingMemory, SightingsFadeAfterTheDecay) {
  TagSightingMemory m(2 * kSecond);
  m.record("tag36h11", 3, /*used=*/true, 10 * kSecond);
  EXPECT_EQ(TagViewState::kUsed, m.state("tag36h11", 3, 11 * kSecond));
  EXPECT_EQ(TagViewState::kUsed, m.state("tag36h11", 3, 12 * kSecond));  // exactly the decay: still on
  EXPECT_EQ(TagViewState::kNotSeen, m.state("tag36h11", 3, 12 * kSecond + 1));
  EXPECT_EQ(3 * kSecond, m.ageOfLastSighting("tag36h11", 3, 13 * kSecond));
  // Other family, same id: another tag.
  EXPECT_EQ(TagViewState::kNotSeen, m.state("tag25h9", 3, 11 * kSecond));
}

TEST(TagSightingMemory, UsedWinsWhileFreshThenRejectedShows) {
  TagSightingMemory m(2 * kSecond);
  m.record("tag36h11", 7, /*used=*/true, 10 * kSecond);
  m.record("tag36h11", 7, /*used=*/false, 11 * kSecond);
  EXPECT_EQ(TagViewState::kUsed, m.state("tag36h11", 7, 11 * kSecond));
  EXPECT_EQ(TagViewState::kRejected, m.state("tag36h11", 7, 12 * kSecond + 500000000));
  EXPECT_EQ(TagViewState::kNotSeen, m.state("tag36h11", 7, 13 * kSecond + 1));
}

TEST(TagSightingMemory, LateOlderSightingsDoNotRewindAndZeroDecayKeepsForever) {
  TagSightingMemory m(2 * kSecond);
  m.record("tag36h11", 1, false, 10 * kSecond);
  m.record("tag36h11", 1, false, 5 * kSecond);  // arrives late
  EXPECT_EQ(TagViewState::kRejected, m.state("tag36h11", 1, 11 * kSecond));
  m.setDecay(0);
  EXPECT_EQ(TagViewState::kRejected, m.state("tag36h11", 1, 1000 * kSecond));
  m.clear();
  EXPECT_EQ(TagViewState::kNotSeen, m.state("tag36h11", 1, 11 * kSecond));
}

}  // namespace
}  // namespace visualloc
