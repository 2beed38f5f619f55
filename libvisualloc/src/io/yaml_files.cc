// map.yaml and rig.yaml (doc/formats.md "File formats"): strict readers, writers
// that check their own output with the readers.
#include "visualloc/io/yaml_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "io/strict_yaml.h"
#include "io/tag_map_yaml.h"
#include "io/text_format.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

using io_internal::YamlField;
using io_internal::YamlMapping;

constexpr double kQuaternionNormTolerance = 1e-3;  // |q| must lie in 1 +- this

Eigen::Vector3d readPosition(const YamlField& f) {
  const std::vector<double> v = f.asFiniteDoubleList(3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

// [x, y, z, w], |q| within 1 +- 1e-3 (a zero quaternion is caught here too);
// returned normalized.
Eigen::Quaterniond readOrientation(const YamlField& f) {
  const std::vector<double> v = f.asFiniteDoubleList(4);
  const Eigen::Quaterniond q = quaternionFromXyzw({v[0], v[1], v[2], v[3]});
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance))
    f.fail("quaternion [x, y, z, w] must have unit norm (within 1e-3), got norm " +
           io_internal::formatDouble(norm));
  return q.normalized();
}

// ---- writing ----

bool isPlainYamlName(const std::string& s) {
  if (s.empty() || s.front() == '-' || s.front() == '.') return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  // Words YAML reads as null or as something other than a text.
  static const char* const kSpecial[] = {"null", "Null", "NULL", "true", "True", "TRUE",
                                         "false", "False", "FALSE", "yes", "Yes", "YES",
                                         "no", "No", "NO", "on", "On", "ON", "off", "Off", "OFF"};
  for (const char* w : kSpecial)
    if (s == w) return false;
  return true;
}

std::string yamlText(const std::string& s) {
  if (isPlainYamlName(s)) return s;
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

template <typename Container>
std::string yamlNumberList(const Container& values) {
  std::string out = "[";
  bool first = true;
  for (const double v : values) {
    if (!first) out += ", ";
    first = false;
    io_internal::appendDouble(&out, v);
  }
  return out + "]";
}

std::array<double, 4> orientationXyzw(const Pose3& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // same rotation; w >= 0 reads more easily
  return quaternionToXyzw(q);
}

std::array<double, 3> positionXyz(const Pose3& T) {
  return {T.translation().x(), T.translation().y(), T.translation().z()};
}

// Re-reads generated text so that a writer never produces a file its reader
// rejects (a NaN pose, an invalid name, a duplicate id, ...).
template <typename Parse>
void checkGenerated(const std::string& text, const char* what, Parse parse) {
  try {
    parse(text, std::string("<generated ") + what + ">");
  } catch (const InputError& e) {
    // The message already names the key; e.g. "cannot write rig.yaml:
    // <generated rig.yaml>:4: key 'cameras[0].image_width': must be > 0 pixels".
    throw InputError(std::string("cannot write ") + what + ": " + e.what());
  }
}

}  // namespace

// ---------------------------------------------------------------- map.yaml

TagMap io_internal::parseTagMapWithExtraKeys(const std::string& yaml_text, const std::string& source_name,
                                             const std::vector<std::string>& extra_tag_keys,
                                             const std::function<void(std::size_t, const YamlMapping&)>& on_tag) {
  const YAML::Node root = io_internal::parseYamlDocument(yaml_text, source_name);
  const YamlField root_field(source_name, root, "", std::max(1, root.Mark().line + 1));
  const YamlMapping top(root_field, {"frame_id", "default_family", "default_size", "tags"});

  TagMap map;
  map.frame_id = top.required("frame_id").asName();
  map.default_family = top.required("default_family").asName();
  map.default_size_m = top.required("default_size").asPositiveDouble();

  const YamlField tags = top.required("tags");
  const std::size_t n = tags.sequenceSize();
  std::unordered_map<TagId, int> first_line;  // -> the line of its first entry
  for (std::size_t i = 0; i < n; ++i) {
    const YamlField entry = tags.element(i);
    std::vector<std::string> allowed = {"id", "family", "size", "position", "orientation"};
    allowed.insert(allowed.end(), extra_tag_keys.begin(), extra_tag_keys.end());
    const YamlMapping tag_keys(entry, allowed);
    MapTag tag;
    const YamlField id = tag_keys.required("id");
    tag.id = id.asInt();
    if (tag.id < 0) id.fail("tag ids are >= 0, got " + std::to_string(tag.id));
    tag.family = tag_keys.has("family") ? tag_keys.get("family").asName() : map.default_family;
    tag.size_m =
        tag_keys.has("size") ? tag_keys.get("size").asPositiveDouble() : map.default_size_m;
    const Eigen::Vector3d t = readPosition(tag_keys.required("position"));
    const Eigen::Quaterniond q = readOrientation(tag_keys.required("orientation"));
    tag.T_map_tag = makePose(t, q);
    const auto [it, inserted] = first_line.emplace(tag.tagId(), id.line());
    if (!inserted || !map.add(tag))
      id.fail("duplicate tag id " + std::to_string(tag.id) + " in family " + tag.family +
              " (first at line " + std::to_string(it->second) + ")");
    if (on_tag) on_tag(i, tag_keys);
  }
  return map;
}

