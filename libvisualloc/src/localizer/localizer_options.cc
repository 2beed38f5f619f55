#include "visualloc/localizer/localizer_options.h"

#include <cmath>
#include <sstream>

#include <functional>
#include <map>
#include <utility>

#include "io/strict_yaml.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

class Checker {
 public:
  void positive(const char* key, double v) { check(std::isfinite(v) && v > 0.0, key, "must be > 0", v); }
  void nonNegative(const char* key, double v) { check(std::isfinite(v) && v >= 0.0, key, "must be >= 0", v); }
  void check(bool ok, const char* key, const char* what, double v) {
    if (ok) return;
    std::ostringstream s;
    s << key << ": " << what << " (got " << v << ")";
    problems.push_back(s.str());
  }
  std::vector<std::string> problems;
};

}  // namespace

std::vector<std::string> localizerOptionProblems(const LocalizerOptions& o) {
  Checker c;
  c.check(std::isfinite(o.max_correction_speed_mps), "max_correction_speed_mps", "must be finite",
          o.max_correction_speed_mps);
  c.check(std::isfinite(o.max_correction_rate_rad_s), "max_correction_rate_rad_s", "must be finite",
          o.max_correction_rate_rad_s);
  c.positive("max_smoothed_relocalization_m", o.max_smoothed_relocalization_m);
  c.check(std::isfinite(o.first_fix_max_sigma_m), "first_fix_max_sigma_m", "must be finite", o.first_fix_max_sigma_m);

  const GuidedDetectionOptions& g = o.guided;
  c.nonNegative("guided_detection/n_sigma", g.n_sigma);
  c.nonNegative("guided_detection/sweep_period_s", g.sweep_period_s);
  c.nonNegative("guided_detection/retry_full_frame_s", g.retry_full_frame_s);
  c.nonNegative("guided_detection/min_tag_px", g.min_tag_px);
  c.nonNegative("guided_detection/full_frame_period_s", g.full_frame_period_s);
  c.nonNegative("guided_detection/margin_fraction", g.margin_fraction);
  c.nonNegative("guided_detection/min_margin_px", g.min_margin_px);
  c.nonNegative("guided_detection/position_margin_m", g.position_margin_m);
  c.positive("guided_detection/max_sigma_m", g.max_sigma_m);

  const JointPoseOptions& m = o.measurement;
  c.positive("measurement/pixel_sigma_px", m.pixel_sigma_px);
  c.positive("measurement/max_height_error_m", m.max_height_error_m);
  c.positive("measurement/consensus_tol_m", m.consensus_tol_m);
  c.nonNegative("measurement/consensus_tol_per_m", m.consensus_tol_per_m);
  c.positive("measurement/max_tag_rms_px", m.max_tag_rms_px);
  c.nonNegative("measurement/ambiguity_chi2", m.ambiguity_chi2);
  c.positive("measurement/max_range_m", m.max_range_m);

  const EkfOptions& e = o.ekf;
  c.nonNegative("ekf/a_tt", e.a_tt);
  c.nonNegative("ekf/a_tr", e.a_tr);
  c.nonNegative("ekf/a_rr", e.a_rr);
  c.nonNegative("ekf/a_rt", e.a_rt);
  c.nonNegative("ekf/floor_trans_m_per_sqrt_s", e.floor_trans_m_per_sqrt_s);
  c.nonNegative("ekf/floor_rot_rad_per_sqrt_s", e.floor_rot_rad_per_sqrt_s);
  c.positive("ekf/gate_chi2", e.gate_chi2);
  c.positive("ekf/lone_tag_max_sigma_m", e.lone_tag_max_sigma_m);
  c.nonNegative("ekf/scale_sigma", e.scale_sigma);
  c.nonNegative("ekf/turn_sigma", e.turn_sigma);
  c.nonNegative("ekf/drift_sigma", e.drift_sigma);
  c.nonNegative("ekf/odom_error_walk", e.odom_error_walk);
  c.check(e.reloc_count >= 1, "ekf/reloc_count", "must be >= 1", e.reloc_count);
  c.positive("ekf/reloc_radius_m", e.reloc_radius_m);
  c.positive("ekf/reloc_angle_rad", e.reloc_angle_rad);
  c.positive("ekf/history_s", e.history_s);
  c.positive("ekf/init_sigma_m", e.init_sigma_m);
  c.positive("ekf/init_sigma_rad", e.init_sigma_rad);
  c.nonNegative("ekf/doubt_s", e.doubt_s);

  const SeedOptions& s = o.seed;
  c.positive("seed/range_near_m", s.range_near_m);
  c.check(s.range_mid_m > s.range_near_m, "seed/range_mid_m", "must be > seed/range_near_m", s.range_mid_m);
  c.positive("seed/w_near", s.w_near);
  c.positive("seed/w_mid", s.w_mid);
  c.positive("seed/w_far", s.w_far);
  c.positive("seed/disk_radius_m", s.disk_radius_m);
  c.positive("seed/disk_angle_rad", s.disk_angle_rad);
  c.nonNegative("seed/odom_weight", s.odom_weight);

  const OnlineOptions& n = o.online;
  c.positive("odom_timeout_s", n.odom_timeout_s);
  c.nonNegative("max_image_ahead_s", n.max_image_ahead_s);
  c.nonNegative("time_jump_reset_s", n.time_jump_reset_s);
  c.nonNegative("output_delay_s", n.output_delay_s);
  c.check(!(n.output_delay_s >= o.ekf.history_s), "output_delay_s", "must be < ekf/history_s (the filter's history)",
          n.output_delay_s);
  c.nonNegative("stale_odom_speed_mps", n.stale_odom_speed_mps);
  c.nonNegative("stale_odom_yaw_rate_rad_s", n.stale_odom_yaw_rate_rad_s);
  c.nonNegative("max_image_rate_hz", n.max_image_rate_hz);
  c.positive("nominal_sigma_m", n.nominal_sigma_m);
  c.positive("nominal_sigma_rad", n.nominal_sigma_rad);
  return c.problems;
}

