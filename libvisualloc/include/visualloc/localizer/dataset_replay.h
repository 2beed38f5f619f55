// Runs the online loop (localizer/online_localizer.h, what the node runs)
// over a dataset folder as a robot would have lived it: odometry arriving at
// its stamps, each image (or its logged sightings) arriving
// `image_latency_ms` after its stamp (cameras lag odometry), so the filter's
// delayed-measurement path is exercised; the robot's clock is the arrival
// time (staleness, gaps and time jumps as on the robot). Used by `visualloc localize` and
// `visualloc bench localize`.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "visualloc/io/dataset.h"
#include "visualloc/localizer/localizer.h"
#include "visualloc/localizer/online_localizer.h"

namespace visualloc {

struct ReplayOptions {
  double image_latency_ms = 40.0;        // arrival = stamp + latency (+ camera_index * skew)
  double camera_latency_skew_ms = 15.0;  // makes cameras arrive out of order
  bool use_images = true;                // detect on images when the dataset has them
  // Called after every image with its report (progress, --sightings-out,
  // timing); with several variants, with the first variant's.
  std::function<void(const ImageReport&)> on_image;
};

// One localizer of a lockstep replay: its options and its map (null: the dataset's).
struct ReplayVariant {
  LocalizerOptions options;
  const TagMap* map = nullptr;
};

struct ReplayResult {
  // T_map_base at every odometry stamp once initialized, each once, as
  // published (with OnlineOptions::output_delay_s: after the delay, the
  // samples still held at the end of the data flushed then).
  std::vector<StampedPose> estimates;
  std::vector<Cov3> covariances;        // same length
  std::vector<int> tags_used;           // same length
  std::vector<Sighting> detected;       // every tag detected (the sightings log)
  LocalizerStatus status;
  OnlineStatus online;                  // the online loop's counters (withheld images, resets, faults)
  // per image timing, ms
  std::vector<double> detect_ms, measure_ms, fuse_ms;
  std::vector<int> tags_per_image;
  std::vector<TimeNs> image_stamps;       // per image, in arrival order
  std::vector<int> image_cameras;         // rig index
  std::vector<double> searched_fraction;  // of the image's pixels (guided detection)
  std::map<std::string, long> searches;   // images per ImageReport::search
};

// Throws InputError on an unreadable image (names the file).
ReplayResult replayDataset(const Dataset& dataset, const LocalizerOptions& options,
                           const ReplayOptions& replay = {});

// The same replay through several localizers in lockstep: each image is read
// once and given to each in turn, so that their stage costs are measured
// side by side under the same load (the comparison of detection modes of
// `visualloc bench localize`). One result per variant, in order.
std::vector<ReplayResult> replayDataset(const Dataset& dataset, const std::vector<ReplayVariant>& variants,
                                        const ReplayOptions& replay = {});

}  // namespace visualloc
