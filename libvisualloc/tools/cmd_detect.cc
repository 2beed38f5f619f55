// visualloc detect IMAGE... [--family F]... [--decimate D]
//   [--rig rig.yaml --camera NAME [--map map.yaml] [--tag-size M]] [--json]
//
// Detects AprilTags in each image (README.md, "The command-line tool").
// CSV (default): a header line, then one row per tag,
//   path,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y
// corners in raw pixels, our convention (centre of pixel (0,0) at (0,0)),
// corner order as libapriltag's p[k] (core/tag_geometry.h).
// --json: one object per image per line:
//   {"path":..,"width":..,"height":..,"tags":[{"family":..,"id":..,
//    "corners":[[x,y]x4],"center":[x,y],"decision_margin":..,"hamming":..,
//    "size_m":..,"candidates":[{"position":[x,y,z],"orientation":[x,y,z,w],
//    "reprojection_rms_px":..}, ..]}], "T_map_camera":{..}|null}
// candidates (T_camera_tag, best first) need a rig camera and a tag size (the
// map's, else --tag-size; a tag with neither gets "candidates":[]);
// T_map_camera (position, orientation, rms_px, tags_used) needs --map too and
// is null when no mapped tag gives a pose.
// An image that cannot be read (missing, not an image, 16-bit, 2 or 4
// channels, over 8192x8192 pixels, or not the rig camera's size) is reported on stderr by path; the
// other images are still processed and the exit status is 1.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>