void validateLocalizerOptions(const LocalizerOptions& options) {
  const std::vector<std::string> problems = localizerOptionProblems(options);
  if (problems.empty()) return;
  std::string all;
  for (const std::string& p : problems) all += (all.empty() ? "" : "\n") + p;
  throw InputError(all);
}

namespace {

using io_internal::YamlField;
using io_internal::YamlMapping;
using Setter = std::function<void(const YamlField&)>;
using Keys = std::vector<std::pair<std::string, Setter>>;

Setter number(double* v) { return [v](const YamlField& f) { *v = f.asFiniteDouble(); }; }
Setter number(float* v) { return [v](const YamlField& f) { *v = static_cast<float>(f.asFiniteDouble()); }; }
Setter integer(int* v) { return [v](const YamlField& f) { *v = f.asInt(); }; }
Setter boolean(bool* v) { return [v](const YamlField& f) { *v = f.asBool(); }; }
Setter ignored() { return [](const YamlField&) {}; }

// The node's own keys (visualloc_ros/node_options.cc) in the same file.
const char* const kNodeKeys[] = {
    "map_file", "rig_file", "cameras", "wait_for_files_s", "map_frame", "odom_frame", "base_frame",
    "publish_tf", "publish_camera_tf", "odom_source", "odom_tf_poll_hz", "odom_wait_s", "odom_queue_size",
    "tf_rate_hz", "transform_tolerance_s", "max_position_sigma_m", "debug_image", "camera_timeout_s",
    "image_queue_size", "sightings_file", "log_sightings", "sightings_flush_s", "diagnostic_period"};

// Reads `keys` of the mapping `field` (only those; each at most once);
// records each key's line under its "/" path for the range errors.
void readMapping(const YamlField& field, const std::string& prefix, const Keys& keys,
                 std::map<std::string, int>* lines) {
  std::vector<std::string> allowed;
  for (const auto& k : keys) allowed.push_back(k.first);
  const YamlMapping m(field, allowed);
  for (const auto& [key, set] : keys) {
    if (!m.has(key)) continue;
    const YamlField f = m.get(key);
    (*lines)[prefix + key] = f.line();
    set(f);
  }
}

}  // namespace

