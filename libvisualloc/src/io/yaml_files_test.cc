// map.yaml and rig.yaml: round trips, one test per class of error (each
// checks that the error names the file, the 1-based line and the key), and
// the shipped real-data files, with values read from them by eye.
#include "visualloc/io/yaml_files.h"

#include <sys/stat.h>

#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

const std::string kTmp = VISUALLOC_TEST_TMP "/io_yaml";
const std::string kData = VISUALLOC_SHARED_DATA;

void makeTmp() {
  ::mkdir(VISUALLOC_TEST_TMP, 0755);
  ::mkdir(kTmp.c_str(), 0755);
}

// Runs f, expects an InputError whose file, line and key are the given ones
// and whose message names all three (file:line and 'key').
void expectError(const std::function<void()>& f, const std::string& file, int line,
                 const std::string& key, const std::string& message_part = "") {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown (expected " << file << ":" << line << " key " << key
                  << ")";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.key(), key) << what;
    const std::string where = line > 0 ? file + ":" + std::to_string(line) + ": " : file + ": ";
    EXPECT_EQ(what.rfind(where, 0), 0u) << what;
    if (!key.empty()) EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
    if (!message_part.empty()) EXPECT_NE(what.find(message_part), std::string::npos) << what;
  }
}

void expectMapError(const std::string& yaml, int line, const std::string& key,
                    const std::string& message_part = "") {
  SCOPED_TRACE(yaml);
  expectError([&] { parseTagMap(yaml, "test_map.yaml"); }, "test_map.yaml", line, key,
              message_part);
}

void expectRigError(const std::string& yaml, int line, const std::string& key,
                    const std::string& message_part = "") {
  SCOPED_TRACE(yaml);
  expectError([&] { parseRig(yaml, "test_rig.yaml"); }, "test_rig.yaml", line, key, message_part);
}

// A valid map; tags[1] is on lines 8-12.
const std::string kMapHead =
    "frame_id: map\n"                                  // 1
    "default_family: tag36h11\n"                       // 2
    "default_size: 0.2\n"                              // 3
    "tags:\n"                                          // 4
    "  - id: 5\n"                                      // 5
    "    position: [10.0, 2.5, 1.2]\n"                 // 6
    "    orientation: [0.5, 0.5, 0.5, 0.5]\n";         // 7

std::string mapWithTag(const std::string& tag_body) { return kMapHead + tag_body; }

// ---------------------------------------------------------------- map: valid

TEST(MapYaml, ReadsDesignExampleWithDefaultsAndOverrides) {
  const TagMap map = parseTagMap(mapWithTag("  - id: 7\n"
                                            "    family: tag25h9\n"
                                            "    size: 0.1\n"
                                            "    position: [1, 2, 3]\n"
                                            "    orientation: [0, 0, 0, 1]\n"
                                            "  - id: 7\n"  // same id, other family: fine
                                            "    position: [0, 0, 0]\n"
                                            "    orientation: [0, 0, 1, 0]\n"),
                                 "m.yaml");
  EXPECT_EQ(map.frame_id, "map");
  EXPECT_EQ(map.default_family, "tag36h11");
  EXPECT_DOUBLE_EQ(map.default_size_m, 0.2);
  ASSERT_EQ(map.size(), 3u);
  const MapTag* t5 = map.find("tag36h11", 5);
  ASSERT_NE(t5, nullptr);
  EXPECT_DOUBLE_EQ(t5->size_m, 0.2);  // default_size
  EXPECT_TRUE(t5->T_map_tag.translation().isApprox(Eigen::Vector3d(10.0, 2.5, 1.2)));
  // [0.5, 0.5, 0.5, 0.5] (x,y,z,w) is the rotation x->y, y->z, z->x.
  Eigen::Matrix3d R;
  R << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(t5->T_map_tag.linear().isApprox(R, 1e-12)) << t5->T_map_tag.linear();
  const MapTag* t7 = map.find("tag25h9", 7);
  ASSERT_NE(t7, nullptr);
  EXPECT_DOUBLE_EQ(t7->size_m, 0.1);
  const MapTag* t7b = map.find("tag36h11", 7);
  ASSERT_NE(t7b, nullptr);
  // [0, 0, 1, 0]: 180 deg about z.
  EXPECT_TRUE(t7b->T_map_tag.linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix(), 1e-12));
}

