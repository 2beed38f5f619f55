// The CSV files: round trips (bit-exact numbers, exact int64 stamps), the
// tolerated variants (CRLF, trailing empty lines, extra pose columns), one
// test per class of error (each checks file, line and column), and the real
// data logs, with values read from the files by eye.
#include "visualloc/io/csv_files.h"

#include <sys/stat.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

const std::string kTmp = VISUALLOC_TEST_TMP "/io_csv";
const std::string kData = VISUALLOC_SHARED_DATA;

const std::string kSightingsHeader = "stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\n";
const std::string kPosesHeader = "stamp_ns,x,y,z,qx,qy,qz,qw\n";
const std::string kFramesHeader = "stamp_ns,camera,path\n";
const std::string kSightingRow = "100,left,tag36h11,5,1,2,3,4,5,6,7,8\n";
const std::string kPoseRow = "100,1,2,3,0,0,0,1\n";

class CsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ::mkdir(VISUALLOC_TEST_TMP, 0755);
    ::mkdir(kTmp.c_str(), 0755);
  }
  std::string write(const std::string& name, const std::string& content) {
    const std::string path = kTmp + "/" + name;
    writeFileAtomically(path, content);
    return path;
  }
  // Expects f to throw an InputError naming file, line and column key, with
  // "file:line: key 'column'" at the start of the message.
  void expectError(const std::function<void(const std::string&)>& read, const std::string& content,
                   int line, const std::string& key, const std::string& message_part) {
    SCOPED_TRACE(content);
    const std::string path = write("bad.csv", content);
    try {
      read(path);
      ADD_FAILURE() << "no InputError thrown";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), path) << what;
      EXPECT_EQ(e.line(), line) << what;
      EXPECT_EQ(e.key(), key) << what;
      std::string where = path + ":" + std::to_string(line) + ": ";
      if (!key.empty()) where += "key '" + key + "': ";
      EXPECT_EQ(what.rfind(where, 0), 0u) << what;
      EXPECT_NE(what.find(message_part), std::string::npos) << what;
    }
  }
  void expectSightingsError(const std::string& content, int line, const std::string& key,
                            const std::string& part) {
    expectError([](const std::string& p) { readSightingsCsv(p); }, content, line, key, part);
  }
  void expectPosesError(const std::string& content, int line, const std::string& key,
                        const std::string& part) {
    expectError([](const std::string& p) { readPosesCsv(p); }, content, line, key, part);
  }
  void expectFramesError(const std::string& content, int line, const std::string& key,
                         const std::string& part) {
    expectError([](const std::string& p) { readFramesCsv(p); }, content, line, key, part);
  }
};

// ---------------------------------------------------------------- round trips

TEST_F(CsvTest, SightingsRoundTripIsExact) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> px(-10.0, 1300.0);
  std::vector<Sighting> in;
  TimeNs stamp = 1531196522179576276;  // not representable as a double
  for (int i = 0; i < 500; ++i) {
    Sighting s;
    stamp += (i % 3 == 0) ? 0 : 33333333 + i;  // repeated stamps are allowed
    s.stamp_ns = stamp;
    s.camera = i % 2 ? "cam0" : "front_left";
    s.family = i % 5 ? "tag36h11" : "tagStandard41h12";
    s.tag_id = i * 7;
    for (auto& c : s.corners_px) c = Eigen::Vector2d(px(rng), px(rng));
    in.push_back(s);
  }
  in[3].corners_px[0].x() = 0.1 + 0.2;  // needs 17 significant digits
  in[4].corners_px[1].y() = -0.0;
  const std::string path = kTmp + "/sightings.csv";
  writeSightingsCsv(path, in);
  const std::vector<Sighting> out = readSightingsCsv(path);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, in[i].stamp_ns);
    EXPECT_EQ(out[i].camera, in[i].camera);
    EXPECT_EQ(out[i].family, in[i].family);
    EXPECT_EQ(out[i].tag_id, in[i].tag_id);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(out[i].corners_px[k], in[i].corners_px[k]) << i << " " << k;
  }
}

