#include "visualloc/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "sim/image_renderer.h"
#include "sim/random.h"
#include "visualloc/core/error.h"
#include "visualloc/sim/odometry_simulator.h"
#include "visualloc/sim/route_trajectory.h"
#include "visualloc/sim/visibility.h"

namespace visualloc {
namespace {

using sim_internal::deriveSeed;
using sim_internal::Rng;
using sim_internal::uniform;

constexpr double kDeg = M_PI / 180.0;

// Random streams of one run (deriveSeed's `stream`).
enum Stream : std::uint64_t { kOdometryStream = 1, kSightingStream = 2, kTagShiftStream = 3 };

// The true motion, with the kidnap's jump: before at_s the route is driven
// as planned; from at_s on, `skip_s` of it are skipped at once.
struct TruthMotion {
  const RouteTrajectory* route = nullptr;
  double kidnap_s = 1e300;
  double skip_s = 0.0;
  double routeTime(double t) const { return t < kidnap_s ? t : t + skip_s; }
  RobotState at(double t) const { return route->at(routeTime(t)); }
  // What the wheels felt from t_a to t_b (the jump itself is not felt).
  Pose2 wheelIncrement(double t_a, double t_b) const {
    if (t_a < kidnap_s && kidnap_s <= t_b)
      return compose(between(route->at(t_a).pose, route->at(kidnap_s).pose),
                     between(route->at(kidnap_s + skip_s).pose, route->at(t_b + skip_s).pose));
    return between(at(t_a).pose, at(t_b).pose);
  }
};

std::vector<double> stampsUpTo(double duration_s, double hz, double phase_s) {
  std::vector<double> t;
  for (long k = 0;; ++k) {
    const double tk = phase_s + static_cast<double>(k) / hz;
    if (tk > duration_s + 1e-9) break;
    t.push_back(tk);
  }
  return t;
}

Sighting spuriousDecode(const CameraModel& cam, const FalsePositiveSpec& fp, const std::vector<int>& ids,
                        TimeNs stamp, const std::string& camera, const std::string& family, Rng& rng) {
  Sighting s;
  s.stamp_ns = stamp;
  s.camera = camera;
  s.family = family;
  s.tag_id = ids[static_cast<std::size_t>(uniform(rng, 0.0, static_cast<double>(ids.size()))) % ids.size()];
  const double size = uniform(rng, fp.size_px_min, fp.size_px_max);
  const double half = 0.5 * size, reach = 0.85 * size;
  // (y drawn first: see gaussian2 in sim/random.h)
  const double cy = uniform(rng, reach + 4, cam.height() - 1 - reach - 4);
  const double cx = uniform(rng, reach + 4, cam.width() - 1 - reach - 4);
  const Eigen::Vector2d c(cx, cy);
  const double th = uniform(rng, -M_PI, M_PI);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(th).toRotationMatrix();
  const double X[4] = {-1, 1, 1, -1}, Y[4] = {-1, -1, 1, 1};  // tag frame, y up
  for (int k = 0; k < 4; ++k) {
    const double jy = uniform(rng, -0.08, 0.08) * size;
    const double jx = uniform(rng, -0.08, 0.08) * size;
    const Eigen::Vector2d jitter(jx, jy);
    s.corners_px[k] = c + R * Eigen::Vector2d(half * X[k], -half * Y[k]) + jitter;  // image y down
  }
  return s;
}

}  // namespace

Rig buildRig(const RobotSpec& robot) {
  Rig rig;
  rig.base_frame = robot.base_frame;
  Eigen::Matrix3d R_base_optical;  // optical x right, y down, z forward -> base x forward, y left, z up
  R_base_optical.col(0) = Eigen::Vector3d(0, -1, 0);
  R_base_optical.col(1) = Eigen::Vector3d(0, 0, -1);
  R_base_optical.col(2) = Eigen::Vector3d(1, 0, 0);
  for (const auto& c : robot.cameras) {
    CameraIntrinsics k;
    k.width_px = c.width_px;
    k.height_px = c.height_px;
    // Equidistant: r = f theta, so the half width sees hfov/2.
    k.fx = k.fy = c.model == DistortionModel::kEquidistant ? 0.5 * c.width_px / (0.5 * c.hfov_deg * kDeg)
                                                            : 0.5 * c.width_px / std::tan(0.5 * c.hfov_deg * kDeg);
    k.cx = 0.5 * (c.width_px - 1) + c.principal_offset_px.x();
    k.cy = 0.5 * (c.height_px - 1) + c.principal_offset_px.y();
    k.model = c.model;
    k.coefficients = c.distortion;
    RigCamera rc;
    rc.name = c.name;
    rc.model = CameraModel(k);
    rc.T_base_camera.linear() = (Eigen::AngleAxisd(c.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(-c.pitch_deg * kDeg, Eigen::Vector3d::UnitY()))
                                    .toRotationMatrix() *
                                R_base_optical;
    rc.T_base_camera.translation() = c.position_m;
    rig.cameras.push_back(rc);
  }
  return rig;
}

SimulatedRun simulate(const Scenario& s, const SimulationOptions& opt) {
  validateScenario(s);
  const std::string& file = s.source_file;
  SimulatedRun run;
  run.scenario = s;
  run.seed = opt.seed;
  run.world = World(s.world);
  run.map = placeTags(s.world, file);
  const int codes = tagFamilyCodeCount(s.world.tags.family);
  if (codes == 0)
    throw InputError(file, 0, "world.tags.family",
                     "unknown tag family '" + s.world.tags.family + "' (tag36h11, tag25h9, tag16h5, tagStandard41h12)");
  for (const MapTag& t : run.map.tags())
    if (t.id >= codes)
      throw InputError(file, 0, "world.tags.first_id",
                       "tag id " + std::to_string(t.id) + " does not exist in " + t.family + " (ids 0.." +
                           std::to_string(codes - 1) + ")");
  if (s.events.false_positives && s.events.false_positives->id_max >= codes)
    throw InputError(file, 0, "events.false_positives.id_max", "ids of " + s.world.tags.family + " end at " +
                                                                   std::to_string(codes - 1));
  run.world_tags = run.map;
  run.rig = buildRig(s.robot);
  if (s.events.moved_tag) {
    const MovedTagSpec& m = *s.events.moved_tag;
    bool found = false;
    for (std::size_t i = 0; i < run.world_tags.tags().size(); ++i) {
      const MapTag& t = run.world_tags.tags()[i];
      if (t.id != m.id) continue;
      run.world_tags.setPose(i, t.T_map_tag * Eigen::Translation3d(m.shift_m));
      found = true;
    }
    if (!found) throw InputError(file, 0, "events.moved_tag.id", "no tag " + std::to_string(m.id) + " in the map");
  }

  const RouteTrajectory route(s.route, file);
  TruthMotion truth;
  truth.route = &route;
  if (s.events.kidnap) {
    const KidnapSpec& k = *s.events.kidnap;
    if (k.at_s >= route.duration_s())
      throw InputError(file, 0, "events.kidnap.at", "the route ends before the kidnap");
    const Pose2 from = route.at(k.at_s).pose;
    auto dist = [&](double t) { return std::hypot(route.at(t).pose.x - from.x, route.at(t).pose.y - from.y); };
    double hi = -1.0;
    for (double t = k.at_s; t <= route.duration_s(); t += 0.01)
      if (dist(t) >= k.distance_m) {
        hi = t;
        break;
      }
    if (hi < 0) throw InputError(file, 0, "events.kidnap.distance", "the route never gets that far from the kidnap point");
    double lo = std::max(k.at_s, hi - 0.01);
    for (int i = 0; i < 40; ++i) (dist(0.5 * (lo + hi)) >= k.distance_m ? hi : lo) = 0.5 * (lo + hi);
    truth.kidnap_s = k.at_s;
    truth.skip_s = hi - k.at_s;
  }
  const double duration = opt.duration_s >= 0.0 ? opt.duration_s : route.duration_s() - truth.skip_s;
  if (truth.kidnap_s <= duration) run.kidnap_stamp_ns = kStartStampNs + secondsToNs(truth.kidnap_s);
  auto stamp = [](double t) { return kStartStampNs + secondsToNs(t); };

  for (double t : stampsUpTo(duration, s.rates.groundtruth_hz, 0.0))
    run.groundtruth.push_back(StampedPose{stamp(t), toPose3(truth.at(t).pose)});
  {
    OdometrySimulator odo(s.noise.odometry, deriveSeed(opt.seed, kOdometryStream));
    const auto ts = stampsUpTo(duration, s.rates.odometry_hz, 0.0);
    for (std::size_t i = 0; i < ts.size(); ++i) {
      if (i > 0) {
        const Pose2 inc = truth.wheelIncrement(ts[i - 1], ts[i]);
        run.driven_m += std::hypot(inc.x, inc.y);
        odo.step(inc);
      }
      run.odometry.push_back(StampedPose{stamp(ts[i]), toPose3(odo.pose())});
    }
  }
  if (s.initial_pose.write) {
    Pose2 p = truth.at(0.0).pose;
    p.x += s.initial_pose.error_xy_m.x();
    p.y += s.initial_pose.error_xy_m.y();
    p.yaw = wrapAngle(p.yaw + s.initial_pose.error_yaw_deg * kDeg);
    run.initial_pose = StampedPose{stamp(0.0), toPose3(p)};
  }

  // Camera frames, each camera at its own phase.
  const double half_exposure = 0.5e-3 * s.rendering.exposure_ms;
  for (std::size_t c = 0; c < run.rig.cameras.size(); ++c) {
    const auto it = s.rates.camera_phase_ms.find(run.rig.cameras[c].name);
    const double phase = it == s.rates.camera_phase_ms.end() ? 0.0 : 1e-3 * it->second;
    const Pose3& T_base_camera = run.rig.cameras[c].T_base_camera;
    // RatesSpec::camera_time_offset_ms: stamp = true capture time - offset.
    const auto off = s.rates.camera_time_offset_ms.find(run.rig.cameras[c].name);
    const TimeNs offset_ns = off == s.rates.camera_time_offset_ms.end() ? 0 : secondsToNs(1e-3 * off->second);
    for (double t : stampsUpTo(duration, s.rates.camera_hz, phase)) {
      SimulatedFrame f;
      f.stamp_ns = stamp(t) - offset_ns;
      f.camera = static_cast<int>(c);
      f.T_map_camera = toPose3(truth.at(t).pose) * T_base_camera;
      const double t_open = std::max(0.0, t - half_exposure), t_close = std::min(duration, t + half_exposure);
      const bool jumps = t_open < truth.kidnap_s && truth.kidnap_s <= t_close;
      f.T_map_camera_open = jumps ? f.T_map_camera : toPose3(truth.at(t_open).pose) * T_base_camera;
      f.T_map_camera_close = jumps ? f.T_map_camera : toPose3(truth.at(t_close).pose) * T_base_camera;
      run.frames.push_back(f);
    }
  }
  std::stable_sort(run.frames.begin(), run.frames.end(), [](const SimulatedFrame& a, const SimulatedFrame& b) {
    return a.stamp_ns != b.stamp_ns ? a.stamp_ns < b.stamp_ns : a.camera < b.camera;
  });

  // Sightings: every visible true tag, corners plus pixel noise; spurious decodes.
  std::vector<int> fp_ids;
  if (s.events.false_positives) {
    std::set<int> mapped;
    for (const auto& t : run.map.tags()) mapped.insert(t.id);
    for (int id = s.events.false_positives->id_min; id <= s.events.false_positives->id_max; ++id)
      if (!mapped.count(id)) fp_ids.push_back(id);
    if (fp_ids.empty()) throw InputError(file, 0, "events.false_positives", "every id in [id_min, id_max] is in the map");
  }
  Rng rng(deriveSeed(opt.seed, kSightingStream));
  const double sigma = s.noise.pixel_noise_px;
  Rng tag_rng(deriveSeed(opt.seed, kTagShiftStream));  // NoiseSpec::corner_noise_per_tag_px
  const double tag_sigma = s.noise.corner_noise_per_tag_px;
  for (SimulatedFrame& f : run.frames) {
    const RigCamera& cam = run.rig.cameras[static_cast<std::size_t>(f.camera)];
    for (const MapTag& tag : run.world_tags.tags()) {
      const TagView v = viewTag(cam.model, f.T_map_camera, tag, &run.world, s.visibility);
      if (v.visibility != TagVisibility::kVisible) continue;
      Sighting sg;
      sg.stamp_ns = f.stamp_ns;
      sg.camera = cam.name;
      sg.family = tag.family;
      sg.tag_id = tag.id;
      Eigen::Vector2d shift = Eigen::Vector2d::Zero();
      if (tag_sigma > 0.0) shift = tag_sigma * sim_internal::gaussian2(tag_rng);
      for (int k = 0; k < 4; ++k)
        sg.corners_px[k] = v.corners_px[k] + shift + sigma * sim_internal::gaussian2(rng);
      run.sightings.push_back(sg);
    }
    if (!fp_ids.empty() && sim_internal::uniform01(rng) < s.events.false_positives->rate_per_frame) {
      const Sighting fp = spuriousDecode(cam.model, *s.events.false_positives, fp_ids, f.stamp_ns, cam.name,
                                         run.map.default_family, rng);
      f.spurious.push_back(fp);
      Sighting noisy = fp;
      for (int k = 0; k < 4; ++k) noisy.corners_px[k] += sigma * sim_internal::gaussian2(rng);
      run.sightings.push_back(noisy);
    }
  }
  return run;
}

Dataset datasetOf(const SimulatedRun& run) {
  Dataset d;
  d.dir = "simulated:" + run.scenario.name;
  d.map = run.map;
  d.rig = run.rig;
  d.odometry = run.odometry;
  d.groundtruth = run.groundtruth;
  d.sightings = run.sightings;
  d.initial_pose = run.initial_pose;
  return d;
}

}  // namespace visualloc
