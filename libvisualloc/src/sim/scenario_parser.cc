// Reading scenario files: each present key overrides the value inherited
// from the parent (`extends`) or the defaults of scenario.h.
#include <cmath>
#include <set>

#include "sim/scenario_yaml.h"
#include "visualloc/camera/camera_model.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {
namespace {

using sim_internal::ScenarioMapping;
using sim_internal::ScenarioNode;

std::string dirOf(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string stemOf(const std::string& path) {
  std::string base = path.substr(path.rfind('/') == std::string::npos ? 0 : path.rfind('/') + 1);
  if (base.size() > 5 && base.compare(base.size() - 5, 5, ".yaml") == 0) base.resize(base.size() - 5);
  return base;
}

std::vector<double> heightsOf(const ScenarioNode& n) {
  std::vector<double> h = n.numbers();
  if (h.empty()) n.fail("needs at least one height");
  for (double v : h)
    if (v <= 0.0) n.fail("heights must be > 0 (metres above the floor)");
  return h;
}

void applyWorld(const ScenarioNode& node, WorldSpec* w) {
  const auto m = node.mapping({"walls", "columns", "tags"});
  m.on("walls", [&](const ScenarioNode& n) {
    w->walls.clear();
    for (const auto& e : n.list()) {
      const auto wm = e.mapping({"name", "from", "to"});
      WallSpec s;
      s.name = wm.required("name").string();
      s.from = wm.required("from").vec2();
      s.to = wm.required("to").vec2();
      if ((s.to - s.from).norm() < 0.1) e.fail("a wall must be at least 0.1 m long");
      w->walls.push_back(s);
    }
  });
  m.on("columns", [&](const ScenarioNode& n) {
    w->columns.clear();
    for (const auto& e : n.list()) {
      const auto cm = e.mapping({"name", "center", "size"});
      ColumnSpec c;
      c.name = cm.required("name").string();
      c.center = cm.required("center").vec2();
      cm.on("size", [&](const ScenarioNode& s) {
        c.size_m = s.vec2();
        if (c.size_m.minCoeff() <= 0.0) s.fail("column sizes must be > 0");
      });
      w->columns.push_back(c);
    }
  });
  m.on("tags", [&](const ScenarioNode& n) {
    const auto tm = n.mapping({"family", "size", "first_id", "standoff", "walls", "columns"});
    TagPlacementSpec& t = w->tags;
    tm.on("family", [&](const ScenarioNode& v) { t.family = v.string(); });
    tm.on("size", [&](const ScenarioNode& v) { t.size_m = v.positive(); });
    tm.on("first_id", [&](const ScenarioNode& v) {
      t.first_id = v.integer();
      if (t.first_id < 0) v.fail("tag ids are >= 0");
    });
    tm.on("standoff", [&](const ScenarioNode& v) { t.standoff_m = v.nonNegative(); });
    tm.on("walls", [&](const ScenarioNode& v) {
      t.wall_rows.clear();
      for (const auto& e : v.list()) {
        const auto rm = e.mapping({"wall", "side", "start", "end", "spacing", "heights"});
        WallTagRow r;
        r.wall = rm.required("wall").string();
        rm.on("side", [&](const ScenarioNode& s) {
          const std::string side = s.string();
          if (side != "left" && side != "right") s.fail("expected left or right, got '" + side + "'");
          r.left_side = side == "left";
        });
        rm.on("start", [&](const ScenarioNode& s) { r.start_m = s.nonNegative(); });
        rm.on("end", [&](const ScenarioNode& s) { r.end_m = s.nonNegative(); });
        r.spacing_m = rm.required("spacing").positive();
        rm.on("heights", [&](const ScenarioNode& s) { r.heights_m = heightsOf(s); });
        t.wall_rows.push_back(r);
      }
    });
    tm.on("columns", [&](const ScenarioNode& v) {
      t.column_rules.clear();
      for (const auto& e : v.list()) {
        const auto cm = e.mapping({"columns", "faces", "heights"});
        ColumnTagRule r;
        r.columns = cm.required("columns").strings();
        const ScenarioNode& faces = cm.required("faces");
        r.faces = faces.strings();
        for (const auto& f : r.faces)
          if (f != "+x" && f != "-x" && f != "+y" && f != "-y")
            faces.fail("faces are +x, -x, +y or -y, got '" + f + "'");
        cm.on("heights", [&](const ScenarioNode& s) { r.heights_m = heightsOf(s); });
        t.column_rules.push_back(r);
      }
    });
  });
}

void applyRoute(const ScenarioNode& node, RouteSpec* r) {
  const auto m = node.mapping({"waypoints", "closed", "laps", "max_speed", "corner_speed", "max_yaw_rate_deg",
                               "max_accel", "max_yaw_accel_deg", "corner_radius", "spin_above_deg",
                               "start_dwell", "end_dwell"});
  m.on("waypoints", [&](const ScenarioNode& n) {
    // Lists replace (they do not merge), so the file that sets the waypoints
    // is the one to blame: checked here, with its line (validateScenario
    // checks again, without one, for scenarios built in code).
    r->waypoints.clear();
    for (const auto& e : n.list()) {
      r->waypoints.push_back(e.vec2());
      if (r->waypoints.size() >= 2 && (r->waypoints.back() - r->waypoints[r->waypoints.size() - 2]).norm() < 0.5)
        e.fail("waypoints must be at least 0.5 m apart");
    }
    if (r->waypoints.size() < 2) n.fail("a route needs at least 2 waypoints");
  });
  m.on("closed", [&](const ScenarioNode& n) { r->closed = n.boolean(); });
  m.on("laps", [&](const ScenarioNode& n) {
    r->laps = n.integer();
    if (r->laps < 1) n.fail("laps must be >= 1");
  });
  m.on("max_speed", [&](const ScenarioNode& n) { r->max_speed_mps = n.inRange(0.05, 1.5); });
  m.on("corner_speed", [&](const ScenarioNode& n) { r->corner_speed_mps = n.inRange(0.05, 1.5); });
  m.on("max_yaw_rate_deg", [&](const ScenarioNode& n) { r->max_yaw_rate_deg_s = n.inRange(1.0, 45.0); });
  m.on("max_accel", [&](const ScenarioNode& n) { r->max_accel_mps2 = n.inRange(0.05, 5.0); });
  m.on("max_yaw_accel_deg", [&](const ScenarioNode& n) { r->max_yaw_accel_deg_s2 = n.inRange(1.0, 720.0); });
  m.on("corner_radius", [&](const ScenarioNode& n) { r->corner_radius_m = n.inRange(0.1, 20.0); });
  m.on("spin_above_deg", [&](const ScenarioNode& n) { r->spin_above_deg = n.inRange(0.0, 180.0); });
  m.on("start_dwell", [&](const ScenarioNode& n) { r->start_dwell_s = n.nonNegative(); });
  m.on("end_dwell", [&](const ScenarioNode& n) { r->end_dwell_s = n.nonNegative(); });
}

void applyCamera(const ScenarioNode& node, CameraSpec* c) {
  const auto m = node.mapping({"name", "image_size", "hfov_deg", "model", "principal_offset", "distortion",
                               "position", "yaw_deg", "pitch_deg"});
  c->name = m.required("name").string();
  m.on("model", [&](const ScenarioNode& n) {
    const std::string name = n.string();
    if (name == "pinhole") {
      c->model = DistortionModel::kNone;
    } else if (name == "plumb_bob") {
      c->model = DistortionModel::kPlumbBob;
    } else if (name == "equidistant") {
      c->model = DistortionModel::kEquidistant;
    } else {
      n.fail("expected pinhole, plumb_bob or equidistant, got '" + name + "'");
    }
  });
  const int want = distortionCoefficientCount(c->model);
  if (static_cast<int>(c->distortion.size()) != want) c->distortion.assign(static_cast<std::size_t>(want), 0.0);
  m.on("image_size", [&](const ScenarioNode& n) {
    const auto v = n.numbers(2);
    if (v[0] < 16 || v[1] < 16 || v[0] > 8192 || v[1] > 8192 || v[0] != std::floor(v[0]) ||
        v[1] != std::floor(v[1]))
      n.fail("image size must be two integers in 16..8192");
    c->width_px = static_cast<int>(v[0]);
    c->height_px = static_cast<int>(v[1]);
  });
  m.on("hfov_deg", [&](const ScenarioNode& n) {
    c->hfov_deg = c->model == DistortionModel::kEquidistant ? n.inRange(10.0, 180.0) : n.inRange(10.0, 150.0);
  });
  m.on("principal_offset", [&](const ScenarioNode& n) { c->principal_offset_px = n.vec2(); });
  m.on("distortion", [&](const ScenarioNode& n) {
    if (want == 0) n.fail("a pinhole camera takes no distortion coefficients");
    c->distortion = n.numbers(want);
    for (double k : c->distortion)
      if (std::fabs(k) > 0.5) n.fail("distortion coefficients beyond +-0.5 are not 'mild'");
  });
  m.on("position", [&](const ScenarioNode& n) { c->position_m = n.vec3(); });
  m.on("yaw_deg", [&](const ScenarioNode& n) { c->yaw_deg = n.inRange(-180.0, 180.0); });
  m.on("pitch_deg", [&](const ScenarioNode& n) { c->pitch_deg = n.inRange(-60.0, 60.0); });
}

void applyRobot(const ScenarioNode& node, RobotSpec* r) {
  const auto m = node.mapping({"base_frame", "cameras"});
  m.on("base_frame", [&](const ScenarioNode& n) { r->base_frame = n.string(); });
  m.on("cameras", [&](const ScenarioNode& n) {
    r->cameras.clear();
    std::set<std::string> names;
    for (const auto& e : n.list()) {
      CameraSpec c;
      applyCamera(e, &c);
      if (!names.insert(c.name).second) e.fail("camera name '" + c.name + "' given twice");
      r->cameras.push_back(c);
    }
  });
}

void applyRates(const ScenarioNode& node, RatesSpec* r) {
  const auto m = node.mapping({"odometry_hz", "groundtruth_hz", "camera_hz", "camera_phase_ms", "camera_time_offset_ms"});
  m.on("odometry_hz", [&](const ScenarioNode& n) { r->odometry_hz = n.inRange(1.0, 1000.0); });
  m.on("groundtruth_hz", [&](const ScenarioNode& n) { r->groundtruth_hz = n.inRange(1.0, 1000.0); });
  m.on("camera_hz", [&](const ScenarioNode& n) { r->camera_hz = n.inRange(0.1, 120.0); });
  m.on("camera_phase_ms", [&](const ScenarioNode& n) {
    r->camera_phase_ms.clear();
    for (const auto& e : n.list()) {
      const auto pm = e.mapping({"camera", "phase_ms"});
      r->camera_phase_ms[pm.required("camera").string()] = pm.required("phase_ms").inRange(0.0, 10000.0);
    }
  });
  m.on("camera_time_offset_ms", [&](const ScenarioNode& n) {
    r->camera_time_offset_ms.clear();
    for (const auto& e : n.list()) {
      const auto om = e.mapping({"camera", "offset_ms"});
      r->camera_time_offset_ms[om.required("camera").string()] = om.required("offset_ms").inRange(-1000.0, 1000.0);
    }
  });
}

void applyNoise(const ScenarioNode& node, NoiseSpec* s) {
  const auto m = node.mapping({"pixel_noise_px", "corner_noise_per_tag_px", "odometry"});
  m.on("pixel_noise_px", [&](const ScenarioNode& n) { s->pixel_noise_px = n.inRange(0.0, 5.0); });
  m.on("corner_noise_per_tag_px", [&](const ScenarioNode& n) { s->corner_noise_per_tag_px = n.inRange(0.0, 5.0); });
  m.on("odometry", [&](const ScenarioNode& n) {
    const auto om = n.mapping({"scale_error", "turn_scale_error", "yaw_drift_deg_per_m",
                               "distance_noise_m_per_sqrt_m", "distance_noise_m_per_sqrt_rad", "yaw_noise_deg_per_sqrt_m",
                               "yaw_noise_deg_per_sqrt_rad"});
    OdometryNoiseSpec& o = s->odometry;
    om.on("scale_error", [&](const ScenarioNode& v) { o.scale_error = v.inRange(-0.2, 0.2); });
    om.on("turn_scale_error", [&](const ScenarioNode& v) { o.turn_scale_error = v.inRange(-0.2, 0.2); });
    om.on("yaw_drift_deg_per_m", [&](const ScenarioNode& v) { o.yaw_drift_deg_per_m = v.inRange(-5.0, 5.0); });
    om.on("distance_noise_m_per_sqrt_m",
          [&](const ScenarioNode& v) { o.distance_noise_m_per_sqrt_m = v.inRange(0.0, 1.0); });
    om.on("distance_noise_m_per_sqrt_rad",
          [&](const ScenarioNode& v) { o.distance_noise_m_per_sqrt_rad = v.inRange(0.0, 1.0); });
    om.on("yaw_noise_deg_per_sqrt_m", [&](const ScenarioNode& v) { o.yaw_noise_deg_per_sqrt_m = v.inRange(0.0, 10.0); });
    om.on("yaw_noise_deg_per_sqrt_rad",
          [&](const ScenarioNode& v) { o.yaw_noise_deg_per_sqrt_rad = v.inRange(0.0, 10.0); });
  });
}

void applyVisibility(const ScenarioNode& node, VisibilityRules* v) {
  const auto m = node.mapping({"max_range", "max_view_angle_deg", "min_edge_px", "image_margin_px", "occlusion"});
  m.on("max_range", [&](const ScenarioNode& n) { v->max_range_m = n.positive(); });
  m.on("max_view_angle_deg", [&](const ScenarioNode& n) { v->max_view_angle_deg = n.inRange(1.0, 89.0); });
  m.on("min_edge_px", [&](const ScenarioNode& n) { v->min_edge_px = n.nonNegative(); });
  m.on("image_margin_px", [&](const ScenarioNode& n) { v->image_margin_px = n.nonNegative(); });
  m.on("occlusion", [&](const ScenarioNode& n) { v->occlusion = n.boolean(); });
}

void applyEvents(const ScenarioNode& node, EventsSpec* ev) {
  const auto m = node.mapping({"false_positives", "moved_tag", "kidnap"});
  m.on("false_positives", [&](const ScenarioNode& n) {
    const auto fm = n.mapping({"rate_per_frame", "id_min", "id_max", "size_px_min", "size_px_max"});
    FalsePositiveSpec f = ev->false_positives.value_or(FalsePositiveSpec{});
    fm.on("rate_per_frame", [&](const ScenarioNode& v) { f.rate_per_frame = v.inRange(0.0, 1.0); });
    fm.on("id_min", [&](const ScenarioNode& v) { f.id_min = v.integer(); });
    fm.on("id_max", [&](const ScenarioNode& v) { f.id_max = v.integer(); });
    fm.on("size_px_min", [&](const ScenarioNode& v) { f.size_px_min = v.inRange(8.0, 200.0); });
    fm.on("size_px_max", [&](const ScenarioNode& v) { f.size_px_max = v.inRange(8.0, 200.0); });
    if (f.id_min < 0 || f.id_max < f.id_min) n.fail("needs 0 <= id_min <= id_max");
    if (f.size_px_max < f.size_px_min) n.fail("needs size_px_min <= size_px_max");
    ev->false_positives = f;
  });
  m.on("moved_tag", [&](const ScenarioNode& n) {
    const auto mm = n.mapping({"id", "shift"});
    MovedTagSpec t;
    t.id = mm.required("id").integer();
    mm.on("shift", [&](const ScenarioNode& v) { t.shift_m = v.vec3(); });
    ev->moved_tag = t;
  });
  m.on("kidnap", [&](const ScenarioNode& n) {
    const auto km = n.mapping({"at", "distance"});
    KidnapSpec k;
    k.at_s = km.required("at").positive();
    km.on("distance", [&](const ScenarioNode& v) { k.distance_m = v.inRange(0.5, 50.0); });
    ev->kidnap = k;
  });
}

void applyInitialPose(const ScenarioNode& node, InitialPoseSpec* p) {
  const auto m = node.mapping({"write", "error_xy", "error_yaw_deg"});
  m.on("write", [&](const ScenarioNode& n) { p->write = n.boolean(); });
  m.on("error_xy", [&](const ScenarioNode& n) { p->error_xy_m = n.vec2(); });
  m.on("error_yaw_deg", [&](const ScenarioNode& n) { p->error_yaw_deg = n.inRange(-180.0, 180.0); });
}

void applyRendering(const ScenarioNode& node, RenderingSpec* r) {
  const auto m = node.mapping({"sensor_noise_grey", "exposure_ms", "lighting_variation", "occlusion_probability",
                               "supersampling"});
  m.on("sensor_noise_grey", [&](const ScenarioNode& n) { r->sensor_noise_grey = n.inRange(0.0, 50.0); });
  m.on("exposure_ms", [&](const ScenarioNode& n) { r->exposure_ms = n.inRange(0.0, 100.0); });
  m.on("lighting_variation", [&](const ScenarioNode& n) { r->lighting_variation = n.inRange(0.0, 0.8); });
  m.on("occlusion_probability", [&](const ScenarioNode& n) { r->occlusion_probability = n.inRange(0.0, 1.0); });
  m.on("supersampling", [&](const ScenarioNode& n) {
    r->supersampling = n.integer();
    if (r->supersampling < 1 || r->supersampling > 8) n.fail("supersampling must be 1..8");
  });
}

Scenario parseWithDepth(const std::string& text, const std::string& source, const std::string& base_dir, int depth);

Scenario loadWithDepth(const std::string& path, int depth) {
  return parseWithDepth(readWholeFile(path), path, dirOf(path), depth);
}

Scenario parseWithDepth(const std::string& text, const std::string& source, const std::string& base_dir,
                        int depth) {
  const ScenarioNode root = sim_internal::parseScenarioDocument(text, source);
  const auto m = root.mapping({"extends", "description", "world", "route", "robot", "rates", "noise",
                               "visibility", "events", "initial_pose", "rendering"});
  Scenario s;
  m.on("extends", [&](const ScenarioNode& n) {
    if (depth > 8) n.fail("'extends' nests more than 8 deep (a cycle?)");
    const std::string parent = n.string();
    std::string path;
    if (parent.find('/') == std::string::npos && parent.find(".yaml") == std::string::npos) {
      // A name: next to this file first, then the built-in folders.
      const std::string sibling = base_dir + "/" + parent + ".yaml";
      if (fileExists(sibling)) {
        path = sibling;
      } else {
        try {
          path = resolveScenarioPath(parent);
        } catch (const InputError& e) {
          n.fail(e.what());
        }
      }
    } else {
      path = parent[0] == '/' ? parent : base_dir + "/" + parent;
    }
    if (!fileExists(path)) n.fail("no scenario file '" + path + "'");
    s = loadWithDepth(path, depth + 1);
  });
  m.on("description", [&](const ScenarioNode& n) { s.description = n.string(); });
  m.on("world", [&](const ScenarioNode& n) { applyWorld(n, &s.world); });
  m.on("route", [&](const ScenarioNode& n) { applyRoute(n, &s.route); });
  m.on("robot", [&](const ScenarioNode& n) { applyRobot(n, &s.robot); });
  m.on("rates", [&](const ScenarioNode& n) { applyRates(n, &s.rates); });
  m.on("noise", [&](const ScenarioNode& n) { applyNoise(n, &s.noise); });
  m.on("visibility", [&](const ScenarioNode& n) { applyVisibility(n, &s.visibility); });
  m.on("events", [&](const ScenarioNode& n) { applyEvents(n, &s.events); });
  m.on("initial_pose", [&](const ScenarioNode& n) { applyInitialPose(n, &s.initial_pose); });
  m.on("rendering", [&](const ScenarioNode& n) { applyRendering(n, &s.rendering); });
  s.name = stemOf(source);
  s.source_file = source;
  return s;
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  Scenario s = loadWithDepth(path, 0);
  validateScenario(s);
  return s;
}

Scenario parseScenario(const std::string& yaml_text, const std::string& source_name, const std::string& base_dir) {
  Scenario s = parseWithDepth(yaml_text, source_name, base_dir, 0);
  validateScenario(s);
  return s;
}

void validateScenario(const Scenario& s) {
  const std::string& f = s.source_file;
  auto fail = [&](const std::string& key, const std::string& msg) { throw InputError(f, 0, key, msg); };
  if (s.route.waypoints.size() < 2) fail("route.waypoints", "a route needs at least 2 waypoints");
  for (std::size_t i = 1; i < s.route.waypoints.size(); ++i)
    if ((s.route.waypoints[i] - s.route.waypoints[i - 1]).norm() < 0.5)
      fail("route.waypoints[" + std::to_string(i) + "]", "waypoints must be at least 0.5 m apart");
  if (s.route.corner_speed_mps > s.route.max_speed_mps)
    fail("route.corner_speed", "must not exceed route.max_speed");
  if (s.robot.cameras.empty()) fail("robot.cameras", "the robot needs at least one camera");
  for (std::size_t i = 0; i < s.robot.cameras.size(); ++i) {
    const CameraSpec& c = s.robot.cameras[i];
    const std::string key = "robot.cameras[" + std::to_string(i) + "]";
    if (static_cast<int>(c.distortion.size()) != distortionCoefficientCount(c.model))
      fail(key + ".distortion", distortionModelName(c.model) + " takes " +
                                    std::to_string(distortionCoefficientCount(c.model)) + " coefficients");
    if (c.hfov_deg > (c.model == DistortionModel::kEquidistant ? 180.0 : 150.0) || c.hfov_deg < 10.0)
      fail(key + ".hfov_deg", "out of range (10..150 deg, equidistant 10..180 deg)");
  }
  for (const auto& [name, phase] : s.rates.camera_phase_ms) {
    bool known = false;
    for (const auto& c : s.robot.cameras) known = known || c.name == name;
    if (!known) fail("rates.camera_phase_ms", "no camera called '" + name + "' on the robot");
    (void)phase;
  }
  for (const auto& [name, offset] : s.rates.camera_time_offset_ms) {
    bool known = false;
    for (const auto& c : s.robot.cameras) known = known || c.name == name;
    if (!known) fail("rates.camera_time_offset_ms", "no camera called '" + name + "' on the robot");
    (void)offset;
  }
  std::set<std::string> walls, columns;
  for (const auto& w : s.world.walls)
    if (!walls.insert(w.name).second) fail("world.walls", "wall name '" + w.name + "' given twice");
  for (const auto& c : s.world.columns)
    if (!columns.insert(c.name).second) fail("world.columns", "column name '" + c.name + "' given twice");
  for (const auto& r : s.world.tags.wall_rows)
    if (!walls.count(r.wall)) fail("world.tags.walls", "no wall called '" + r.wall + "'");
  for (const auto& r : s.world.tags.column_rules)
    for (const auto& c : r.columns)
      if (c != "all" && !columns.count(c)) fail("world.tags.columns", "no column called '" + c + "'");
  if (s.events.kidnap && s.events.kidnap->at_s <= s.route.start_dwell_s)
    fail("events.kidnap.at", "the kidnap must happen after the robot starts moving");
}

}  // namespace visualloc
