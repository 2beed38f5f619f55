// The fuzz entries decode their inputs as the fuzzers' seeds assume (a real
// file through an entry is accepted, a broken one rejected, the CSV kind
// byte and the detector's header select what they say), so that the
// fuzzers do fuzz the readers and the detector, not the harness.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fuzz_entries.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace fuzz {
namespace {

namespace fs = std::filesystem;

const std::string kShared = VISUALLOC_SHARED_DATA;

Outcome run(const std::string& name, const std::string& bytes) { return runEntry(name, bytes); }

TEST(FuzzEntries, RealYamlFilesAreAcceptedAndBrokenOnesRejected) {
  EXPECT_EQ(run("scenario_yaml", readWholeFile(std::string(VISUALLOC_REPO_ROOT) +
                                           "/libvisualloc/scenarios/warehouse_loop.yaml")),
            Outcome::kAccepted);
  EXPECT_EQ(run("scenario_yaml", "extends: warehouse_loop\n"), Outcome::kAccepted);
  EXPECT_EQ(run("map_yaml", "frame_id: map\ntags: [\n"), Outcome::kRejected);
  EXPECT_EQ(run("rig_yaml", ""), Outcome::kRejected);
  const std::string dir = kShared + "/tagslam-stereo";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "real data absent: " << dir;
  EXPECT_EQ(run("map_yaml", readWholeFile(dir + "/map.yaml")), Outcome::kAccepted);
  EXPECT_EQ(run("rig_yaml", readWholeFile(dir + "/rig.yaml")), Outcome::kAccepted);
}

TEST(FuzzEntries, TheFirstByteSelectsTheCsvKind) {
  const std::string poses = "stamp_ns,x,y,z,qx,qy,qz,qw,cov_xx\n10,1,2,0,0,0,0,1,0.5\n";
  const std::string sightings =
      "stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\n5,left,tag36h11,3,1,2,3,4,5,6,7,8\n";
  const std::string frames = "stamp_ns,camera,path\n5,left,images/left/5.png\n";
  EXPECT_EQ(run("csv", "0" + sightings), Outcome::kAccepted);
  EXPECT_EQ(run("csv", "1" + poses), Outcome::kAccepted);
  EXPECT_EQ(run("csv", "2" + frames), Outcome::kAccepted);
  EXPECT_EQ(run("csv", "0" + poses), Outcome::kRejected);
  EXPECT_EQ(run("csv", "1" + frames), Outcome::kRejected);
  EXPECT_EQ(run("csv", "2" + sightings), Outcome::kRejected);
}

// Header of detector_entry.cc for a w x h image, packed rows, no options.
std::string detectorInput(int w, int h, int channels, int stride_delta, int roi_w) {
  std::string s;
  auto put16 = [&](int v) { s += static_cast<char>(v & 0xff), s += static_cast<char>((v >> 8) & 0xff); };
  put16(w), put16(h);
  s += static_cast<char>(channels), s += static_cast<char>(stride_delta);
  put16(0), put16(0), put16(roi_w), put16(h);
  s += '\0', s += '\0';
  for (int i = 0; i < w * h * channels; ++i) s += static_cast<char>((i * 7) & 0xff);
  return s;
}

TEST(FuzzEntries, DetectorViewsAreDecodedFromTheHeader) {
  EXPECT_EQ(run("detector", detectorInput(64, 48, 1, 0, 32)), Outcome::kAccepted);
  EXPECT_EQ(run("detector", detectorInput(64, 48, 3, 5, 32)), Outcome::kAccepted);
  EXPECT_EQ(run("detector", detectorInput(64, 48, 1, 0, 0)), Outcome::kRejected);   // empty region
  EXPECT_EQ(run("detector", detectorInput(64, 48, 1, -1, 32)), Outcome::kRejected);  // short stride
  EXPECT_EQ(run("detector", detectorInput(64, 48, 2, 0, 32)), Outcome::kRejected);   // 2 channels
  EXPECT_EQ(run("detector", detectorInput(7, 48, 1, 0, 7)), Outcome::kRejected);     // too small
  EXPECT_EQ(run("detector", detectorInput(1000, 1000, 1, 0, 32).substr(0, 20)), Outcome::kIgnored);
}

}  // namespace
}  // namespace fuzz
}  // namespace visualloc
