// Randomized worlds (random_world.h): the draw of a hall, route, rig, rates
// and noise from a seed. Each part has its own random stream, so that the
// pinhole-only / fisheye-only variants of a seed keep everything but the
// lenses.
#include "visualloc/sim/random_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "sim/random.h"
#include "visualloc/camera/camera_model.h"

namespace visualloc {
namespace {

using sim_internal::deriveSeed;
using sim_internal::Rng;
using sim_internal::uniform;
using sim_internal::uniform01;

constexpr double kDeg = M_PI / 180.0;

enum Stream : std::uint64_t { kBuilding = 11, kMounts = 12, kLenses = 13, kRates = 14, kNoise = 15 };

int uniformInt(Rng& g, int lo, int hi) {  // [lo, hi]
  return std::min(hi, lo + static_cast<int>(uniform01(g) * (hi - lo + 1)));
}

void buildHall(Rng& g, Scenario* s) {
  const double L = uniform(g, 24.0, 40.0), W = uniform(g, 14.0, 22.0);
  const double rack_half = uniform(g, 2.0, 4.0);  // half depth of the rack block
  const double y0 = 0.5 * W - rack_half, y1 = 0.5 * W + rack_half, x0 = 8.0, x1 = L - 8.0;
  WorldSpec& w = s->world;
  // Outer walls counter-clockwise (left = inside), the rack block clockwise (left = outside).
  w.walls = {{"south", {0, 0}, {L, 0}},       {"east", {L, 0}, {L, W}},         {"north", {L, W}, {0, W}},
             {"west", {0, W}, {0, 0}},        {"rack_south", {x1, y0}, {x0, y0}}, {"rack_west", {x0, y0}, {x0, y1}},
             {"rack_north", {x0, y1}, {x1, y1}}, {"rack_east", {x1, y1}, {x1, y0}}};
  w.columns.clear();
  TagPlacementSpec& t = w.tags;
  t.family = "tag36h11";
  t.size_m = uniform(g, 0.10, 0.30);
  t.first_id = 0;
  t.wall_rows.clear();
  t.column_rules.clear();
  for (const auto& wall : w.walls) {
    WallTagRow r;
    r.wall = wall.name;
    r.left_side = true;
    r.spacing_m = uniform(g, 3.0, 6.0);
    r.start_m = uniform(g, 0.8, std::min(3.0, 0.5 * (wall.to - wall.from).norm()));
    r.heights_m = {uniform(g, 0.5, 2.6)};
    if (uniform01(g) < 0.5) r.heights_m.push_back(uniform(g, 0.5, 2.6));
    t.wall_rows.push_back(r);
  }
  // One lap along the middle of the aisles, either way round.
  const double a = 0.5 * y0;
  RouteSpec& route = s->route;
  route.waypoints = {{4.0, a}, {L - 4.0, a}, {L - 4.0, W - a}, {4.0, W - a}};
  if (uniform01(g) < 0.5) std::reverse(route.waypoints.begin(), route.waypoints.end());
  route.closed = true;
  route.max_speed_mps = uniform(g, 0.6, 1.5);
  route.corner_speed_mps = std::min(route.max_speed_mps, uniform(g, 0.4, 0.9));
  route.corner_radius_m = std::min(uniform(g, 0.8, 2.0), 0.45 * a * 2.0);
  route.start_dwell_s = 1.0;
  route.end_dwell_s = 1.0;
}

// Largest distorted radius in normalized units over the image (its corners).
double cornerRadius(const CameraSpec& c, double f) {
  const double hw = 0.5 * c.width_px, hh = 0.5 * c.height_px;
  return std::hypot(hw, hh) / f;
}

// Mild plumb_bob coefficients whose radial mapping r -> r (1 + k1 r^2 + k2 r^4)
// keeps increasing (slope >= 0.5) out to the image's corners: a lens a real
// calibration would give, not a polynomial folding back.
std::vector<double> drawPlumbBob(Rng& g, const CameraSpec& c) {
  const double f = 0.5 * c.width_px / std::tan(0.5 * c.hfov_deg * kDeg);
  const double r_max = cornerRadius(c, f) * 1.1;
  double k1 = uniform(g, -0.25, 0.05), k2 = uniform(g, -0.02, 0.06);
  const double p1 = uniform(g, -1e-3, 1e-3), p2 = uniform(g, -1e-3, 1e-3);
  for (int i = 0; i < 40; ++i) {
    bool ok = true;
    for (double r = 0.0; r <= r_max && ok; r += 0.01) {
      const double r2 = r * r;
      ok = 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 * r2 >= 0.5 && 1.0 + k1 * r2 + k2 * r2 * r2 >= 0.5;
    }
    if (ok) break;
    k1 *= 0.7;
    k2 *= 0.7;
  }
  return {k1, k2, p1, p2, 0.0};
}

std::vector<double> drawEquidistant(Rng& g) {
  return {uniform(g, -0.03, 0.03), uniform(g, -0.01, 0.01), uniform(g, -0.002, 0.002), 0.0};
}

void drawLens(Rng& lens, RandomRigModels models, CameraSpec* c) {
  const double u = uniform01(lens);
  if (models == RandomRigModels::kEquidistantOnly || (models == RandomRigModels::kAny && u < 0.3)) {
    c->model = DistortionModel::kEquidistant;
  } else if (models == RandomRigModels::kPinholeOnly || u < 0.55) {
    c->model = DistortionModel::kNone;
  } else {
    c->model = DistortionModel::kPlumbBob;
  }
  const double h_pin = uniform(lens, 45.0, 100.0), h_eq = uniform(lens, 120.0, 180.0);
  // Draws are consumed in the same order for every model (the variants of a
  // seed differ in their models only).
  const std::vector<double> pb = [&] {
    CameraSpec tmp = *c;
    tmp.hfov_deg = h_pin;
    return drawPlumbBob(lens, tmp);
  }();
  const std::vector<double> eq = drawEquidistant(lens);
  switch (c->model) {
    case DistortionModel::kEquidistant:
      c->hfov_deg = h_eq;
      c->distortion = eq;
      break;
    case DistortionModel::kPlumbBob:
      c->hfov_deg = h_pin;
      c->distortion = pb;
      break;
    case DistortionModel::kNone:
      c->hfov_deg = h_pin;
      c->distortion.clear();
      break;
  }
}

void drawRig(Rng& mounts, Rng& lens, RandomRigModels models, Scenario* s) {
  static const int kSizes[][2] = {{320, 240}, {640, 480}, {752, 480}, {800, 600},
                                  {800, 800}, {1024, 768}, {1280, 960}, {1280, 1024}};
  const int n = uniformInt(mounts, 1, 4);
  s->robot.cameras.clear();
  for (int i = 0; i < n; ++i) {
    CameraSpec c;
    const int size = uniformInt(mounts, 0, 7);
    c.width_px = kSizes[size][0];
    c.height_px = kSizes[size][1];
    // (y drawn first: see gaussian2 in sim/random.h)
    const double offset_y_px = uniform(mounts, -0.02, 0.02) * c.height_px;
    const double offset_x_px = uniform(mounts, -0.02, 0.02) * c.width_px;
    c.principal_offset_px = Eigen::Vector2d(offset_x_px, offset_y_px);
    // Where it looks: forward, left, right or backward, turned a little.
    const int dir = uniformInt(mounts, 0, 3);
    static const char* kNames[] = {"front", "left", "right", "back"};
    static const double kYaw[] = {0.0, 90.0, -90.0, 180.0};
    const double spread = dir == 0 ? 35.0 : 20.0;
    c.yaw_deg = kYaw[dir] + uniform(mounts, -spread, spread);
    if (c.yaw_deg > 180.0) c.yaw_deg -= 360.0;
    c.pitch_deg = uniform(mounts, -10.0, 30.0);
    const double z = uniform(mounts, 0.25, 1.2);
    const double side = uniform(mounts, -0.25, 0.25);
    static const double kX[] = {0.45, 0.0, 0.0, -0.45}, kY[] = {0.0, 0.3, -0.3, 0.0};
    c.position_m = dir == 0 || dir == 3 ? Eigen::Vector3d(kX[dir], side, z) : Eigen::Vector3d(side, kY[dir], z);
    c.name = std::string(kNames[dir]) + std::to_string(i);
    drawLens(lens, models, &c);
    s->robot.cameras.push_back(c);
  }
}

}  // namespace

Scenario randomWorldScenario(std::uint64_t seed, const RandomWorldOptions& options) {
  Scenario s;
  s.name = "random_world_" + std::to_string(seed);
  s.source_file = "random_world:" + std::to_string(seed);
  s.description = "a randomized world (sim/random_world.h), seed " + std::to_string(seed);
  Rng building(deriveSeed(seed, kBuilding)), mounts(deriveSeed(seed, kMounts)), lens(deriveSeed(seed, kLenses)),
      rates(deriveSeed(seed, kRates)), noise(deriveSeed(seed, kNoise));
  buildHall(building, &s);
  s.route.laps = std::max(1, options.laps);
  drawRig(mounts, lens, options.models, &s);

  s.rates.camera_hz = uniform(rates, 5.0, 30.0);
  s.rates.odometry_hz = uniform(rates, 20.0, 100.0);
  s.rates.groundtruth_hz = 50.0;
  s.rates.camera_phase_ms.clear();
  const bool synchronized = uniform01(rates) < 0.4;
  for (const auto& c : s.robot.cameras)
    s.rates.camera_phase_ms[c.name] = synchronized ? 0.0 : uniform(rates, 0.0, 1000.0 / s.rates.camera_hz);

  OdometryNoiseSpec& o = s.noise.odometry;
  s.noise.pixel_noise_px = uniform(noise, 0.15, 0.4);
  o.scale_error = uniform(noise, -0.02, 0.02);
  o.turn_scale_error = uniform(noise, -0.03, 0.03);
  o.yaw_drift_deg_per_m = uniform(noise, -0.25, 0.25);
  o.distance_noise_m_per_sqrt_m = uniform(noise, 0.002, 0.02);
  o.yaw_noise_deg_per_sqrt_m = uniform(noise, 0.02, 0.15);
  o.yaw_noise_deg_per_sqrt_rad = uniform(noise, 0.1, 0.6);
  // The fourth term (core/odometry_noise.h): a turn on the spot drags the
  // base by a few mm (the EKF's default is 2 mm/sqrt(rad)).
  o.distance_noise_m_per_sqrt_rad = uniform(noise, 0.0, 0.005);

  VisibilityRules& v = s.visibility;
  v.max_range_m = std::clamp(45.0 * s.world.tags.size_m, 4.0, 12.0);  // 9 m for 0.20 m tags
  v.max_view_angle_deg = 72.0;
  v.min_edge_px = 12.0;  // what a good detector still decodes
  v.image_margin_px = 3.0;
  v.occlusion = true;
  s.initial_pose = InitialPoseSpec{};
  validateScenario(s);
  return s;
}

std::string describeRig(const Scenario& s) {
  std::ostringstream out;
  char buf[256];
  for (const auto& c : s.robot.cameras) {
    std::snprintf(buf, sizeof(buf), "%s %s %dx%d hfov %.0f deg, yaw %.0f pitch %.0f deg, z %.2f m\n", c.name.c_str(),
                  c.model == DistortionModel::kNone ? "pinhole" : distortionModelName(c.model).c_str(), c.width_px,
                  c.height_px, c.hfov_deg, c.yaw_deg, c.pitch_deg, c.position_m.z());
    out << buf;
  }
  return out.str();
}

std::string describeWorld(const Scenario& s) {
  char buf[512];
  const OdometryNoiseSpec& o = s.noise.odometry;
  bool sync = true;
  for (const auto& [name, phase] : s.rates.camera_phase_ms) sync = sync && phase == 0.0;
  std::snprintf(buf, sizeof(buf),
                "tags %.2f m; cameras %.1f Hz %s; corners %.2f px; odometry scale %+.2f %%, turn %+.2f %%, drift "
                "%+.3f deg/m, noise %.4f m/sqrt(m), %.4f m/sqrt(rad), %.3f deg/sqrt(m), %.3f deg/sqrt(rad)\n",
                s.world.tags.size_m, s.rates.camera_hz, sync ? "synchronized" : "unsynchronized",
                s.noise.pixel_noise_px, 100 * o.scale_error, 100 * o.turn_scale_error, o.yaw_drift_deg_per_m,
                o.distance_noise_m_per_sqrt_m, o.distance_noise_m_per_sqrt_rad, o.yaw_noise_deg_per_sqrt_m,
                o.yaw_noise_deg_per_sqrt_rad);
  return describeRig(s) + buf;
}

std::string rigModelsLabel(const Scenario& s) {
  std::set<std::string> names;
  for (const auto& c : s.robot.cameras)
    names.insert(c.model == DistortionModel::kNone ? "pinhole" : distortionModelName(c.model));
  std::string label;
  for (const auto& n : names) label += (label.empty() ? "" : "+") + n;
  return label;
}

}  // namespace visualloc