TEST(MapYaml, AcceptsNearUnitQuaternionAndNormalizesIt) {
  const TagMap map = parseTagMap(mapWithTag("  - id: 6\n"
                                            "    position: [0, 0, 0]\n"
                                            "    orientation: [0, 0, 0, 1.0009]\n"),
                                 "m.yaml");
  const Eigen::Matrix3d R = map.find("tag36h11", 6)->T_map_tag.linear();
  EXPECT_TRUE(R.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(MapYaml, EmptyTagListIsAnEmptyMap) {
  const TagMap map = parseTagMap("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags: []\n", "m");
  EXPECT_EQ(map.size(), 0u);
}

Pose3 somePose(double a, double b, double c, const Eigen::Vector3d& t) {
  Pose3 T = Pose3::Identity();
  T.linear() = (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

TEST(MapYaml, RoundTripIsExactInTranslationAndSize) {
  makeTmp();
  TagMap map;
  map.frame_id = "warehouse";
  map.default_family = "tag36h11";
  map.default_size_m = 0.1 + 0.2;  // 0.30000000000000004: needs 17 digits
  const double odd[] = {1.0 / 3.0, -2.0 / 7.0, 1e-17, 123456.789012345678, -0.0, M_PI};
  for (int i = 0; i < 6; ++i) {
    MapTag t;
    t.id = i * 97;
    t.family = i % 2 ? "tag36h11" : "tagStandard41h12";
    t.size_m = i == 3 ? map.default_size_m : 0.05 * (i + 1) + 1e-16 * i;
    t.T_map_tag = somePose(0.3 * i - 1.0, 0.2 * i - 0.5, 0.7 * i, Eigen::Vector3d(odd[i], odd[(i + 1) % 6], odd[(i + 2) % 6]));
    ASSERT_TRUE(map.add(t));
  }
  const std::string path = kTmp + "/round_trip_map.yaml";
  saveTagMap(map, path);
  const TagMap back = loadTagMap(path);
  EXPECT_EQ(back.frame_id, map.frame_id);
  EXPECT_EQ(back.default_family, map.default_family);
  EXPECT_EQ(back.default_size_m, map.default_size_m);
  ASSERT_EQ(back.size(), map.size());
  for (std::size_t i = 0; i < map.size(); ++i) {
    const MapTag& a = map.tags()[i];
    const MapTag& b = back.tags()[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.family, a.family);
    EXPECT_EQ(b.size_m, a.size_m);  // bit-exact: full precision
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b.T_map_tag.translation()[k], a.T_map_tag.translation()[k]);
    EXPECT_LT((b.T_map_tag.linear() - a.T_map_tag.linear()).cwiseAbs().maxCoeff(), 1e-15);
  }
  // No tmp file is left next to the output.
  EXPECT_FALSE(fileExists(path + ".tmp"));
}

TEST(MapYaml, WriterRefusesWhatTheReaderWouldReject) {
  TagMap map;
  map.default_size_m = -1.0;
  EXPECT_THROW(tagMapToYaml(map), InputError);
  TagMap bad_pose;
  MapTag t;
  t.id = 1;
  t.size_m = 0.2;
  t.T_map_tag.translation().x() = std::nan("");
  bad_pose.add(t);
  EXPECT_THROW(tagMapToYaml(bad_pose), InputError);
  TagMap bad_name;
  bad_name.frame_id = "my map";
  EXPECT_THROW(tagMapToYaml(bad_name), InputError);
}

// ---------------------------------------------------------------- map: errors

TEST(MapYamlErrors, UnknownTopLevelKey) {
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ndefualt_size: 0.3\ntags: []\n",
                 4, "defualt_size", "unknown key");
}

TEST(MapYamlErrors, UnknownTagKey) {
  expectMapError(mapWithTag("  - id: 6\n"
                            "    position: [0, 0, 0]\n"
                            "    orientaton: [0, 0, 0, 1]\n"),
                 10, "tags[1].orientaton", "unknown key");
}

TEST(MapYamlErrors, MissingTopLevelKey) {
  expectMapError("frame_id: map\ndefault_family: tag36h11\ntags: []\n", 1, "default_size",
                 "missing key");
}

TEST(MapYamlErrors, MissingTagKey) {
  expectMapError(mapWithTag("  - id: 6\n"
                            "    position: [0, 0, 0]\n"),
                 8, "tags[1].orientation", "missing key");
}

TEST(MapYamlErrors, DuplicateKeyInOneMapping) {
  expectMapError(mapWithTag("  - id: 6\n"
                            "    position: [0, 0, 0]\n"
                            "    orientation: [0, 0, 0, 1]\n"
                            "    position: [1, 0, 0]\n"),
                 11, "tags[1].position", "duplicate key");
}

TEST(MapYamlErrors, WrongTypes) {
  expectMapError(mapWithTag("  - id: five\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 8, "tags[1].id", "integer");
  expectMapError(mapWithTag("  - id: 6.5\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 8, "tags[1].id", "integer");
  expectMapError(mapWithTag("  - id: 6\n    position: 5\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position", "list");
  expectMapError(mapWithTag("  - id: 6\n    position: [0, zero, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position[1]", "number");
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags: 3\n", 4,
                 "tags", "list");
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags:\n", 4,
                 "tags", "list");
  expectMapError("frame_id: [map]\ndefault_family: tag36h11\ndefault_size: 0.2\ntags: []\n", 1,
                 "frame_id", "text");
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags: [5]\n", 4,
                 "tags[0]", "mapping");
}

TEST(MapYamlErrors, DuplicateTagIdInOneFamily) {
  expectMapError(mapWithTag("  - id: 6\n"
                            "    position: [0, 0, 0]\n"
                            "    orientation: [0, 0, 0, 1]\n"
                            "  - id: 5\n"  // line 11; tag 5 is on line 5
                            "    family: tag36h11\n"
                            "    position: [1, 0, 0]\n"
                            "    orientation: [0, 0, 0, 1]\n"),
                 11, "tags[2].id", "duplicate tag id 5 in family tag36h11 (first at line 5)");
}

TEST(MapYamlErrors, NonUnitAndZeroQuaternions) {
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1.01]\n"),
                 10, "tags[1].orientation", "unit norm");
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 0]\n"),
                 10, "tags[1].orientation", "unit norm");
}

TEST(MapYamlErrors, NonPositiveSizes) {
  expectMapError(mapWithTag("  - id: 6\n    size: -0.2\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].size", "> 0");
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0\ntags: []\n", 3,
                 "default_size", "> 0");
}

TEST(MapYamlErrors, NanAndInfinity) {
  expectMapError(mapWithTag("  - id: 6\n    position: [0, .nan, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position[1]", "finite");
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0, -.inf]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position[2]", "finite");
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0, 1e999]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position[2]", "number");
  expectMapError(mapWithTag("  - id: 6\n    size: nan\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].size", "finite");
}

TEST(MapYamlErrors, WrongListLengths) {
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].position", "3 numbers");
  expectMapError(mapWithTag("  - id: 6\n    position: [0, 0, 0]\n    orientation: [0, 0, 1]\n"),
                 10, "tags[1].orientation", "4 numbers");
}

