// The simulator: runs a scenario and writes a dataset folder (doc/formats.md).
//
// Time: stamps are kStartStampNs + t, t in seconds from the start of the
// run. Frames: T_map_base (ground truth), T_odom_base (odometry, identity
// at the first stamp), T_map_camera = T_map_base * T_base_camera.
// Deterministic for a seed: independent random streams drive the odometry,
// the sightings and each rendered frame, so that --images changes nothing
// but the images and the thread count changes nothing at all.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "visualloc/camera/rig.h"
#include "visualloc/core/sighting.h"
#include "visualloc/core/stamped_pose.h"
#include "visualloc/core/time.h"
#include "visualloc/io/dataset.h"
#include "visualloc/map/tag_map.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/world.h"

namespace visualloc {

constexpr TimeNs kStartStampNs = 1000LL * 1000000000LL;  // t = 0 of every run (1000 s)

struct SimulationOptions {
  std::uint64_t seed = 1;
  // Seconds of simulated time; < 0: the whole route. Longer than the route:
  // the robot waits at its end.
  double duration_s = -1.0;
};

// One camera frame, what the renderer needs to draw it.
struct SimulatedFrame {
  TimeNs stamp_ns = 0;
  int camera = 0;                          // index into the rig's cameras
  Pose3 T_map_camera = Pose3::Identity();  // at the stamp (mid-exposure)
  Pose3 T_map_camera_open = Pose3::Identity();   // when the shutter opens
  Pose3 T_map_camera_close = Pose3::Identity();  // and closes (motion blur)
  std::vector<Sighting> spurious;          // false-positive decodes (noiseless corners)
};

struct SimulatedRun {
  Scenario scenario;
  std::uint64_t seed = 1;
  World world;
  TagMap map;         // where the map says the tags are (map.yaml)
  TagMap world_tags;  // where they really are (differs when a tag was moved)
  Rig rig;
  std::vector<StampedPose> groundtruth;  // T_map_base at rates.groundtruth_hz
  std::vector<StampedPose> odometry;     // T_odom_base at rates.odometry_hz
  std::vector<Sighting> sightings;       // corners + pixel noise, sorted by stamp
  std::vector<SimulatedFrame> frames;    // every camera frame, sorted by stamp
  std::optional<StampedPose> initial_pose;
  std::optional<TimeNs> kidnap_stamp_ns;  // when the robot was carried away
  double driven_m = 0.0;                  // true path length
};

// The rig of a scenario's robot (scenario.h, CameraSpec).
Rig buildRig(const RobotSpec& robot);

// Runs the scenario. Throws InputError (file = scenario.source_file) when it
// cannot run (a moved tag id not in the map, a kidnap the route cannot make,
// false-positive ids that are all in the map).
SimulatedRun simulate(const Scenario& scenario, const SimulationOptions& options);

// The run as the dataset folder `visualloc simulate` would write (map, rig,
// odometry, ground truth, sightings, initial pose; no images), in memory:
// what a test or benchmark replays without writing it. dir names the run
// ("simulated:" + scenario name) for error messages.
Dataset datasetOf(const SimulatedRun& run);

struct DatasetWriteOptions {
  bool images = false;  // frames.csv + images/<camera>/<stamp_ns>.png
  bool force = false;   // write into a non-empty folder (overwriting files)
  int threads = 0;      // image rendering threads; 0 = hardware concurrency
};

// Writes map.yaml, rig.yaml, odometry.csv, groundtruth.csv, sightings.csv,
// initial_pose.csv (when the scenario gives one), world.yaml (walls and
// columns, for plots), simulation.yaml (scenario, seed, events) and, with
// images, frames.csv and the PNGs. Throws InputError when `dir` exists and
// is not empty (unless force) or a write fails. The dataset is built in a
// temporary folder beside `dir` (`dir`.partial.<pid>) and then renamed onto
// it (a new or empty `dir`), or with force moved into it file by file (each
// rename atomic; other files in `dir` are left alone): a failure leaves `dir`
// as it was and removes the temporary folder. Rendering runs on `threads`
// threads, each frame from its own random stream. Returns the number of
// images written.
std::size_t writeSimulatedDataset(const SimulatedRun& run, const std::string& dir,
                                  const DatasetWriteOptions& options);

}  // namespace visualloc