TEST_F(CsvTest, Int64StampsAreExactAtTheExtremes) {
  std::vector<StampedPose> in(3);
  in[0].stamp_ns = std::numeric_limits<TimeNs>::min();
  in[1].stamp_ns = 9007199254740993;  // 2^53 + 1: a double would make it 2^53
  in[2].stamp_ns = std::numeric_limits<TimeNs>::max();
  const std::string path = kTmp + "/extreme_stamps.csv";
  writePosesCsv(path, in);
  const auto out = readPosesCsv(path);
  ASSERT_EQ(out.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i].stamp_ns, in[i].stamp_ns);
  expectPosesError(kPosesHeader + "9223372036854775808,1,2,3,0,0,0,1\n", 2, "stamp_ns", "integer");
}

TEST_F(CsvTest, PosesRoundTripWithAndWithoutExtraColumns) {
  std::vector<StampedPose> in;
  std::vector<std::vector<double>> extra;
  for (int i = 0; i < 50; ++i) {
    StampedPose p;
    p.stamp_ns = 1000000000LL * i + 17;
    p.pose.linear() = (Eigen::AngleAxisd(0.1 * i - 2.0, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(0.03 * i, Eigen::Vector3d(1, 1, 0).normalized()))
                          .toRotationMatrix();
    p.pose.translation() = Eigen::Vector3d(i / 3.0, -i / 7.0, 1e-9 * i);
    in.push_back(p);
    extra.push_back({0.01 * i, 1.0 / (i + 1), static_cast<double>(i % 4)});
  }
  for (const bool with_extra : {false, true}) {
    SCOPED_TRACE(with_extra);
    const std::string path = kTmp + "/poses.csv";
    const std::vector<std::string> names = {"var_x", "var_yaw", "tags_used"};
    if (with_extra) writePosesCsv(path, in, names, extra);
    else writePosesCsv(path, in);
    std::vector<std::string> names_back;
    std::vector<std::vector<double>> extra_back;
    const auto out = readPosesCsv(path, &names_back, &extra_back);
    ASSERT_EQ(out.size(), in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      EXPECT_EQ(out[i].stamp_ns, in[i].stamp_ns);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(out[i].pose.translation()[c], in[i].pose.translation()[c]);
      EXPECT_LT((out[i].pose.linear() - in[i].pose.linear()).cwiseAbs().maxCoeff(), 1e-15);
    }
    if (with_extra) {
      EXPECT_EQ(names_back, names);
      EXPECT_EQ(extra_back, extra);
    } else {
      EXPECT_TRUE(names_back.empty());
      ASSERT_EQ(extra_back.size(), in.size());
      EXPECT_TRUE(extra_back[0].empty());
    }
  }
}

TEST_F(CsvTest, QuaternionOrderInTheFileIsXyzw) {
  // 90 deg about z: qz = qw = sqrt(1/2).
  const std::string path = write("yaw90.csv", kPosesHeader + "5,1,2,0,0,0,0.7071067811865476,0.7071067811865476\n");
  const auto poses = readPosesCsv(path);
  ASSERT_EQ(poses.size(), 1u);
  Eigen::Matrix3d R;
  R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(poses[0].pose.linear().isApprox(R, 1e-12));
  EXPECT_EQ(poses[0].pose.translation(), Eigen::Vector3d(1, 2, 0));
}

TEST_F(CsvTest, FramesRoundTrip) {
  std::vector<FrameRecord> in = {{10, "left", "images/left/10.png"},
                                 {10, "right", "images/right/10.png"},
                                 {1531196522179576276, "left", "images/left/1531196522179576276.png"}};
  const std::string path = kTmp + "/frames.csv";
  writeFramesCsv(path, in);
  const auto out = readFramesCsv(path);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, in[i].stamp_ns);
    EXPECT_EQ(out[i].camera, in[i].camera);
    EXPECT_EQ(out[i].path, in[i].path);
  }
}

// ---------------------------------------------------------------- tolerated

