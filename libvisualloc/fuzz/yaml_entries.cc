// Fuzz entries of the YAML readers: map.yaml, rig.yaml (io/yaml_files.h) and
// the simulator's scenarios (sim/scenario.h). Oracle beyond "no crash": what
// the reader accepts, its writer writes and the reader reads back the same.
#include <cmath>
#include <string>

#include "fuzz_entries.h"
#include "visualloc/core/error.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {
namespace fuzz {
namespace {

std::string textOf(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The writers must accept what the readers accepted: their InputError here is a bug.
template <typename F>
auto mustNotReject(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    oracleFailed(std::string(what) + " rejected what the reader accepted: " + e.what());
  }
}

}  // namespace

Outcome mapYaml(const std::uint8_t* data, std::size_t size) {
  TagMap map;
  try {
    map = parseTagMap(textOf(data, size), "fuzz_map.yaml");
  } catch (const InputError&) {
    return Outcome::kRejected;
  }
  const std::string written = mustNotReject("tagMapToYaml", [&] { return tagMapToYaml(map); });
  const TagMap back = mustNotReject("parseTagMap of the written map",
                                    [&] { return parseTagMap(written, "written_map.yaml"); });
  if (back.size() != map.size()) oracleFailed("tag count changed on re-reading the written map");
  for (std::size_t i = 0; i < map.size(); ++i) {
    const MapTag &a = map.tags()[i], &b = back.tags()[i];
    if (a.id != b.id || a.family != b.family || a.size_m != b.size_m ||
        a.T_map_tag.translation() != b.T_map_tag.translation() ||
        !a.T_map_tag.linear().isApprox(b.T_map_tag.linear(), 1e-12))
      oracleFailed("tag " + std::to_string(i) + " changed on re-reading the written map");
  }
  return Outcome::kAccepted;
}

Outcome rigYaml(const std::uint8_t* data, std::size_t size) {
  Rig rig;
  try {
    rig = parseRig(textOf(data, size), "fuzz_rig.yaml");
  } catch (const InputError&) {
    return Outcome::kRejected;
  }
  const std::string written = mustNotReject("rigToYaml", [&] { return rigToYaml(rig); });
  const Rig back = mustNotReject("parseRig of the written rig",
                                 [&] { return parseRig(written, "written_rig.yaml"); });
  if (back.cameras.size() != rig.cameras.size()) oracleFailed("camera count changed on re-reading");
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const RigCamera &a = rig.cameras[i], &b = back.cameras[i];
    const CameraIntrinsics &ka = a.model.intrinsics(), &kb = b.model.intrinsics();
    if (a.name != b.name || ka.width_px != kb.width_px || ka.height_px != kb.height_px ||
        ka.fx != kb.fx || ka.fy != kb.fy || ka.cx != kb.cx || ka.cy != kb.cy ||
        ka.model != kb.model || ka.coefficients != kb.coefficients ||
        a.T_base_camera.translation() != b.T_base_camera.translation() ||
        !a.T_base_camera.linear().isApprox(b.T_base_camera.linear(), 1e-12))
      oracleFailed("camera " + std::to_string(i) + " changed on re-reading the written rig");
    // An accepted camera projects its optical axis onto the principal point,
    // and undistorting pixels (OpenCV, iterative) terminates.
    Eigen::Vector2d px;
    if (!a.model.project(Eigen::Vector3d(0, 0, 1), &px) || !px.allFinite())
      oracleFailed("camera " + std::to_string(i) + " cannot project its optical axis");
    a.model.undistortToNormalized({Eigen::Vector2d(0, 0), px,
                                   Eigen::Vector2d(ka.width_px - 1, ka.height_px - 1)});
  }
  return Outcome::kAccepted;
}

Outcome scenarioYaml(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> dirs = builtinScenarioDirs();
  try {
    parseScenario(textOf(data, size), "fuzz_scenario.yaml", dirs.empty() ? "." : dirs.front());
  } catch (const InputError&) {
    return Outcome::kRejected;
  }
  return Outcome::kAccepted;
}

}  // namespace fuzz
}  // namespace visualloc