LocalizerOptions parseLocalizerOptions(const std::string& yaml_text, const std::string& source_name) {
  LocalizerOptions o;
  const YAML::Node root = io_internal::parseYamlDocument(yaml_text, source_name);
  const YamlField root_field(source_name, root, "", std::max(1, root.Mark().line + 1));
  std::map<std::string, int> lines;
  DetectorOptions& d = o.detector;
  GuidedDetectionOptions& g = o.guided;
  JointPoseOptions& m = o.measurement;
  EkfOptions& e = o.ekf;
  SeedOptions& s = o.seed;
  OnlineOptions& n = o.online;
  const auto sub = [&](const std::string& name, Keys keys) {
    return std::make_pair(name, Setter([&lines, name, keys](const YamlField& f) {
                            readMapping(f, name + "/", keys, &lines);
                          }));
  };
  Keys top = {
      {"fusion",
       [&](const YamlField& f) {
         const std::string v = f.asString();
         if (!parseFusionMode(v, &o.mode)) f.fail("must be 'ekf', 'seed' or 'odometry', got '" + v + "'");
       }},
      {"max_correction_speed_mps", number(&o.max_correction_speed_mps)},
      {"first_fix_max_sigma_m", number(&o.first_fix_max_sigma_m)},
      {"max_correction_rate_rad_s", number(&o.max_correction_rate_rad_s)},
      {"odom_timeout_s", number(&n.odom_timeout_s)},
      {"max_image_ahead_s", number(&n.max_image_ahead_s)},
      {"time_jump_reset_s", number(&n.time_jump_reset_s)},
      {"output_delay_s", number(&n.output_delay_s)},
      {"stale_odom_speed_mps", number(&n.stale_odom_speed_mps)},
      {"stale_odom_yaw_rate_rad_s", number(&n.stale_odom_yaw_rate_rad_s)},
      {"max_image_rate_hz", number(&n.max_image_rate_hz)},
      {"nominal_sigma_m", number(&n.nominal_sigma_m)},
      {"nominal_sigma_rad", number(&n.nominal_sigma_rad)},
      {"use_camera_info", boolean(&n.wait_for_intrinsics)},
      sub("detector", {{"families", [&](const YamlField& f) { d.families = f.asStringList(); }},
                       {"decimate", number(&d.decimate)},
                       {"blur_sigma", number(&d.blur_sigma)},
                       {"threads", integer(&d.threads)},
                       {"refine_edges", boolean(&d.refine_edges)},
                       {"sharpening", number(&d.sharpening)},
                       {"min_decision_margin", number(&d.min_decision_margin)},
                       {"max_hamming", integer(&d.max_hamming)}}),
      sub("guided_detection", {{"enabled", boolean(&g.enabled)},
                               {"full_frame_period_s", number(&g.full_frame_period_s)},
                               {"margin_fraction", number(&g.margin_fraction)},
                               {"min_margin_px", number(&g.min_margin_px)},
                               {"position_margin_m", number(&g.position_margin_m)},
                               {"max_sigma_m", number(&g.max_sigma_m)},
                               {"retry_full_frame_s", number(&g.retry_full_frame_s)},
                               {"min_tag_px", number(&g.min_tag_px)},
                               {"n_sigma", number(&g.n_sigma)},
                               {"sweep_period_s", number(&g.sweep_period_s)}}),
      sub("measurement", {{"pixel_sigma_px", number(&m.pixel_sigma_px)},
                          {"max_height_error_m", number(&m.max_height_error_m)},
                          {"consensus_tol_m", number(&m.consensus_tol_m)},
                          {"consensus_tol_per_m", number(&m.consensus_tol_per_m)},
                          {"max_tag_rms_px", number(&m.max_tag_rms_px)},
                          {"ambiguity_chi2", number(&m.ambiguity_chi2)},
                          {"max_range_m", number(&m.max_range_m)}}),
      sub("ekf", {{"a_tt", number(&e.a_tt)},
                  {"a_tr", number(&e.a_tr)},
                  {"a_rr", number(&e.a_rr)},
                  {"a_rt", number(&e.a_rt)},
                  {"floor_trans_m_per_sqrt_s", number(&e.floor_trans_m_per_sqrt_s)},
                  {"floor_rot_rad_per_sqrt_s", number(&e.floor_rot_rad_per_sqrt_s)},
                  {"gate_chi2", number(&e.gate_chi2)},
                  {"lone_tag_max_sigma_m", number(&e.lone_tag_max_sigma_m)},
                  {"lone_tags_while_unsure", boolean(&e.lone_tags_while_unsure)},
                  {"doubt_s", number(&e.doubt_s)},
                  {"reloc_count", integer(&e.reloc_count)},
                  {"reloc_radius_m", number(&e.reloc_radius_m)},
                  {"reloc_angle_rad", number(&e.reloc_angle_rad)},
                  {"history_s", number(&e.history_s)},
                  {"init_sigma_m", number(&e.init_sigma_m)},
                  {"init_sigma_rad", number(&e.init_sigma_rad)},
                  {"estimate_odometry_errors", boolean(&e.estimate_odometry_errors)},
                  {"scale_sigma", number(&e.scale_sigma)},
                  {"turn_sigma", number(&e.turn_sigma)},
                  {"drift_sigma", number(&e.drift_sigma)},
                  {"odom_error_walk", number(&e.odom_error_walk)}}),
      sub("seed", {{"range_near_m", number(&s.range_near_m)},
                   {"range_mid_m", number(&s.range_mid_m)},
                   {"w_near", number(&s.w_near)},
                   {"w_mid", number(&s.w_mid)},
                   {"w_far", number(&s.w_far)},
                   {"disk_radius_m", number(&s.disk_radius_m)},
                   {"disk_angle_rad", number(&s.disk_angle_rad)},
                   {"odom_weight", number(&s.odom_weight)}}),
  };
  for (const char* k : kNodeKeys) top.emplace_back(k, ignored());
  readMapping(root_field, "", top, &lines);
  // As the node: guided_detection/enabled chooses the detection, the guided
  // search looks no farther than the measurement uses tags.
  o.detection = g.enabled ? DetectionMode::kGuided : DetectionMode::kFull;
  g.max_range_m = m.max_range_m;

  const std::vector<std::string> problems = localizerOptionProblems(o);
  if (!problems.empty()) {
    const std::string& p = problems.front();
    const std::string key = p.substr(0, p.find(": "));
    const auto it = lines.find(key);
    throw InputError(source_name, it == lines.end() ? 0 : it->second, key,
                     p.substr(std::min(p.size(), key.size() + 2)) +
                         (it == lines.end() ? " (the default, given the other values)" : ""));
  }
  try {
    TagDetector check(o.detector);  // families, decimate, threads, ... : TagDetector's own ranges
  } catch (const InputError& err) {
    throw InputError(source_name, lines.count("detector/families") ? lines["detector/families"] : 0, "detector",
                     err.what());
  }
  return o;
}

LocalizerOptions loadLocalizerOptions(const std::string& path) {
  return parseLocalizerOptions(readWholeFile(path), path);
}

}  // namespace visualloc