TagMap parseTagMap(const std::string& yaml_text, const std::string& source_name) {
  return io_internal::parseTagMapWithExtraKeys(yaml_text, source_name, {}, nullptr);
}

TagMap loadTagMap(const std::string& path) { return parseTagMap(readWholeFile(path), path); }

std::string tagMapToYaml(const TagMap& map) {
  std::string out;
  out += "frame_id: " + yamlText(map.frame_id) + "\n";
  out += "default_family: " + yamlText(map.default_family) + "\n";
  out += "default_size: " + io_internal::formatDouble(map.default_size_m) + "\n";
  if (map.tags().empty()) {
    out += "tags: []\n";
  } else {
    out += "tags:\n";
  }
  for (const MapTag& tag : map.tags()) {
    out += "  - id: " + std::to_string(tag.id) + "\n";
    if (tag.family != map.default_family) out += "    family: " + yamlText(tag.family) + "\n";
    // Written unless it is bit-identical to the default, so the round trip is exact.
    if (tag.size_m != map.default_size_m)
      out += "    size: " + io_internal::formatDouble(tag.size_m) + "\n";
    out += "    position: " + yamlNumberList(positionXyz(tag.T_map_tag)) + "\n";
    out += "    orientation: " + yamlNumberList(orientationXyzw(tag.T_map_tag)) + "\n";
  }
  checkGenerated(out, "map.yaml", parseTagMap);
  return out;
}

void saveTagMap(const TagMap& map, const std::string& path) {
  writeFileAtomically(path, tagMapToYaml(map));
}

// ---------------------------------------------------------------- rig.yaml

namespace {

// K row-major [fx, 0, cx, 0, fy, cy, 0, 0, 1] (ROS CameraInfo K, no skew).
void readCameraMatrix(const YamlField& f, CameraIntrinsics* k) {
  const std::vector<double> K = f.asFiniteDoubleList(9);
  static const int kZeroIndex[] = {1, 3, 6, 7};
  for (const int i : kZeroIndex)
    if (K[i] != 0.0)
      f.element(i).fail("camera_matrix is [fx, 0, cx, 0, fy, cy, 0, 0, 1] (row-major, no skew): "
                        "element " + std::to_string(i) + " must be 0, got " +
                        io_internal::formatDouble(K[i]));
  if (K[8] != 1.0)
    f.element(8).fail("camera_matrix is [fx, 0, cx, 0, fy, cy, 0, 0, 1]: element 8 must be 1, got " +
                      io_internal::formatDouble(K[8]));
  if (!(K[0] > 0.0)) f.element(0).fail("fx must be > 0, got " + io_internal::formatDouble(K[0]));
  if (!(K[4] > 0.0)) f.element(4).fail("fy must be > 0, got " + io_internal::formatDouble(K[4]));
  k->fx = K[0];
  k->cx = K[2];
  k->fy = K[4];
  k->cy = K[5];
}

// 1..65536 pixels: beyond, pixel arithmetic (width * height * channels) in
// int overflows, and no camera has such images.
int readImageSize(const YamlField& f) {
  const int v = f.asInt();
  if (v <= 0) f.fail("must be > 0 pixels, got " + std::to_string(v));
  if (v > 65536) f.fail("must be <= 65536 pixels, got " + std::to_string(v));
  return v;
}

// Coefficient counts: equidistant 4 (k1..k4), plumb_bob 5 (k1 k2 p1 p2 k3) or
// 4 (k3 = 0, as Kalibr writes radtan), none 0.
void readDistortion(const YamlField& model_field, const YamlField& coeff_field,
                    CameraIntrinsics* k) {
  const std::string name = model_field.asString();
  if (!parseDistortionModel(name, &k->model))
    model_field.fail("unknown distortion model '" + name +
                     "' (known: plumb_bob, equidistant, none; aliases radtan, fisheye)");
  k->coefficients = coeff_field.asFiniteDoubleList();
  const std::size_t n = k->coefficients.size();
  const auto want = static_cast<std::size_t>(distortionCoefficientCount(k->model));
  const bool ok = n == want || (k->model == DistortionModel::kPlumbBob && n == 4);
  if (!ok)
    coeff_field.fail("distortion model " + distortionModelName(k->model) + " takes " +
                     (k->model == DistortionModel::kPlumbBob ? std::string("5 (k1 k2 p1 p2 k3) or 4")
                                                             : std::to_string(want)) +
                     " coefficients, got " + std::to_string(n));
}

}  // namespace

