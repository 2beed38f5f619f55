// `visualloc bench localize DIR [--from-sightings] [--map-size N]`: the cost
// of the localizer's stages over a dataset (detect, measure, fuse), in thread
// CPU time per image (so that a loaded machine changes it little).
//
// From sightings: grouped by the number of tags in the image.
// From images: one replay drives, in lockstep (each image read once and given
// to each in turn, rotating which goes first), four localizers that differ
// only in how they detect: whole frames at decimate 1 (full), at decimate 2
// (d2), guided (detection/guided_detector.h), and guided on the map padded
// with tags out of sight to N tags (the map-size comparison). For each: ms
// per frame and per cycle (one frame of every camera), the detection rate by
// camera-to-tag distance against the reference tags, the share of full's
// detections it makes too (same image, family and id, every corner within
// 0.05 px), and the localization error against groundtruth.csv (as
// `visualloc evaluate`). The reference: the dataset's sightings.csv (for a
// simulated dataset, the tags the simulator made visible, by the same rules
// as its rendering; distance from the ground truth). Last line: one JSON object.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "visualloc/core/error.h"
#include "visualloc/localizer/dataset_replay.h"
#include "visualloc/eval/trajectory_metrics.h"
#include "visualloc/io/dataset.h"

namespace visualloc::cli {
namespace {

constexpr double kKeptCornerPx = 0.05;            // "the same detection": every corner within this
constexpr double kBinM = 2.0;                     // distance bins [0,2), [2,4), ... [10, inf)
constexpr int kBins = 6;

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The map plus tags out of sight up to `total` tags: a square grid (2 m
// apart) beginning 3 x max_range_m beyond the map's extent in x, so that no
// camera on the route ever has one in range. As a large building whose
// other halls the robot never drives through.
TagMap padMap(const TagMap& map, std::size_t total, double max_range_m) {
  TagMap out = map;
  if (map.size() >= total) return out;
  double max_x = 0.0, min_y = 0.0;
  bool first = true;
  for (const MapTag& t : map.tags()) {
    const Eigen::Vector3d p = t.T_map_tag.translation();
    max_x = first ? p.x() : std::max(max_x, p.x());
    min_y = first ? p.y() : std::min(min_y, p.y());
    first = false;
  }
  const std::size_t extra = total - map.size();
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(extra))));
  const Pose3 R = map.tags().empty() ? Pose3::Identity() : map.tags().front().T_map_tag;
  for (std::size_t i = 0; i < extra; ++i) {
    MapTag t;
    t.id = 100000 + static_cast<int>(i);
    t.family = map.default_family;
    t.size_m = map.default_size_m;
    t.T_map_tag = R;
    t.T_map_tag.translation() = Eigen::Vector3d(max_x + 3.0 * max_range_m + 2.0 * static_cast<double>(i % side),
                                                min_y + 2.0 * static_cast<double>(i / side), 1.5);
    out.add(t);
  }
  return out;
}

using ImageKey = std::pair<TimeNs, std::string>;  // stamp, camera name

std::map<ImageKey, std::vector<const Sighting*>> byImage(const std::vector<Sighting>& s) {
  std::map<ImageKey, std::vector<const Sighting*>> out;
  for (const Sighting& x : s) out[{x.stamp_ns, x.camera}].push_back(&x);
  return out;
}

// Share of `ref`'s detections that `other` made too (same image, family, id,
// every corner within kKeptCornerPx); *same_id: ignoring the corners.
double keptShare(const std::vector<Sighting>& ref, const std::vector<Sighting>& other, double* same_id) {
  const auto theirs = byImage(other);
  long n = 0, kept = 0, ids = 0;
  for (const Sighting& r : ref) {
    ++n;
    const auto it = theirs.find({r.stamp_ns, r.camera});
    if (it == theirs.end()) continue;
    bool id = false, close = false;
    for (const Sighting* o : it->second) {
      if (o->family != r.family || o->tag_id != r.tag_id) continue;
      id = true;
      double worst = 0.0;
      for (int k = 0; k < kTagCorners; ++k) worst = std::max(worst, (o->corners_px[k] - r.corners_px[k]).norm());
      close = close || worst <= kKeptCornerPx;
    }
    ids += id;
    kept += close;
  }
  *same_id = n ? static_cast<double>(ids) / n : 1.0;
  return n ? static_cast<double>(kept) / n : 1.0;
}

struct RateBins {
  long visible[kBins] = {};
  long found[kBins] = {};
};