TEST_F(CsvTest, ToleratesCrlfTrailingEmptyLinesAndSpacesAroundFields) {
  const std::string path = write("crlf.csv",
                                 "stamp_ns,camera,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\r\n"
                                 "100,left,tag36h11,5,1,2,3,4,5,6,7,8\r\n"
                                 "200, right ,tag36h11,6,1.5,2,3,4,5,6,7,-8e-1\r\n"
                                 "\r\n\n");
  const auto s = readSightingsCsv(path);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].camera, "right");
  EXPECT_EQ(s[1].corners_px[3].y(), -0.8);
  // No final newline at all is fine too.
  EXPECT_EQ(readPosesCsv(write("no_newline.csv", kPosesHeader + "100,1,2,3,0,0,0,1")).size(), 1u);
}

TEST_F(CsvTest, HeaderAloneIsAnEmptyList) {
  EXPECT_TRUE(readSightingsCsv(write("s.csv", kSightingsHeader)).empty());
  EXPECT_TRUE(readPosesCsv(write("p.csv", kPosesHeader)).empty());
  EXPECT_TRUE(readFramesCsv(write("f.csv", kFramesHeader)).empty());
}

// ---------------------------------------------------------------- errors

TEST_F(CsvTest, MissingFile) {
  const std::string path = kTmp + "/no_such.csv";
  try {
    readPosesCsv(path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST_F(CsvTest, EmptyFile) {
  expectSightingsError("", 1, "", "empty file");
  expectPosesError("\n\n", 1, "", "empty file");
}

TEST_F(CsvTest, WrongHeader) {
  expectSightingsError("stamp_ns,camera,family,id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\n" , 1, "tag_id", "wrong header");
  expectPosesError("stamp_ns,x,y,z,qw,qx,qy,qz\n" + kPoseRow, 1, "qx", "wrong header");
  expectPosesError("100,1,2,3,0,0,0,1\n", 1, "stamp_ns", "wrong header");  // no header row
  expectFramesError("stamp_ns,camera,path,extra\n", 1, "extra", "wrong header");
  expectPosesError("stamp_ns,x,y,z,qx,qy,qz,qw,cov,cov\n", 1, "cov", "duplicate column");
}

TEST_F(CsvTest, WrongColumnCount) {
  expectSightingsError(kSightingsHeader + kSightingRow + "100,left,tag36h11,5,1,2,3,4,5,6,7\n", 3,
                       "c3y", "expected 12 columns");
  expectPosesError(kPosesHeader + "100,1,2,3,0,0,0,1,9\n", 2, "qw", "expected 8 columns");
  expectPosesError("stamp_ns,x,y,z,qx,qy,qz,qw,n_tags\n100,1,2,3,0,0,0,1\n", 2, "n_tags",
                   "expected 9 columns");
}

TEST_F(CsvTest, NotANumberAndTrailingJunk) {
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,5,1,2,3,4,5,six,7,8\n", 2, "c2y",
                       "column 10: expected a number, got 'six'");
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,5,1,2,3,4.5px,5,6,7,8\n", 2, "c1y",
                       "expected a number");
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,5,1,2,3,4,5,6,7,\n", 2, "c3y",
                       "expected a number, got ''");
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,5.0,1,2,3,4,5,6,7,8\n", 2, "tag_id",
                       "integer");
  expectPosesError(kPosesHeader + "100,1,2,3 4,0,0,0,1\n", 2, "z", "expected a number");
  expectPosesError("stamp_ns,x,y,z,qx,qy,qz,qw,n\n100,1,2,3,0,0,0,1,many\n", 2, "n", "expected a number");
}

TEST_F(CsvTest, StampsMustBeExactIntegers) {
  expectPosesError(kPosesHeader + "1.5e9,1,2,3,0,0,0,1\n", 2, "stamp_ns", "integer");
  expectSightingsError(kSightingsHeader + "100.0,left,tag36h11,5,1,2,3,4,5,6,7,8\n", 2, "stamp_ns", "integer");
  expectFramesError(kFramesHeader + "abc,left,images/left/1.png\n", 2, "stamp_ns", "integer");
}

TEST_F(CsvTest, NonFiniteNumbers) {
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,5,1,nan,3,4,5,6,7,8\n", 2, "c0y", "finite");
  expectPosesError(kPosesHeader + "100,inf,2,3,0,0,0,1\n", 2, "x", "finite");
  expectPosesError(kPosesHeader + "100,1,2,1e400,0,0,0,1\n", 2, "z", "expected a number");
}