Rig parseRig(const std::string& yaml_text, const std::string& source_name) {
  const YAML::Node root = io_internal::parseYamlDocument(yaml_text, source_name);
  const YamlField root_field(source_name, root, "", std::max(1, root.Mark().line + 1));
  const YamlMapping top(root_field, {"base_frame", "cameras"});

  Rig rig;
  rig.base_frame = top.required("base_frame").asName();
  const YamlField cameras = top.required("cameras");
  const std::size_t n = cameras.sequenceSize();
  if (n == 0) cameras.fail("a rig needs at least one camera");
  for (std::size_t i = 0; i < n; ++i) {
    const YamlField entry = cameras.element(i);
    const YamlMapping keys(entry, {"name", "image_width", "image_height", "camera_matrix",
                                   "distortion_model", "distortion_coefficients", "position",
                                   "orientation", "intrinsics_sigma", "time_offset_s"});
    RigCamera cam;
    const YamlField name = keys.required("name");
    cam.name = name.asName();
    if (const RigCamera* other = rig.find(cam.name))
      name.fail("duplicate camera name '" + other->name + "'");
    CameraIntrinsics k;
    k.width_px = readImageSize(keys.required("image_width"));
    k.height_px = readImageSize(keys.required("image_height"));
    readCameraMatrix(keys.required("camera_matrix"), &k);
    readDistortion(keys.required("distortion_model"), keys.required("distortion_coefficients"), &k);
    const Eigen::Vector3d t = readPosition(keys.required("position"));
    const Eigen::Quaterniond q = readOrientation(keys.required("orientation"));
    try {
      cam.model = CameraModel(k);
    } catch (const InputError& e) {  // CameraModel knows no file: add it here
      entry.fail(std::string("unusable camera intrinsics: ") + e.what());
    }
    cam.T_base_camera = makePose(t, q);
    if (keys.has("intrinsics_sigma")) {
      // fx, fy, cx, cy [px], then one per distortion coefficient; each >= 0.
      const YamlField f = keys.get("intrinsics_sigma");
      const int want = 4 + static_cast<int>(k.coefficients.size());
      if (f.sequenceSize() != static_cast<std::size_t>(want))
        f.fail("intrinsics_sigma lists the standard deviations of fx, fy, cx, cy and the " +
               std::to_string(k.coefficients.size()) + " distortion coefficients: " + std::to_string(want) +
               " values, got " + std::to_string(f.sequenceSize()));
      cam.intrinsics_sigma = f.asFiniteDoubleList(want);
      for (int j = 0; j < want; ++j)
        if (!(cam.intrinsics_sigma[j] >= 0.0))
          f.element(j).fail("a standard deviation must be >= 0, got " +
                            io_internal::formatDouble(cam.intrinsics_sigma[j]));
    }
    if (keys.has("time_offset_s")) {
      // true capture time = stamp + time_offset_s; a clock a second off is a broken log
      const YamlField f = keys.get("time_offset_s");
      cam.time_offset_s = f.asFiniteDouble();
      if (!(std::abs(cam.time_offset_s) <= 1.0))
        f.fail("must lie within -1..1 s, got " + io_internal::formatDouble(cam.time_offset_s));
    }
    rig.cameras.push_back(std::move(cam));
  }
  return rig;
}

Rig loadRig(const std::string& path) { return parseRig(readWholeFile(path), path); }

std::string rigToYaml(const Rig& rig) {
  std::string out;
  out += "base_frame: " + yamlText(rig.base_frame) + "\n";
  out += rig.cameras.empty() ? "cameras: []\n" : "cameras:\n";
  for (const RigCamera& cam : rig.cameras) {
    const CameraIntrinsics& k = cam.model.intrinsics();
    const std::array<double, 9> K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
    out += "  - name: " + yamlText(cam.name) + "\n";
    out += "    image_width: " + std::to_string(k.width_px) + "\n";
    out += "    image_height: " + std::to_string(k.height_px) + "\n";
    out += "    camera_matrix: " + yamlNumberList(K) + "\n";
    out += "    distortion_model: " + distortionModelName(k.model) + "\n";
    out += "    distortion_coefficients: " + yamlNumberList(k.coefficients) + "\n";
    out += "    position: " + yamlNumberList(positionXyz(cam.T_base_camera)) + "\n";
    out += "    orientation: " + yamlNumberList(orientationXyzw(cam.T_base_camera)) + "\n";
    if (!cam.intrinsics_sigma.empty()) out += "    intrinsics_sigma: " + yamlNumberList(cam.intrinsics_sigma) + "\n";
    if (cam.time_offset_s != 0.0)
      out += "    time_offset_s: " + io_internal::formatDouble(cam.time_offset_s) + "\n";
  }
  checkGenerated(out, "rig.yaml", parseRig);
  return out;
}

void saveRig(const Rig& rig, const std::string& path) { writeFileAtomically(path, rigToYaml(rig)); }

}  // namespace visualloc
