#include "node_options.h"

#include <cmath>

#include "strict_params.h"
#include "visualloc/localizer/localizer_options.h"

namespace visualloc_ros {
namespace {

void loadDetector(StrictParams& p, visualloc::DetectorOptions* d) {
  p.get("detector/families", &d->families);
  p.get("detector/decimate", &d->decimate);
  p.get("detector/blur_sigma", &d->blur_sigma);
  p.get("detector/threads", &d->threads);
  p.get("detector/refine_edges", &d->refine_edges);
  p.get("detector/sharpening", &d->sharpening);
  p.get("detector/min_decision_margin", &d->min_decision_margin);
  p.get("detector/max_hamming", &d->max_hamming);
  // The ranges are checked by the core (OnlineLocalizer builds a TagDetector at start-up).
}

void loadGuided(StrictParams& p, visualloc::GuidedDetectionOptions* g) {
  p.get("guided_detection/enabled", &g->enabled);
  p.get("guided_detection/full_frame_period_s", &g->full_frame_period_s);
  p.get("guided_detection/margin_fraction", &g->margin_fraction);
  p.get("guided_detection/min_margin_px", &g->min_margin_px);
  p.get("guided_detection/position_margin_m", &g->position_margin_m);
  p.get("guided_detection/max_sigma_m", &g->max_sigma_m);
  p.get("guided_detection/retry_full_frame_s", &g->retry_full_frame_s);
  p.get("guided_detection/min_tag_px", &g->min_tag_px);
  p.get("guided_detection/n_sigma", &g->n_sigma);
  p.get("guided_detection/sweep_period_s", &g->sweep_period_s);
}

void loadMeasurement(StrictParams& p, visualloc::JointPoseOptions* m) {
  p.get("measurement/pixel_sigma_px", &m->pixel_sigma_px);
  p.get("measurement/max_height_error_m", &m->max_height_error_m);
  p.get("measurement/consensus_tol_m", &m->consensus_tol_m);
  p.get("measurement/consensus_tol_per_m", &m->consensus_tol_per_m);
  p.get("measurement/max_tag_rms_px", &m->max_tag_rms_px);
  p.get("measurement/ambiguity_chi2", &m->ambiguity_chi2);
  p.get("measurement/max_range_m", &m->max_range_m);
}

void loadEkf(StrictParams& p, visualloc::EkfOptions* e) {
  p.get("ekf/a_tt", &e->a_tt);
  p.get("ekf/a_tr", &e->a_tr);
  p.get("ekf/a_rr", &e->a_rr);
  p.get("ekf/a_rt", &e->a_rt);
  p.get("ekf/floor_trans_m_per_sqrt_s", &e->floor_trans_m_per_sqrt_s);
  p.get("ekf/floor_rot_rad_per_sqrt_s", &e->floor_rot_rad_per_sqrt_s);
  p.get("ekf/gate_chi2", &e->gate_chi2);
  p.get("ekf/lone_tag_max_sigma_m", &e->lone_tag_max_sigma_m);
  p.get("ekf/lone_tags_while_unsure", &e->lone_tags_while_unsure);
  p.get("ekf/doubt_s", &e->doubt_s);
  p.get("ekf/reloc_count", &e->reloc_count);
  p.get("ekf/reloc_radius_m", &e->reloc_radius_m);
  p.get("ekf/reloc_angle_rad", &e->reloc_angle_rad);
  p.get("ekf/history_s", &e->history_s);
  p.get("ekf/init_sigma_m", &e->init_sigma_m);
  p.get("ekf/init_sigma_rad", &e->init_sigma_rad);
  p.get("ekf/estimate_odometry_errors", &e->estimate_odometry_errors);
  p.get("ekf/scale_sigma", &e->scale_sigma);
  p.get("ekf/turn_sigma", &e->turn_sigma);
  p.get("ekf/drift_sigma", &e->drift_sigma);
  p.get("ekf/odom_error_walk", &e->odom_error_walk);
}

void loadSeed(StrictParams& p, visualloc::SeedOptions* s) {
  p.get("seed/range_near_m", &s->range_near_m);
  p.get("seed/range_mid_m", &s->range_mid_m);
  p.get("seed/w_near", &s->w_near);
  p.get("seed/w_mid", &s->w_mid);
  p.get("seed/w_far", &s->w_far);
  p.get("seed/disk_radius_m", &s->disk_radius_m);
  p.get("seed/disk_angle_rad", &s->disk_angle_rad);
  p.get("seed/odom_weight", &s->odom_weight);
}

}  // namespace

NodeOptions loadNodeOptions(const ros::NodeHandle& pnh) {
  NodeOptions o;
  StrictParams p(pnh);
  p.require("map_file", &o.map_file);
  p.require("rig_file", &o.rig_file);
  p.get("cameras", &o.cameras);
  p.get("use_camera_info", &o.use_camera_info);
  p.get("wait_for_files_s", &o.wait_for_files_s);
  p.nonNegative("wait_for_files_s", o.wait_for_files_s);

  p.get("map_frame", &o.map_frame);
  p.get("odom_frame", &o.odom_frame);
  p.get("base_frame", &o.base_frame);
  p.get("publish_tf", &o.publish_tf);
  p.get("publish_camera_tf", &o.publish_camera_tf);
  p.check(!o.map_frame.empty(), "map_frame", "must not be empty");
  p.check(!o.odom_frame.empty(), "odom_frame", "must not be empty");
  p.check(o.map_frame != o.odom_frame, "odom_frame", "must differ from map_frame");

  p.get("odom_source", &o.odom_source);
  p.check(o.odom_source == "topic" || o.odom_source == "tf", "odom_source",
          "must be 'topic' or 'tf', got '" + o.odom_source + "'");
  p.get("odom_tf_poll_hz", &o.odom_tf_poll_hz);
  p.positive("odom_tf_poll_hz", o.odom_tf_poll_hz);
  visualloc::OnlineOptions& online = o.localizer.online;
  p.get("odom_timeout_s", &online.odom_timeout_s);
  p.get("odom_wait_s", &o.odom_wait_s);
  p.nonNegative("odom_wait_s", o.odom_wait_s);
  p.get("max_image_ahead_s", &online.max_image_ahead_s);
  p.get("time_jump_reset_s", &online.time_jump_reset_s);
  p.get("output_delay_s", &online.output_delay_s);
  p.get("stale_odom_speed_mps", &online.stale_odom_speed_mps);
  p.get("stale_odom_yaw_rate_rad_s", &online.stale_odom_yaw_rate_rad_s);

  p.get("tf_rate_hz", &o.tf_rate_hz);
  p.check(o.tf_rate_hz > 0.0 && o.tf_rate_hz <= 1000.0, "tf_rate_hz", "must be in (0, 1000]");
  p.get("transform_tolerance_s", &o.transform_tolerance_s);
  p.check(o.transform_tolerance_s >= 0.0 && o.transform_tolerance_s <= 10.0, "transform_tolerance_s",
          "must be in [0, 10]");

  p.get("camera_timeout_s", &o.camera_timeout_s);
  p.positive("camera_timeout_s", o.camera_timeout_s);
  p.get("image_queue_size", &o.image_queue_size);
  p.check(o.image_queue_size >= 1 && o.image_queue_size <= 10, "image_queue_size", "must be in 1..10");
  p.get("max_image_rate_hz", &online.max_image_rate_hz);
  p.get("odom_queue_size", &o.odom_queue_size);
  p.check(o.odom_queue_size >= 1, "odom_queue_size", "must be >= 1");

  p.get("max_position_sigma_m", &o.max_position_sigma_m);
  p.positive("max_position_sigma_m", o.max_position_sigma_m);
  p.get("nominal_sigma_m", &online.nominal_sigma_m);
  p.get("nominal_sigma_rad", &online.nominal_sigma_rad);

  p.get("sightings_file", &o.sightings_file);
  p.check(!o.sightings_file.empty(), "sightings_file", "must not be empty");
  p.get("log_sightings", &o.log_sightings);
  p.get("sightings_flush_s", &o.sightings_flush_s);
  p.positive("sightings_flush_s", o.sightings_flush_s);

  p.get("debug_image/axis_fraction", &o.debug_axis_fraction);
  p.positive("debug_image/axis_fraction", o.debug_axis_fraction);

  std::string fusion = visualloc::fusionModeName(o.localizer.mode);
  p.get("fusion", &fusion);
  p.check(visualloc::parseFusionMode(fusion, &o.localizer.mode), "fusion",
          "must be 'ekf', 'seed' or 'odometry', got '" + fusion + "'");
  p.get("max_correction_speed_mps", &o.localizer.max_correction_speed_mps);
  p.get("max_correction_rate_rad_s", &o.localizer.max_correction_rate_rad_s);
  p.get("first_fix_max_sigma_m", &o.localizer.first_fix_max_sigma_m);
  loadDetector(p, &o.localizer.detector);
  loadGuided(p, &o.localizer.guided);
  loadMeasurement(p, &o.localizer.measurement);
  o.localizer.guided.max_range_m = o.localizer.measurement.max_range_m;
  o.localizer.detection = o.localizer.guided.enabled ? visualloc::DetectionMode::kGuided : visualloc::DetectionMode::kFull;
  loadEkf(p, &o.localizer.ekf);
  loadSeed(p, &o.localizer.seed);
  online.wait_for_intrinsics = o.use_camera_info;
  // The ranges: the core's one check, each problem named by its key.
  for (const std::string& problem : visualloc::localizerOptionProblems(o.localizer)) {
    const std::size_t colon = problem.find(": ");
    p.check(false, problem.substr(0, colon), colon == std::string::npos ? problem : problem.substr(colon + 2));
  }

  p.allow("diagnostic_period");  // read by diagnostic_updater itself
  p.finish();
  return o;
}

}  // namespace visualloc_ros