#include "cli_args.h"
#include "commands.h"
#include "io/image_file.h"
#include "json_writer.h"
#include "visualloc/core/error.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/pose/camera_pose.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc::cli {
namespace {

std::string num(const char* fmt, double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

std::string point2(const Eigen::Vector2d& p) { return "[" + num("%.4f", p.x()) + "," + num("%.4f", p.y()) + "]"; }

std::string poseJson(const Pose3& T) {
  const Eigen::Vector3d t = T.translation();
  const auto q = quaternionToXyzw(Eigen::Quaterniond(T.linear()).normalized());
  return "\"position\":[" + num("%.6f", t.x()) + "," + num("%.6f", t.y()) + "," + num("%.6f", t.z()) +
         "],\"orientation\":[" + num("%.9f", q[0]) + "," + num("%.9f", q[1]) + "," + num("%.9f", q[2]) + "," +
         num("%.9f", q[3]) + "]";
}

// RFC 4180: quote a field holding a comma, a quote or a line break.
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Reads an 8-bit grey or BGR image as stored (io/image_file.h); throws
// InputError naming the path.
cv::Mat loadImage(const std::string& path) { return io_internal::readImageFile(path, io_internal::ImageRead::kStrict); }

}  // namespace

int runDetect(int argc, char** argv) {
  Args args("visualloc detect IMAGE... [--family F]... [--decimate D] [--rig rig.yaml --camera NAME "
            "[--map map.yaml] [--tag-size M]] [--json]",
            {{"family", true, true, "tag family: tag36h11 (default), tag25h9, tag16h5, tagStandard41h12", "F"},
             {"decimate", true, false, "libapriltag quad_decimate, >= 1 (default 1)", "D"},
             {"max-hamming", true, false, "drop decodes with more corrected bits, 0..2 (default 1)", "N"},
             {"min-margin", true, false, "drop decodes with a lower decision margin (default 0)", "M"},
             {"rig", true, false, "rig.yaml: gives the camera model for pose candidates", "FILE"},
             {"camera", true, false, "the rig camera that took the images", "NAME"},
             {"map", true, false, "map.yaml: tag sizes, and T_map_camera from the mapped tags", "FILE"},
             {"tag-size", true, false, "black-border edge [m] of tags without a map entry", "M"},
             {"json", false, false, "one JSON object per image per line instead of CSV rows"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (args.positional().empty()) throw CliError("expects at least one image (see --help)");
  if (args.has("rig") != args.has("camera")) throw CliError("--rig and --camera go together");
  if (args.has("map") && !args.has("rig")) throw CliError("--map needs --rig and --camera (the camera model)");
  if (args.has("tag-size") && !args.has("rig")) throw CliError("--tag-size needs --rig and --camera");

  DetectorOptions dopt;
  if (args.has("family")) dopt.families = args.all("family");
  dopt.decimate = static_cast<float>(args.getDouble("decimate", 1.0));
  dopt.max_hamming = static_cast<int>(args.getInt("max-hamming", dopt.max_hamming));
  dopt.min_decision_margin = args.getDouble("min-margin", 0.0);
  std::optional<TagDetector> detector;
  try {
    detector.emplace(dopt);
  } catch (const InputError& e) {
    throw CliError(e.what());  // an option out of range is a usage error
  }

  std::optional<CameraModel> camera;
  std::optional<TagMap> map;
  std::optional<double> tag_size_m;
  if (args.has("rig")) {
    const Rig rig = loadRig(args.get("rig"));
    const RigCamera* rc = rig.find(args.get("camera"));
    if (!rc) {
      std::string names;
      for (const auto& c : rig.cameras) names += (names.empty() ? "" : ", ") + c.name;
      throw CliError("--camera " + args.get("camera") + ": no such camera in " + args.get("rig") + " (it has " +
                     names + ")");
    }
    camera = rc->model;
    if (args.has("map")) map = loadTagMap(args.get("map"));
    if (args.has("tag-size")) {
      tag_size_m = args.getDouble("tag-size", 0.0);
      if (!(*tag_size_m > 0.0 && std::isfinite(*tag_size_m))) throw CliError("--tag-size must be > 0");
    }
    if (!map && !tag_size_m) throw CliError("pose candidates need tag sizes: give --map or --tag-size");
  }

  const bool json = args.has("json");
  if (!json) std::printf("path,family,tag_id,c0x,c0y,c1x,c1y,c2x,c2y,c3x,c3y\n");
  int failed = 0;
  for (const std::string& path : args.positional()) {
    cv::Mat image;
    try {
      image = loadImage(path);
      if (camera && (image.cols != camera->width() || image.rows != camera->height()))
        throw InputError(path, 0, "",
                         "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                             " but camera " + args.get("camera") + " is " + std::to_string(camera->width()) + "x" +
                             std::to_string(camera->height()));
    } catch (const InputError& e) {
      std::fprintf(stderr, "visualloc detect: error: %s\n", e.what());
      ++failed;
      continue;
    }
    ImageView view;
    view.width = image.cols;
    view.height = image.rows;
    view.channels = image.channels();
    view.stride_bytes = static_cast<int>(image.step[0]);
    view.data = image.data;
    std::vector<TagDetection> dets;
    try {
      dets = detector->detect(view);
    } catch (const InputError& e) {  // e.g. smaller than 8x8: the detector knows no path
      std::fprintf(stderr, "visualloc detect: error: %s: %s\n", path.c_str(), e.what());
      ++failed;
      continue;
    }

    if (!json) {
      for (const auto& d : dets) {
        std::string row = csvField(path) + "," + d.family + "," + std::to_string(d.id);
        for (const auto& c : d.corners_px) row += "," + num("%.4f", c.x()) + "," + num("%.4f", c.y());
        std::printf("%s\n", row.c_str());
      }
      continue;
    }

    std::string tags = "[";
    std::vector<CameraTagObservation> observations;
    for (std::size_t i = 0; i < dets.size(); ++i) {
      const auto& d = dets[i];
      JsonObject t;
      t.add("family", d.family).add("id", d.id);
      std::string corners = "[";
      for (int k = 0; k < 4; ++k) corners += (k ? "," : "") + point2(d.corners_px[k]);
      t.raw("corners", corners + "]").raw("center", point2(d.center_px));
      t.raw("decision_margin", num("%.3f", d.decision_margin)).add("hamming", d.hamming);
      if (camera) {
        const MapTag* mt = map ? map->find(d.family, d.id) : nullptr;
        std::optional<double> size = mt ? std::optional<double>(mt->size_m) : tag_size_m;
        t.add("in_map", mt != nullptr);
        std::string cands = "[";
        if (size) {
          t.add("size_m", *size);
          const auto cs = solveTagPoseCandidates(*camera, d.corners_px, *size);
          for (std::size_t c = 0; c < cs.size(); ++c)
            cands += std::string(c ? "," : "") + "{" + poseJson(cs[c].T_camera_tag) +
                     ",\"reprojection_rms_px\":" + num("%.4f", cs[c].reprojection_rms_px) + "}";
        } else {
          t.raw("size_m", "null");
        }
        t.raw("candidates", cands + "]");
      }
      tags += (i ? "," : "") + t.str();
      observations.push_back({d.family, d.id, d.corners_px});
    }
    JsonObject line;
    line.add("path", path).add("width", image.cols).add("height", image.rows).raw("tags", tags + "]");
    if (camera && map) {
      const CameraPoseResult pose = solveCameraPose(*camera, *map, observations);
      if (pose.valid) {
        std::string used = "[";
        for (std::size_t u = 0; u < pose.used.size(); ++u)
          used += (u ? "," : "") + std::to_string(dets[pose.used[u]].id);
        line.raw("T_map_camera", "{" + poseJson(pose.T_map_camera) + ",\"rms_px\":" + num("%.4f", pose.rms_px) +
                                     ",\"tags_used\":" + std::to_string(pose.tags_used) +
                                     ",\"tag_ids_used\":" + used + "]}");
      } else {
        line.raw("T_map_camera", "null");
      }
    }
    std::printf("%s\n", line.str().c_str());
  }
  std::fflush(stdout);
  if (failed > 0) {
    std::fprintf(stderr, "visualloc detect: %d of %zu images could not be read\n", failed, args.positional().size());
    return 1;
  }
  return 0;
}

}  // namespace visualloc::cli
