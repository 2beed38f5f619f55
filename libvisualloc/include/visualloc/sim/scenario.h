// A simulation scenario: the building, the route, the robot, the sensor
// rates, the noise and the scripted events. Scenarios are data: YAML files
// in libvisualloc/scenarios/ (installed to share/visualloc/scenarios), see
// warehouse_loop.yaml for every key with its unit.
//
// Frames: the world is the `map` frame, z up, floor at z = 0; 2-D points
// are (x, y) in metres. The robot's base_link has z up at the floor.
//
// A scenario file may start with `extends: NAME_OR_PATH`: the parent is
// loaded first and the file's keys then override it key by key (mappings
// merge, lists replace). Parsing is strict: an unknown key, a wrong type or
// an out-of-range value throws InputError naming the file, line and key.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/camera/distortion.h"
#include "visualloc/core/odometry_noise.h"

namespace visualloc {

// A wall: a vertical plane of infinite height over the segment from -> to.
// Its "left" face is the one on the left when walking from `from` to `to`.
struct WallSpec {
  std::string name;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  Eigen::Vector2d to = Eigen::Vector2d::Zero();
};

// A column: an axis-aligned box of full height.
struct ColumnSpec {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size_m = Eigen::Vector2d(0.4, 0.4);
};

// A row of tags along one face of a wall: tags at distances start_m,
// start_m + spacing_m, ... (up to end_m, or the wall's length when end_m < 0)
// from the wall's `from` end, at heights cycling through heights_m.
struct WallTagRow {
  std::string wall;
  bool left_side = true;
  double start_m = 1.0;
  double end_m = -1.0;
  double spacing_m = 5.0;
  std::vector<double> heights_m{1.5};
};

// Tags on the faces of columns: on each listed face ("+x", "-x", "+y",
// "-y") of each listed column, one tag per height (two heights = a pair).
struct ColumnTagRule {
  std::vector<std::string> columns;  // names; {"all"} for every column
  std::vector<std::string> faces;
  std::vector<double> heights_m{1.5};
};

struct TagPlacementSpec {
  std::string family = "tag36h11";
  double size_m = 0.20;       // black border edge
  int first_id = 0;           // ids are given in order of placement
  double standoff_m = 0.005;  // the tag face stands this far off its surface
  std::vector<WallTagRow> wall_rows;
  std::vector<ColumnTagRule> column_rules;
};

struct WorldSpec {
  std::vector<WallSpec> walls;
  std::vector<ColumnSpec> columns;
  TagPlacementSpec tags;
};

// The route: straight lines between waypoints, corners rounded with arcs of
// corner_radius_m driven at corner_speed_mps; turns sharper than
// spin_above_deg are done on the spot. The robot starts and ends at rest.
struct RouteSpec {
  std::vector<Eigen::Vector2d> waypoints;
  bool closed = true;  // each lap returns to the first waypoint
  int laps = 1;
  double max_speed_mps = 1.2;       // <= 1.5
  double corner_speed_mps = 0.8;
  double max_yaw_rate_deg_s = 45.0;  // <= 45
  double max_accel_mps2 = 0.5;
  double max_yaw_accel_deg_s2 = 90.0;
  double corner_radius_m = 1.5;
  double spin_above_deg = 120.0;
  double start_dwell_s = 1.0;  // standing still before moving
  double end_dwell_s = 1.0;
};

// One camera of the simulated rig. Intrinsics from the field of view:
// pinhole and plumb_bob fx = fy = (width/2) / tan(hfov/2) (hfov <= 150 deg),
// equidistant (fisheye) fx = fy = (width/2) / (hfov/2 in rad) (hfov <= 180
// deg: the image's corners may see beyond 90 deg off the axis), principal
// point at the image centre plus principal_offset_px. Mounted at position_m
// in base_link, looking along base_link's x axis turned by yaw_deg about z
// (positive = left) and pitched up by pitch_deg.
struct CameraSpec {
  std::string name;
  int width_px = 640;
  int height_px = 480;
  double hfov_deg = 60.0;
  // kNone = "pinhole", kPlumbBob = "plumb_bob", kEquidistant = "equidistant".
  DistortionModel model = DistortionModel::kPlumbBob;
  Eigen::Vector2d principal_offset_px = Eigen::Vector2d::Zero();
  // plumb_bob: k1 k2 p1 p2 k3; equidistant: k1 k2 k3 k4; pinhole: none.
  std::vector<double> distortion{0.0, 0.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d position_m = Eigen::Vector3d(0.3, 0.0, 0.5);
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
};

struct RobotSpec {
  std::string base_frame = "base_link";
  std::vector<CameraSpec> cameras;
};

// Cameras are not synchronized: camera c's frames are at
// t0 + phase_ms[c] + k / camera_hz.
struct RatesSpec {
  double odometry_hz = 50.0;
  double groundtruth_hz = 50.0;
  double camera_hz = 15.0;
  std::map<std::string, double> camera_phase_ms;  // by camera name; absent = 0
  // Camera clock offsets, by camera name (absent = 0), ms: a camera's stamps
  // are shifted from the true capture time t, stamp = t - offset, i.e.
  //   true capture time = stamp + offset   (rig.yaml time_offset_s's sign)
  // The images, sightings and frames are those of the true time t.
  std::map<std::string, double> camera_time_offset_ms;
};

// Wheel odometry error model (simulator.h, OdometrySimulator). For a true
// step of ds metres forward and dyaw radians:
//   ds_odo   = ds (1 + scale_error)
//              + N(0, distance_noise_m_per_sqrt_m^2 |ds| + distance_noise_m_per_sqrt_rad^2 |dyaw|)
//   dyaw_odo = dyaw (1 + turn_scale_error) + yaw_drift_deg_per_m |ds|
//              + N(0, yaw_noise_deg_per_sqrt_m^2 |ds| + yaw_noise_deg_per_sqrt_rad^2 |dyaw|)
// The random walk is the four-term model of core/odometry_noise.h (its
// heading terms in degrees here); noiseModel() converts.
struct OdometryNoiseSpec {
  double scale_error = 0.0;
  double turn_scale_error = 0.0;
  double yaw_drift_deg_per_m = 0.0;
  double distance_noise_m_per_sqrt_m = 0.0;    // a1
  double distance_noise_m_per_sqrt_rad = 0.0;  // a2
  double yaw_noise_deg_per_sqrt_m = 0.0;       // a4
  double yaw_noise_deg_per_sqrt_rad = 0.0;     // a3
  // The random walk in the core's units (rad).
  OdometryNoiseModel noiseModel() const {
    OdometryNoiseModel m;
    m.distance_m_per_sqrt_m = distance_noise_m_per_sqrt_m;
    m.distance_m_per_sqrt_rad = distance_noise_m_per_sqrt_rad;
    m.heading_rad_per_sqrt_rad = yaw_noise_deg_per_sqrt_rad * M_PI / 180.0;
    m.heading_rad_per_sqrt_m = yaw_noise_deg_per_sqrt_m * M_PI / 180.0;
    return m;
  }
};

struct NoiseSpec {
  OdometryNoiseSpec odometry;
  double pixel_noise_px = 0.25;  // std of each corner coordinate in sightings
  // Correlated detector error: a common shift (std per coordinate, px) of
  // all four corners of one tag in one image, added to the independent
  // noise above (blur, lighting, rolling shutter move a tag's corners
  // together). Drawn from its own stream: 0 leaves every draw unchanged.
  double corner_noise_per_tag_px = 0.0;
};

// What a camera can see (sim/visibility.h).
struct VisibilityRules {
  double max_range_m = 9.0;           // camera centre to tag centre
  double max_view_angle_deg = 72.0;   // between the tag normal and the ray to the camera
  double min_edge_px = 14.0;          // shortest projected edge of the black square
  double image_margin_px = 4.0;       // every corner this far inside the image
  bool occlusion = true;              // walls and columns block the view (2-D ray test)
};

// Spurious decodes: in a frame, with probability rate_per_frame, a tag-like
// quad of an id in [id_min, id_max] (none of which is in the map) is "seen"
// at a random place in the image, edge size_px_min..size_px_max.
struct FalsePositiveSpec {
  double rate_per_frame = 0.0;
  int id_min = 500;
  int id_max = 586;
  double size_px_min = 18.0;
  double size_px_max = 45.0;
};

// One tag hangs elsewhere than the map says: shifted by shift_m in its own
// tag frame (x right along the wall, y up).
struct MovedTagSpec {
  int id = 0;
  Eigen::Vector3d shift_m = Eigen::Vector3d(1.0, 0.0, 0.0);
};

// At at_s seconds after the start the robot is carried forward along its
// route to the first point distance_m away (straight line); odometry sees
// nothing of it.
struct KidnapSpec {
  double at_s = 0.0;
  double distance_m = 5.0;
};

struct EventsSpec {
  std::optional<FalsePositiveSpec> false_positives;
  std::optional<MovedTagSpec> moved_tag;
  std::optional<KidnapSpec> kidnap;
};

// initial_pose.csv: T_map_base at the first stamp as an operator gives it,
// the true start pose plus error_xy_m (map frame) and error_yaw_deg.
struct InitialPoseSpec {
  bool write = true;
  Eigen::Vector2d error_xy_m = Eigen::Vector2d::Zero();
  double error_yaw_deg = 0.0;
};

// The rendered images (--images). Grey levels are 0..255.
struct RenderingSpec {
  double sensor_noise_grey = 2.5;       // std of additive Gaussian noise
  double exposure_ms = 8.0;             // motion blur: the image moves during it
  double lighting_variation = 0.25;     // relative brightness change across the image / frames
  double occlusion_probability = 0.03;  // per visible tag and frame: partly covered
  int supersampling = 8;                // n x n samples per pixel near edges
};

struct Scenario {
  std::string name;         // file name without .yaml
  std::string source_file;  // the file it was read from
  std::string description;
  WorldSpec world;
  RouteSpec route;
  RobotSpec robot;
  RatesSpec rates;
  NoiseSpec noise;
  VisibilityRules visibility;
  EventsSpec events;
  InitialPoseSpec initial_pose;
  RenderingSpec rendering;
};

// Reads a scenario file (following `extends`). Throws InputError naming the
// file, line and key on any problem, and on a scenario that cannot run
// (no waypoints, no camera, unknown wall name, speed > 1.5 m/s, ...).
Scenario loadScenario(const std::string& path);
// The same from text; `source_name` is what errors call it, `base_dir` is
// where a relative `extends` path is looked up.
Scenario parseScenario(const std::string& yaml_text, const std::string& source_name,
                       const std::string& base_dir = ".");
// Checks a scenario built in code; throws InputError (file = source_file).
void validateScenario(const Scenario& scenario);

// The folders searched for built-in scenarios, in order: the source tree's
// scenarios folder (compiled in), share/visualloc/scenarios next to the
// installed executable, and the install prefix's.
std::vector<std::string> builtinScenarioDirs();
// Names of the scenarios found in builtinScenarioDirs(), sorted.
std::vector<std::string> builtinScenarioNames();
// A path as is when it names a file (contains '/' or ends in .yaml and
// exists), otherwise NAME.yaml (or the given NAME.yaml) in the first
// built-in folder holding one. Throws InputError listing the known names
// when there is none.
std::string resolveScenarioPath(const std::string& name_or_path);

}  // namespace visualloc