TEST(MapYamlErrors, NegativeIdAndBadNames) {
  expectMapError(mapWithTag("  - id: -1\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 8, "tags[1].id", ">= 0");
  expectMapError(mapWithTag("  - id: 6\n    family: \"tag 36h11\"\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n"),
                 9, "tags[1].family", "name");
}

TEST(MapYamlErrors, MalformedYaml) {
  // The flow list opened on line 6 is never closed; yaml-cpp reports line 7.
  expectMapError("frame_id: map\ndefault_family: tag36h11\ndefault_size: 0.2\ntags:\n  - id: 5\n"
                 "    position: [10.0, 2.5, 1.2\n    orientation: [0.5, 0.5, 0.5, 0.5]\n",
                 7, "", "malformed YAML");
  expectMapError("frame_id: map\n  bad indentation: 1\n", 2, "", "malformed YAML");
}

TEST(MapYamlErrors, EmptyOrNotAMapping) {
  expectMapError("", 1, "", "empty");
  expectMapError("# only a comment\n", 1, "", "empty");
  expectMapError("- 1\n- 2\n", 1, "", "mapping");
  // The second document starts at the '---' on line 8.
  expectMapError(kMapHead + "---\nframe_id: map\n", 8, "", "exactly one document");
}

TEST(MapYamlErrors, StrayTokensThatEndTheDocumentEarly) {
  // yaml-cpp 0.7 ends a document silently at these (dropping every tag
  // after them) or, for LoadAll and a stray ',', loops forever; both must be
  // errors here, reported at or just after the stray token (line 8).
  expectMapError(kMapHead + "%  - id: 6\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n",
                 9, "", "exactly one document");
  expectMapError(kMapHead + "...\n  - id: 6\n    position: [0, 0, 0]\n    orientation: [0, 0, 0, 1]\n",
                 9, "", "exactly one document");
  expectMapError(",\n", 1, "", "");
  expectMapError("- a\n, - b\n", 2, "", "exactly one document");
}

TEST(MapYamlErrors, MissingFileIsNamed) {
  const std::string path = kTmp + "/no_such_map.yaml";
  expectError([&] { loadTagMap(path); }, path, 0, "", "not found");
}

// ---------------------------------------------------------------- rig

// A valid two-camera rig; cameras[1] starts on line 12.
const std::string kRigHead =
    "base_frame: base_link\n"                                                  // 1
    "cameras:\n"                                                               // 2
    "  - name: left\n"                                                         // 3
    "    image_width: 640\n"                                                   // 4
    "    image_height: 480\n"                                                  // 5
    "    camera_matrix: [500, 0, 320, 0, 501, 240, 0, 0, 1]\n"                 // 6
    "    distortion_model: plumb_bob\n"                                        // 7
    "    distortion_coefficients: [-0.1, 0.01, 0.001, -0.002, 0.0005]\n"       // 8
    "    position: [0.30, 0.10, 0.50]\n"                                       // 9
    "    orientation: [-0.5, 0.5, -0.5, 0.5]\n";                               // 10

// Camera 1 with one line replaced: key -> replacement line ("" drops the key).
std::string rigWithCamera1(const std::string& key, const std::string& replacement) {
  const std::vector<std::pair<std::string, std::string>> lines = {
      {"name", "  - name: right\n"},                                                // 11
      {"image_width", "    image_width: 640\n"},                                    // 12
      {"image_height", "    image_height: 480\n"},                                  // 13
      {"camera_matrix", "    camera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n"},// 14
      {"distortion_model", "    distortion_model: equidistant\n"},                  // 15
      {"distortion_coefficients", "    distortion_coefficients: [0.01, 0.002, 0.0003, 0.00004]\n"},  // 16
      {"position", "    position: [0.30, -0.10, 0.50]\n"},                          // 17
      {"orientation", "    orientation: [0.5, -0.5, 0.5, -0.5]\n"}};                // 18
  std::string out = kRigHead;
  for (const auto& [k, line] : lines) out += k == key ? replacement : line;
  return out;
}

TEST(RigYaml, ReadsRowMajorCameraMatrixAndExtrinsics) {
  const Rig rig = parseRig(rigWithCamera1("", ""), "r.yaml");
  EXPECT_EQ(rig.base_frame, "base_link");
  ASSERT_EQ(rig.cameras.size(), 2u);
  const CameraIntrinsics& k = rig.cameras[0].model.intrinsics();
  EXPECT_EQ(rig.cameras[0].name, "left");
  EXPECT_EQ(k.width_px, 640);
  EXPECT_EQ(k.height_px, 480);
  EXPECT_EQ(k.fx, 500.0);
  EXPECT_EQ(k.cx, 320.0);
  EXPECT_EQ(k.fy, 501.0);
  EXPECT_EQ(k.cy, 240.0);
  EXPECT_EQ(k.model, DistortionModel::kPlumbBob);
  EXPECT_EQ(k.coefficients, (std::vector<double>{-0.1, 0.01, 0.001, -0.002, 0.0005}));
  EXPECT_TRUE(rig.cameras[0].T_base_camera.translation().isApprox(Eigen::Vector3d(0.3, 0.1, 0.5)));
  // [-0.5, 0.5, -0.5, 0.5] is the usual optical frame of a forward camera:
  // optical z (forward) = base x, optical x (right) = base -y, optical y (down) = base -z.
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  EXPECT_TRUE(rig.cameras[0].T_base_camera.linear().isApprox(R, 1e-12))
      << rig.cameras[0].T_base_camera.linear();
  EXPECT_EQ(rig.cameras[1].model.intrinsics().model, DistortionModel::kEquidistant);
  EXPECT_EQ(rig.find("right"), &rig.cameras[1]);
}

TEST(RigYaml, RoundTripIsExact) {
  makeTmp();
  Rig rig;
  rig.base_frame = "base_footprint";
  const DistortionModel models[] = {DistortionModel::kPlumbBob, DistortionModel::kEquidistant,
                                    DistortionModel::kNone};
  for (int i = 0; i < 3; ++i) {
    CameraIntrinsics k;
    k.width_px = 640 + i;
    k.height_px = 480 - i;
    k.fx = 458.654 + 1.0 / 3.0;
    k.fy = 457.296 - 1.0 / 7.0;
    k.cx = 367.215 + 1e-9;
    k.cy = 248.375;
    k.model = models[i];
    for (int c = 0; c < distortionCoefficientCount(k.model); ++c) k.coefficients.push_back(0.1 / (c + 3) - 0.01 * i);
    RigCamera cam;
    cam.name = "cam" + std::to_string(i);
    cam.model = CameraModel(k);
    cam.T_base_camera = somePose(0.1 * i, -0.2, 1.5, Eigen::Vector3d(0.1 + 1.0 / 3.0, -0.2 * i, 1e-3 / 7.0));
    rig.cameras.push_back(cam);
  }
  const std::string path = kTmp + "/round_trip_rig.yaml";
  saveRig(rig, path);
  const Rig back = loadRig(path);
  EXPECT_EQ(back.base_frame, rig.base_frame);
  ASSERT_EQ(back.cameras.size(), rig.cameras.size());
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const CameraIntrinsics& a = rig.cameras[i].model.intrinsics();
    const CameraIntrinsics& b = back.cameras[i].model.intrinsics();
    EXPECT_EQ(back.cameras[i].name, rig.cameras[i].name);
    EXPECT_EQ(b.width_px, a.width_px);
    EXPECT_EQ(b.height_px, a.height_px);
    EXPECT_EQ(b.fx, a.fx);
    EXPECT_EQ(b.fy, a.fy);
    EXPECT_EQ(b.cx, a.cx);
    EXPECT_EQ(b.cy, a.cy);
    EXPECT_EQ(b.model, a.model);
    EXPECT_EQ(b.coefficients, a.coefficients);
    const Pose3& Ta = rig.cameras[i].T_base_camera;
    const Pose3& Tb = back.cameras[i].T_base_camera;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(Tb.translation()[c], Ta.translation()[c]);
    EXPECT_LT((Tb.linear() - Ta.linear()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(RigYaml, PlumbBobWithFourCoefficientsMeansK3Zero) {
  const Rig rig = parseRig(rigWithCamera1("distortion_model", "    distortion_model: radtan\n") ,"r");
  (void)rig;
  const Rig rig4 = parseRig(kRigHead.substr(0, kRigHead.find("    distortion_coefficients")) +
                                "    distortion_coefficients: [-0.1, 0.01, 0.001, -0.002]\n"
                                "    position: [0.30, 0.10, 0.50]\n"
                                "    orientation: [-0.5, 0.5, -0.5, 0.5]\n",
                            "r");
  EXPECT_EQ(rig4.cameras[0].model.intrinsics().coefficients,
            (std::vector<double>{-0.1, 0.01, 0.001, -0.002, 0.0}));
}

TEST(RigYamlErrors, UnknownAndMissingKeys) {
  expectRigError(rigWithCamera1("position", "    positon: [0, 0, 0]\n"), 17, "cameras[1].positon",
                 "unknown key");
  expectRigError(rigWithCamera1("position", ""), 11, "cameras[1].position", "missing key");
  expectRigError("cameras: []\n", 1, "base_frame", "missing key");
  expectRigError("base_frame: base_link\ncameras: []\n", 2, "cameras", "at least one camera");
}

TEST(RigYamlErrors, CameraMatrixLengthAndStructure) {
  expectRigError(rigWithCamera1("camera_matrix", "    camera_matrix: [500, 0, 320, 0, 500, 240, 0, 0]\n"),
                 14, "cameras[1].camera_matrix", "9 numbers");
  expectRigError(rigWithCamera1("camera_matrix", "    camera_matrix: [500, 0.5, 320, 0, 500, 240, 0, 0, 1]\n"),
                 14, "cameras[1].camera_matrix[1]", "must be 0");
  expectRigError(rigWithCamera1("camera_matrix", "    camera_matrix: [500, 0, 320, 0, 500, 240, 320, 240, 1]\n"),
                 14, "cameras[1].camera_matrix[6]", "must be 0");
  expectRigError(rigWithCamera1("camera_matrix", "    camera_matrix: [500, 0, 320, 0, 500, 240, 0, 0, 2]\n"),
                 14, "cameras[1].camera_matrix[8]", "must be 1");
  expectRigError(rigWithCamera1("camera_matrix", "    camera_matrix: [-500, 0, 320, 0, 500, 240, 0, 0, 1]\n"),
                 14, "cameras[1].camera_matrix[0]", "fx");
}

TEST(RigYamlErrors, UnknownDistortionModel) {
  expectRigError(rigWithCamera1("distortion_model", "    distortion_model: kannala_brandt\n"), 15,
                 "cameras[1].distortion_model", "unknown distortion model");
}

TEST(RigYamlErrors, WrongCoefficientCount) {
  expectRigError(rigWithCamera1("distortion_coefficients", "    distortion_coefficients: [0.1, 0.2, 0.3, 0.4, 0.5]\n"),
                 16, "cameras[1].distortion_coefficients", "takes 4 coefficients, got 5");
  expectRigError(rigWithCamera1("distortion_model", "    distortion_model: none\n"), 16,
                 "cameras[1].distortion_coefficients", "takes 0 coefficients, got 4");
}

TEST(RigYamlErrors, DuplicateCameraNames) {
  expectRigError(rigWithCamera1("name", "  - name: left\n"), 11, "cameras[1].name",
                 "duplicate camera name 'left'");
}

TEST(RigYamlErrors, BadImageSizeQuaternionAndNumbers) {
  expectRigError(rigWithCamera1("image_width", "    image_width: 0\n"), 12, "cameras[1].image_width", "> 0");
  expectRigError(rigWithCamera1("image_height", "    image_height: 480.5\n"), 13, "cameras[1].image_height", "integer");
  expectRigError(rigWithCamera1("orientation", "    orientation: [1, 1, 0, 0]\n"), 18, "cameras[1].orientation", "unit norm");
  expectRigError(rigWithCamera1("position", "    position: [0, .inf, 0]\n"), 17, "cameras[1].position[1]", "finite");
  expectRigError(rigWithCamera1("distortion_coefficients", "    distortion_coefficients: [0.1, .nan, 0.3, 0.4]\n"),
                 16, "cameras[1].distortion_coefficients[1]", "finite");
  expectRigError(rigWithCamera1("name", "  - name: front left\n"), 11, "cameras[1].name", "name");
}

TEST(RigYamlErrors, MalformedYaml) {
  expectRigError(rigWithCamera1("position", "    position: [0, 0, 0\n"), 18, "", "malformed YAML");
}

TEST(RigYaml, WriterRefusesAnUnsetCamera) {
  Rig rig;
  rig.cameras.push_back(RigCamera{"cam0", CameraModel(), Pose3::Identity()});  // width 0
  EXPECT_THROW(rigToYaml(rig), InputError);
}

// ---------------------------------------------------------------- real data

bool hasFolder(const std::string& dir) {
  struct stat st {};
  return ::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

TEST(RealDataYaml, TagslamStereoMapAndRigs) {
  const std::string dir = kData + "/tagslam-stereo";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  const TagMap map = loadTagMap(dir + "/map.yaml");
  EXPECT_EQ(map.frame_id, "map");
  EXPECT_EQ(map.default_size_m, 0.16);
  ASSERT_EQ(map.size(), 13u);  // "- id:" entries of the file: 0-3, 300-306, 585, 586
  const MapTag* t0 = map.find("tag36h11", 0);
  ASSERT_NE(t0, nullptr);
  EXPECT_EQ(t0->size_m, 0.16);
  EXPECT_EQ(t0->T_map_tag.translation(), Eigen::Vector3d(1.15154783, 0.512154115, 0.585972993));
  const Eigen::Quaterniond q0(t0->T_map_tag.linear());
  const double sign = q0.w() < 0 ? -1.0 : 1.0;
  EXPECT_NEAR(sign * q0.x(), 0.0769787747, 1e-8);
  EXPECT_NEAR(sign * q0.w(), 0.743963726, 1e-8);
  const MapTag* t586 = map.find("tag36h11", 586);
  ASSERT_NE(t586, nullptr);
  EXPECT_EQ(t586->T_map_tag.translation().x(), -2.090723);

  for (const char* name : {"rig.yaml", "expected_rig.yaml"}) {
    SCOPED_TRACE(name);
    const Rig rig = loadRig(dir + "/" + name);
    ASSERT_EQ(rig.cameras.size(), 2u);
    EXPECT_EQ(rig.cameras[0].name, "cam0");
    const CameraIntrinsics& k1 = rig.cameras[1].model.intrinsics();
    EXPECT_EQ(k1.width_px, 1280);
    EXPECT_EQ(k1.height_px, 1024);
    EXPECT_EQ(k1.fx, 471.126);
    EXPECT_EQ(k1.cx, 629.016);
    EXPECT_EQ(k1.fy, 471.106);
    EXPECT_EQ(k1.cy, 516.566);
    EXPECT_EQ(k1.model, DistortionModel::kEquidistant);
    EXPECT_EQ(k1.coefficients, (std::vector<double>{-0.0179247, 0.00439381, -0.000291545, -0.00076265}));
    EXPECT_TRUE(rig.cameras[0].T_base_camera.isApprox(Pose3::Identity()));
  }
  const Rig expected = loadRig(dir + "/expected_rig.yaml");
  EXPECT_EQ(expected.cameras[1].T_base_camera.translation(),
            Eigen::Vector3d(0.0815313349, 0.000811108591, -0.0729641175));
  // rig.yaml's cam1 is the README's "moved by 2.7 cm and 3 degrees".
  const Rig start = loadRig(dir + "/rig.yaml");
  const Pose3 delta = expected.cameras[1].T_base_camera.inverse() * start.cameras[1].T_base_camera;
  EXPECT_NEAR(delta.translation().norm(), 0.027, 0.002);
  EXPECT_NEAR(Eigen::AngleAxisd(delta.linear()).angle() * 180.0 / M_PI, 3.0, 0.2);
}

TEST(RealDataYaml, EurocStereoGridMapAndRigs) {
  const std::string dir = kData + "/euroc-stereo-grid";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  const TagMap map = loadTagMap(dir + "/map.yaml");
  ASSERT_EQ(map.size(), 36u);  // 6x6 AprilGrid
  EXPECT_EQ(map.default_size_m, 0.088);
  const MapTag* t35 = map.find("tag36h11", 35);
  ASSERT_NE(t35, nullptr);
  EXPECT_EQ(t35->T_map_tag.translation(), Eigen::Vector3d(0.616, 0.616, 0.0));
  EXPECT_TRUE(t35->T_map_tag.linear().isIdentity());
  // Grid pitch 0.1144 m between tag 0 and tag 1.
  EXPECT_NEAR((map.find("tag36h11", 1)->T_map_tag.translation() -
               map.find("tag36h11", 0)->T_map_tag.translation()).norm(), 0.1144, 1e-12);
  for (const char* name : {"rig.yaml", "expected_rig.yaml"}) {
    SCOPED_TRACE(name);
    const Rig rig = loadRig(dir + "/" + name);
    ASSERT_EQ(rig.cameras.size(), 2u);
    const CameraIntrinsics& k0 = rig.cameras[0].model.intrinsics();
    EXPECT_EQ(k0.width_px, 752);
    EXPECT_EQ(k0.height_px, 480);
    EXPECT_EQ(k0.fx, 458.654);
    EXPECT_EQ(k0.model, DistortionModel::kPlumbBob);
    EXPECT_EQ(k0.coefficients, (std::vector<double>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0}));
  }
  // EuRoC's baseline: 0.110 m.
  const Rig expected = loadRig(dir + "/expected_rig.yaml");
  EXPECT_NEAR(expected.cameras[1].T_base_camera.translation().norm(), 0.110, 0.001);
}

TEST(RealDataYaml, RealFilesSurviveAWriteReadRoundTrip) {
  const std::string dir = kData + "/tagslam-stereo";
  if (!hasFolder(dir)) GTEST_SKIP() << "real data not present: " << dir;
  const TagMap map = loadTagMap(dir + "/map.yaml");
  const TagMap back = parseTagMap(tagMapToYaml(map), "regenerated");
  ASSERT_EQ(back.size(), map.size());
  for (std::size_t i = 0; i < map.size(); ++i)
    EXPECT_TRUE(back.tags()[i].T_map_tag.isApprox(map.tags()[i].T_map_tag, 1e-14));
  const Rig rig = loadRig(dir + "/rig.yaml");
  const Rig rig_back = parseRig(rigToYaml(rig), "regenerated");
  EXPECT_TRUE(rig_back.cameras[1].T_base_camera.isApprox(rig.cameras[1].T_base_camera, 1e-14));
}

}  // namespace
}  // namespace visualloc