// Detection rate of `detected` by distance against the reference sightings.
RateBins detectionRate(const Dataset& ds, const std::vector<Sighting>& detected) {
  RateBins bins;
  const auto found = byImage(detected);
  for (const Sighting& r : ds.sightings) {
    const MapTag* tag = ds.map.find(r.family, r.tag_id);
    const int cam = ds.rig.indexOf(r.camera);
    const auto T_map_base = interpolatePoses(ds.groundtruth, r.stamp_ns);
    if (!tag || cam < 0 || !T_map_base) continue;
    const Pose3 T_map_camera = *T_map_base * ds.rig.cameras[cam].T_base_camera;
    const double d = (T_map_camera.inverse() * tag->T_map_tag.translation()).norm();
    const int b = std::min(kBins - 1, static_cast<int>(d / kBinM));
    ++bins.visible[b];
    const auto it = found.find({r.stamp_ns, r.camera});
    if (it == found.end()) continue;
    for (const Sighting* s : it->second)
      if (s->family == r.family && s->tag_id == r.tag_id) {
        ++bins.found[b];
        break;
      }
  }
  return bins;
}

std::string binName(int b) {
  const int lo = static_cast<int>(b * kBinM);
  return b == kBins - 1 ? std::to_string(lo) + "+ m" : std::to_string(lo) + "-" + std::to_string(lo + 2) + " m";
}