TEST_F(CsvTest, NonUnitQuaternion) {
  expectPosesError(kPosesHeader + "100,1,2,3,0,0,0,1.01\n", 2, "qx", "unit norm");
  expectPosesError(kPosesHeader + kPoseRow + "200,1,2,3,0,0,0,0\n", 3, "qx", "unit norm");
}

TEST_F(CsvTest, StampOrder) {
  expectPosesError(kPosesHeader + kPoseRow + "100,1,2,3,0,0,0,1\n", 3, "stamp_ns", "strictly increasing");
  expectPosesError(kPosesHeader + kPoseRow + "99,1,2,3,0,0,0,1\n", 3, "stamp_ns", "strictly increasing");
  expectSightingsError(kSightingsHeader + kSightingRow + kSightingRow +
                           "99,left,tag36h11,5,1,2,3,4,5,6,7,8\n",
                       4, "stamp_ns", "stamps of camera 'left' must not decrease: 99 after 100");
  expectFramesError(kFramesHeader + "100,left,a.png\n50,left,b.png\n", 3, "stamp_ns", "must not decrease");
}

TEST_F(CsvTest, StampsMayGoBackBetweenCameras) {
  // Unsynchronized cameras, logged as their images arrive.
  const auto s = readSightingsCsv(write("interleaved.csv", kSightingsHeader +
                                                                "100,left,tag36h11,5,1,2,3,4,5,6,7,8\n"
                                                                "90,right,tag36h11,5,1,2,3,4,5,6,7,8\n"
                                                                "130,left,tag36h11,5,1,2,3,4,5,6,7,8\n"
                                                                "95,right,tag36h11,5,1,2,3,4,5,6,7,8\n"));
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[3].stamp_ns, 95);
  const auto f = readFramesCsv(write("interleaved_frames.csv",
                                     kFramesHeader + "100,left,a.png\n90,right,b.png\n"));
  EXPECT_EQ(f.size(), 2u);
}

TEST_F(CsvTest, EmptyLineBetweenRows) {
  expectSightingsError(kSightingsHeader + kSightingRow + "\n" + kSightingRow, 3, "", "empty line");
}

TEST_F(CsvTest, BadNamesAndIds) {
  expectSightingsError(kSightingsHeader + "100,,tag36h11,5,1,2,3,4,5,6,7,8\n", 2, "camera", "name");
  expectSightingsError(kSightingsHeader + "100,\"left\",tag36h11,5,1,2,3,4,5,6,7,8\n", 2, "camera", "name");
  expectSightingsError(kSightingsHeader + "100,left,tag36h11,-5,1,2,3,4,5,6,7,8\n", 2, "tag_id", ">= 0");
  expectFramesError(kFramesHeader + "100,left,\n", 2, "path", "empty");
  expectFramesError(kFramesHeader + "100,left,a.png\n100,left,b.png\n", 3, "", "second image");
}

TEST_F(CsvTest, WritersRefuseWhatTheReadersWouldReject) {
  const std::string path = kTmp + "/refused.csv";
  std::vector<StampedPose> poses(2);
  poses[0].stamp_ns = poses[1].stamp_ns = 5;
  EXPECT_THROW(writePosesCsv(path, poses), InputError);
  poses[1].stamp_ns = 6;
  poses[1].pose.translation().x() = std::nan("");
  EXPECT_THROW(writePosesCsv(path, poses), InputError);
  poses[1].pose.translation().x() = 0;
  EXPECT_THROW(writePosesCsv(path, poses, {"a"}, {{1.0}}), InputError);  // 1 row of extras, 2 poses
  EXPECT_THROW(writePosesCsv(path, poses, {"x"}, {{1.0}, {2.0}}), InputError);  // name taken
  std::vector<Sighting> sightings(1);
  sightings[0].camera = "left,right";
  EXPECT_THROW(writeSightingsCsv(path, sightings), InputError);
  EXPECT_FALSE(fileExists(path));  // nothing half-written
}

// ---------------------------------------------------------------- real data

