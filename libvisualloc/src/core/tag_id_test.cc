// TagId (core/tag_id.h): one spelling, ordering, hashing, and a parse that
// says what is wrong.
#include "visualloc/core/tag_id.h"

#include <algorithm>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"

namespace visualloc {
namespace {

TEST(TagId, SpelledFamilyColonId) {
  EXPECT_EQ((TagId{"tag36h11", 7}.toString()), "tag36h11:7");
  EXPECT_EQ((TagId{"tag25h9", 0}.toString()), "tag25h9:0");
}

TEST(TagId, ParseReadsWhatToStringWrites) {
  for (const TagId& t : {TagId{"tag36h11", 0}, TagId{"tag36h11", 586}, TagId{"tagStandard41h12", 2115},
                         TagId{"tag16h5", 2147483647}}) {
    const TagId back = TagId::parse(t.toString());
    EXPECT_EQ(back.family, t.family);
    EXPECT_EQ(back.id, t.id);
    EXPECT_EQ(back, t);
  }
}

TEST(TagId, OrderedByFamilyThenId) {
  std::vector<TagId> v{{"tag36h11", 10}, {"tag25h9", 3}, {"tag36h11", 2}, {"tag25h9", 11}};
  std::sort(v.begin(), v.end());
  const std::vector<std::string> expected{"tag25h9:3", "tag25h9:11", "tag36h11:2", "tag36h11:10"};
  ASSERT_EQ(v.size(), expected.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i].toString(), expected[i]);
  // Same id in two families: two tags; same family and id: one.
  const std::set<TagId> s{{"tag36h11", 1}, {"tag25h9", 1}, {"tag36h11", 1}};
  EXPECT_EQ(s.size(), 2u);
  EXPECT_NE((TagId{"tag36h11", 1}), (TagId{"tag25h9", 1}));
}

TEST(TagId, KeysAHashMap) {
  std::unordered_map<TagId, int> m;
  for (int id = 0; id < 500; ++id) {
    m[TagId{"tag36h11", id}] = id;
    m[TagId{"tag25h9", id}] = -id;
  }
  ASSERT_EQ(m.size(), 1000u);
  EXPECT_EQ(m.at(TagId{"tag36h11", 123}), 123);
  EXPECT_EQ(m.at(TagId{"tag25h9", 123}), -123);
  EXPECT_EQ(m.count(TagId{"tag16h5", 1}), 0u);
}

// The message of parsing `text`, which must throw InputError.
std::string parseError(const std::string& text) {
  try {
    TagId::parse(text, "map.yaml", 12, "tags[3]");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "map.yaml");
    EXPECT_EQ(e.line(), 12);
    EXPECT_EQ(e.key(), "tags[3]");
    return e.what();
  }
  ADD_FAILURE() << "'" << text << "' was accepted";
  return "";
}

TEST(TagId, ParseNamesWhatIsWrong) {
  EXPECT_NE(parseError("tag36h11#7").find("no ':'"), std::string::npos);
  EXPECT_NE(parseError(":7").find("empty family"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:").find("empty id"), std::string::npos);
  EXPECT_NE(parseError("tag 36h11:7").find("whitespace"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:7a").find("not a whole decimal number"), std::string::npos);
  EXPECT_NE(parseError("tag36h11: 7").find("not a whole decimal number"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:-").find("not a whole decimal number"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:-3").find("negative"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:2147483648").find("out of range"), std::string::npos);
  EXPECT_NE(parseError("tag36h11:99999999999999999999").find("out of range"), std::string::npos);
  // The message quotes the text and the expected form.
  EXPECT_NE(parseError("tag36h11#7").find("'tag36h11#7'"), std::string::npos);
  EXPECT_NE(parseError("tag36h11#7").find("family:id"), std::string::npos);
}

}  // namespace
}  // namespace visualloc