int benchFromSightings(const Dataset& ds) {
  LocalizerOptions options;
  ReplayOptions replay;
  replay.use_images = false;
  const ReplayResult r = replayDataset(ds, options, replay);
  struct Bucket {
    long n = 0;
    double detect = 0, measure = 0, fuse = 0;
  };
  std::map<int, Bucket> by_tags;  // 0, 1, 2, 3, 4 (= 4 or more)
  for (std::size_t i = 0; i < r.detect_ms.size(); ++i) {
    Bucket& b = by_tags[std::min(r.tags_per_image[i], 4)];
    ++b.n;
    b.detect += r.detect_ms[i];
    b.measure += r.measure_ms[i];
    b.fuse += r.fuse_ms[i];
  }
  std::printf("per image, thread CPU time, from sightings\n");
  std::printf("  %-6s %8s %12s %9s %16s\n", "tags", "images", "measure ms", "fuse ms", "measure+fuse ms");
  JsonObject json;
  for (const auto& [tags, b] : by_tags) {
    if (b.n == 0) continue;
    std::printf("  %-6s %8ld %12.4f %9.4f %16.4f\n", (std::to_string(tags) + (tags == 4 ? "+" : "")).c_str(), b.n,
                b.measure / b.n, b.fuse / b.n, (b.measure + b.fuse) / b.n);
    json.add("measure_fuse_ms_" + std::to_string(tags) + "tags", (b.measure + b.fuse) / b.n);
  }
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace

int runBenchLocalize(int argc, char** argv) {
  Args args("visualloc bench localize DIR [--from-sightings] [--map-size N]",
            {{"from-sightings", false, false, "time the sightings, not the images (no detection)"},
             {"map-size", true, false,
              "images: also run guided on the map padded with tags out of sight to N tags (default 5000; 0: not)",
              "N"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (args.positional().size() != 1) throw CliError("expects one dataset folder (see --help)");
  const long long map_size = args.getInt("map-size", 5000);
  if (map_size < 0 || map_size > 1000000) throw CliError("--map-size must be in 0..1000000");
  const Dataset ds = loadDataset(args.positional()[0]);
  if (args.has("from-sightings") || !ds.hasImages()) {
    if (ds.sightings.empty()) throw CliError("dataset " + ds.dir + " has no sightings.csv");
    return benchFromSightings(ds);
  }

  LocalizerOptions base;
  const TagMap padded = padMap(ds.map, static_cast<std::size_t>(map_size), base.measurement.max_range_m);
  std::vector<ReplayVariant> variants;
  std::vector<std::string> names;
  for (DetectionMode m : {DetectionMode::kFull, DetectionMode::kDecimate2, DetectionMode::kGuided}) {
    ReplayVariant v{base, nullptr};
    v.options.detection = m;
    variants.push_back(v);
    names.push_back(detectionModeName(m));
  }
  const bool pad = padded.size() > ds.map.size();
  if (pad) {
    variants.push_back(ReplayVariant{variants.back().options, &padded});
    names.push_back("guided@" + std::to_string(padded.size()));
  }
  long images = 0;
  ReplayOptions replay;
  replay.on_image = [&](const ImageReport&) {
    if (++images % 500 == 0) std::fprintf(stderr, "  %ld / %zu images\n", images, ds.frames.size());
  };
  std::fprintf(stderr, "bench localize: %s, %zu images, %zu variants in lockstep\n", ds.dir.c_str(),
               ds.frames.size(), variants.size());
  const std::vector<ReplayResult> results = replayDataset(ds, variants, replay);

  const double cameras = static_cast<double>(ds.rig.cameras.size());
  const bool truth = !ds.groundtruth.empty();
  const bool reference = truth && !ds.sightings.empty();
  std::printf("bench localize: %s, %zu images of %zu camera(s), thread CPU time; map %zu tags%s\n",
              ds.dir.c_str(), results[0].detect_ms.size(), ds.rig.cameras.size(), ds.map.size(),
              pad ? (", padded " + std::to_string(padded.size())).c_str() : "");
  std::printf("  %-13s %10s %10s %9s %11s %9s %9s %11s %11s\n", "detection", "detect ms", "measure ms", "fuse ms",
              "cycle ms", "x full", "searched", "kept 0.05px", "pos RMSE m");
  JsonObject json;
  json.add("images", static_cast<long long>(results[0].detect_ms.size()))
      .add("cameras", static_cast<long long>(ds.rig.cameras.size()))
      .add("map_tags", static_cast<long long>(ds.map.size()));
  if (pad) json.add("padded_map_tags", static_cast<long long>(padded.size()));
  const double full_ms = mean(results[0].detect_ms);
  std::vector<RateBins> rates;
  for (std::size_t v = 0; v < results.size(); ++v) {
    const ReplayResult& r = results[v];
    const double detect = mean(r.detect_ms), measure = mean(r.measure_ms), fuse = mean(r.fuse_ms);
    const double cycle = cameras * (detect + measure + fuse);
    double same_id = 1.0;
    const double kept = v == 0 ? 1.0 : keptShare(results[0].detected, r.detected, &same_id);
    double rmse = NAN, pos_max = NAN, yaw = NAN;
    if (truth && !r.estimates.empty()) {
      try {
        const TrajectoryMetrics m = evaluateTrajectory(ds.groundtruth, r.estimates);
        rmse = m.pos_rmse_m, pos_max = m.pos_max_m, yaw = m.yaw_rmse_deg;
      } catch (const InputError&) {  // no estimate within the truth: left NaN (null in the JSON)
      }
    }
    std::printf("  %-13s %10.3f %10.4f %9.4f %11.3f %9.3f %8.1f%% %10.2f%% %11.4f\n", names[v].c_str(), detect,
                measure, fuse, cycle, detect / full_ms, 100.0 * mean(r.searched_fraction), 100.0 * kept, rmse);
    std::string key = names[v];
    if (v == 3) key = "guided_padded";
    json.add(key + "_detect_ms", detect).add(key + "_cycle_ms", cycle).add(key + "_ratio", detect / full_ms);
    json.add(key + "_kept", kept).add(key + "_same_id", same_id);
    json.add(key + "_pos_rmse_m", rmse).add(key + "_pos_max_m", pos_max).add(key + "_yaw_rmse_deg", yaw);
    json.add(key + "_tags", static_cast<long long>(r.detected.size()));
    if (reference) rates.push_back(detectionRate(ds, r.detected));
  }
  for (std::size_t v = 2; v < results.size(); ++v) {
    std::printf("  %s searches:", names[v].c_str());
    for (const auto& [why, n] : results[v].searches)
      std::printf(" %s %.1f%%", why.c_str(), 100.0 * n / results[v].detect_ms.size());
    std::printf("\n");
  }
  if (reference) {
    std::printf("detection rate by camera-to-tag distance (reference: sightings.csv, %zu tag views)\n",
                ds.sightings.size());
    std::printf("  %-13s", "distance");
    for (int b = 0; b < kBins; ++b) std::printf(" %9s", binName(b).c_str());
    std::printf("\n  %-13s", "views");
    for (int b = 0; b < kBins; ++b) std::printf(" %9ld", rates[0].visible[b]);
    std::printf("\n");
    for (std::size_t v = 0; v < rates.size(); ++v) {
      std::printf("  %-13s", names[v].c_str());
      std::string arr = "[";
      for (int b = 0; b < kBins; ++b) {
        const double rate = rates[v].visible[b] ? static_cast<double>(rates[v].found[b]) / rates[v].visible[b] : NAN;
        if (std::isfinite(rate)) std::printf(" %8.1f%%", 100.0 * rate);
        else std::printf(" %9s", "-");
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%.4g", rate);
        arr += std::string(b ? "," : "") + (std::isfinite(rate) ? buf : "null");
      }
      std::printf("\n");
      json.raw((v == 3 ? std::string("guided_padded") : names[v]) + "_rate_by_2m", arr + "]");
    }
  }
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace visualloc::cli