bool hasFolder(const std::string& dir) {
  struct stat st {};
  return ::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

TEST(RealDataCsv, TagslamStereoSightingsAndGroundTruth) {
  const std::string dir = kData + "/tagslam-stereo";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  const auto s = readSightingsCsv(dir + "/sightings.csv");
  ASSERT_EQ(s.size(), 5712u);
  // First row: 1531196522179576276,cam1,tag36h11,304,270.9705,345.2923,275.8315,372.5580,...,287.6666,318.1254
  EXPECT_EQ(s[0].stamp_ns, 1531196522179576276);
  EXPECT_EQ(s[0].camera, "cam1");
  EXPECT_EQ(s[0].family, "tag36h11");
  EXPECT_EQ(s[0].tag_id, 304);
  EXPECT_EQ(s[0].corners_px[0], Eigen::Vector2d(270.9705, 345.2923));
  EXPECT_EQ(s[0].corners_px[1], Eigen::Vector2d(275.8315, 372.5580));
  EXPECT_EQ(s[0].corners_px[3], Eigen::Vector2d(287.6666, 318.1254));
  // Last row: 1531196584275343109,cam0,tag36h11,0,482.3780,922.7489,...,477.3218,946.1503
  EXPECT_EQ(s.back().stamp_ns, 1531196584275343109);
  EXPECT_EQ(s.back().camera, "cam0");
  EXPECT_EQ(s.back().tag_id, 0);
  EXPECT_EQ(s.back().corners_px[3], Eigen::Vector2d(477.3218, 946.1503));
  int cam0 = 0;
  for (const auto& x : s) cam0 += x.camera == "cam0";
  EXPECT_EQ(cam0, 1665);  // cut -d, -f2 | sort | uniq -c

  const auto gt = readPosesCsv(dir + "/groundtruth.csv");
  ASSERT_EQ(gt.size(), 461u);
  // 1531196522254671211,-0.211608828896,-1.72934823484,1.02969318852,0.360712678529,0.736204194183,-0.305865322789,0.484082794913
  EXPECT_EQ(gt[0].stamp_ns, 1531196522254671211);
  EXPECT_EQ(gt[0].pose.translation(), Eigen::Vector3d(-0.211608828896, -1.72934823484, 1.02969318852));
  const Eigen::Quaterniond q(0.484082794913, 0.360712678529, 0.736204194183, -0.305865322789);
  EXPECT_TRUE(gt[0].pose.linear().isApprox(q.normalized().toRotationMatrix(), 1e-12));
  EXPECT_EQ(gt.back().stamp_ns, 1531196584275343109);
}

TEST(RealDataCsv, EurocStereoGridSightings) {
  const std::string dir = kData + "/euroc-stereo-grid";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  const auto s = readSightingsCsv(dir + "/sightings.csv");
  ASSERT_EQ(s.size(), 1948u);
  // 1403709385487836928,cam0,tag36h11,6,274.6642456055,57.4390258789,235.9239044189,51.5984153748,...
  EXPECT_EQ(s[0].stamp_ns, 1403709385487836928);
  EXPECT_EQ(s[0].camera, "cam0");
  EXPECT_EQ(s[0].tag_id, 6);
  EXPECT_EQ(s[0].corners_px[0], Eigen::Vector2d(274.6642456055, 57.4390258789));
  EXPECT_EQ(s[0].corners_px[1], Eigen::Vector2d(235.9239044189, 51.5984153748));
  EXPECT_EQ(s.back().stamp_ns, 1403709386937837056);
  EXPECT_EQ(s.back().camera, "cam1");
  EXPECT_EQ(s.back().tag_id, 35);
  EXPECT_EQ(s.back().corners_px[3], Eigen::Vector2d(163.4942169189, 275.2053222656));
}

TEST(RealDataCsv, RealSightingsSurviveAWriteReadRoundTrip) {
  const std::string dir = kData + "/euroc-stereo-grid";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  ::mkdir(VISUALLOC_TEST_TMP, 0755);
  ::mkdir(kTmp.c_str(), 0755);
  const auto s = readSightingsCsv(dir + "/sightings.csv");
  const std::string path = kTmp + "/euroc_sightings_copy.csv";
  writeSightingsCsv(path, s);
  const auto back = readSightingsCsv(path);
  ASSERT_EQ(back.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(back[i].corners_px[k], s[i].corners_px[k]);
}

}  // namespace
}  // namespace visualloc
