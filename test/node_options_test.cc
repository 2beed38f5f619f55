// The node's start-up contract, with a ROS master (rostest):
//  - config/visualloc.yaml (what the launch files load) is accepted and its
//    values are the compiled-in defaults (the documentation cannot drift);
//  - an unknown key, a wrong type, a bad value, a missing required key each
//    stop start-up with a message naming the key;
//  - a missing map file: the node process exits non-zero naming the file;
//  - with valid files the node starts and latches ~tag_map / ~rig as YAML the
//    core parses back to the same map and rig.
#include <array>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include "node.h"
#include "node_options.h"
#include "visualloc/core/error.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc_ros {
namespace {

std::string loadError(const std::string& ns) {
  try {
    loadNodeOptions(ros::NodeHandle(ns));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void setRequired(const std::string& ns) {
  ros::param::set(ns + "/map_file", "/tmp/m.yaml");
  ros::param::set(ns + "/rig_file", "/tmp/r.yaml");
}

double defaultMaxRangeM() { return visualloc::JointPoseOptions().max_range_m; }

TEST(NodeOptions, ShippedConfigHoldsTheDefaults) {
  NodeOptions o;
  ASSERT_NO_THROW(o = loadNodeOptions(ros::NodeHandle("~")));
  const NodeOptions d;
  EXPECT_EQ(o.cameras, d.cameras);
  EXPECT_EQ(o.use_camera_info, d.use_camera_info);
  EXPECT_EQ(o.localizer.online.wait_for_intrinsics, d.use_camera_info);
  EXPECT_EQ(o.localizer.detection, visualloc::DetectionMode::kGuided);  // guided_detection/enabled: true
  EXPECT_EQ(o.wait_for_files_s, d.wait_for_files_s);
  EXPECT_EQ(o.map_frame, d.map_frame);
  EXPECT_EQ(o.odom_frame, d.odom_frame);
  EXPECT_EQ(o.base_frame, d.base_frame);
  EXPECT_EQ(o.publish_tf, d.publish_tf);
  EXPECT_EQ(o.publish_camera_tf, d.publish_camera_tf);
  EXPECT_EQ(o.odom_source, d.odom_source);
  EXPECT_EQ(o.odom_tf_poll_hz, d.odom_tf_poll_hz);
  EXPECT_EQ(o.localizer.online.odom_timeout_s, d.localizer.online.odom_timeout_s);
  EXPECT_EQ(o.odom_wait_s, d.odom_wait_s);
  EXPECT_EQ(o.localizer.online.max_image_ahead_s, d.localizer.online.max_image_ahead_s);
  EXPECT_EQ(o.localizer.online.stale_odom_speed_mps, d.localizer.online.stale_odom_speed_mps);
  EXPECT_EQ(o.localizer.online.stale_odom_yaw_rate_rad_s, d.localizer.online.stale_odom_yaw_rate_rad_s);
  EXPECT_EQ(o.localizer.online.max_image_rate_hz, d.localizer.online.max_image_rate_hz);
  EXPECT_EQ(o.localizer.online.time_jump_reset_s, d.localizer.online.time_jump_reset_s);
  EXPECT_EQ(o.tf_rate_hz, d.tf_rate_hz);
  EXPECT_EQ(o.transform_tolerance_s, d.transform_tolerance_s);
  EXPECT_EQ(o.camera_timeout_s, d.camera_timeout_s);
  EXPECT_EQ(o.image_queue_size, d.image_queue_size);
  EXPECT_EQ(o.odom_queue_size, d.odom_queue_size);
  EXPECT_EQ(o.max_position_sigma_m, d.max_position_sigma_m);
  EXPECT_EQ(o.localizer.online.nominal_sigma_m, d.localizer.online.nominal_sigma_m);
  EXPECT_EQ(o.localizer.online.nominal_sigma_rad, d.localizer.online.nominal_sigma_rad);
  EXPECT_EQ(o.sightings_file, d.sightings_file);
  EXPECT_EQ(o.log_sightings, d.log_sightings);
  EXPECT_EQ(o.sightings_flush_s, d.sightings_flush_s);
  EXPECT_EQ(o.debug_axis_fraction, d.debug_axis_fraction);

  EXPECT_EQ(o.localizer.guided.enabled, d.localizer.guided.enabled);
  EXPECT_EQ(o.localizer.guided.full_frame_period_s, d.localizer.guided.full_frame_period_s);
  EXPECT_EQ(o.localizer.guided.margin_fraction, d.localizer.guided.margin_fraction);
  EXPECT_EQ(o.localizer.guided.min_margin_px, d.localizer.guided.min_margin_px);
  EXPECT_EQ(o.localizer.guided.position_margin_m, d.localizer.guided.position_margin_m);
  EXPECT_EQ(o.localizer.guided.max_sigma_m, d.localizer.guided.max_sigma_m);
  EXPECT_EQ(o.localizer.guided.retry_full_frame_s, d.localizer.guided.retry_full_frame_s);
  EXPECT_EQ(o.localizer.guided.min_tag_px, d.localizer.guided.min_tag_px);
  EXPECT_EQ(o.localizer.guided.n_sigma, d.localizer.guided.n_sigma);
  EXPECT_EQ(o.localizer.guided.sweep_period_s, d.localizer.guided.sweep_period_s);
  EXPECT_EQ(o.localizer.guided.max_range_m, defaultMaxRangeM());

  const visualloc::LocalizerOptions& l = o.localizer;
  const visualloc::LocalizerOptions dl;
  EXPECT_EQ(l.mode, dl.mode);
  EXPECT_EQ(l.max_correction_speed_mps, dl.max_correction_speed_mps);
  EXPECT_EQ(l.max_correction_rate_rad_s, dl.max_correction_rate_rad_s);
  EXPECT_EQ(l.detector.families, dl.detector.families);
  EXPECT_EQ(l.detector.decimate, dl.detector.decimate);
  EXPECT_EQ(l.detector.blur_sigma, dl.detector.blur_sigma);
  EXPECT_EQ(l.detector.threads, dl.detector.threads);
  EXPECT_EQ(l.detector.refine_edges, dl.detector.refine_edges);
  EXPECT_EQ(l.detector.sharpening, dl.detector.sharpening);
  EXPECT_EQ(l.detector.min_decision_margin, dl.detector.min_decision_margin);
  EXPECT_EQ(l.detector.max_hamming, dl.detector.max_hamming);
  EXPECT_EQ(l.measurement.pixel_sigma_px, dl.measurement.pixel_sigma_px);
  EXPECT_EQ(l.measurement.max_height_error_m, dl.measurement.max_height_error_m);
  EXPECT_EQ(l.measurement.consensus_tol_m, dl.measurement.consensus_tol_m);
  EXPECT_EQ(l.measurement.consensus_tol_per_m, dl.measurement.consensus_tol_per_m);
  EXPECT_EQ(l.measurement.max_tag_rms_px, dl.measurement.max_tag_rms_px);
  EXPECT_EQ(l.measurement.ambiguity_chi2, dl.measurement.ambiguity_chi2);
  EXPECT_EQ(l.measurement.max_range_m, dl.measurement.max_range_m);
  EXPECT_EQ(l.ekf.a_tt, dl.ekf.a_tt);
  EXPECT_EQ(l.ekf.a_tr, dl.ekf.a_tr);
  EXPECT_EQ(l.ekf.a_rr, dl.ekf.a_rr);
  EXPECT_EQ(l.ekf.a_rt, dl.ekf.a_rt);
  EXPECT_EQ(l.ekf.floor_trans_m_per_sqrt_s, dl.ekf.floor_trans_m_per_sqrt_s);
  EXPECT_EQ(l.ekf.floor_rot_rad_per_sqrt_s, dl.ekf.floor_rot_rad_per_sqrt_s);
  EXPECT_EQ(l.ekf.gate_chi2, dl.ekf.gate_chi2);
  EXPECT_EQ(l.ekf.lone_tag_max_sigma_m, dl.ekf.lone_tag_max_sigma_m);
  EXPECT_EQ(l.ekf.estimate_odometry_errors, dl.ekf.estimate_odometry_errors);
  EXPECT_EQ(l.ekf.scale_sigma, dl.ekf.scale_sigma);
  EXPECT_EQ(l.ekf.turn_sigma, dl.ekf.turn_sigma);
  EXPECT_EQ(l.ekf.drift_sigma, dl.ekf.drift_sigma);
  EXPECT_EQ(l.ekf.odom_error_walk, dl.ekf.odom_error_walk);
  EXPECT_EQ(l.ekf.reloc_count, dl.ekf.reloc_count);
  EXPECT_EQ(l.ekf.reloc_radius_m, dl.ekf.reloc_radius_m);
  EXPECT_EQ(l.ekf.reloc_angle_rad, dl.ekf.reloc_angle_rad);
  EXPECT_EQ(l.ekf.history_s, dl.ekf.history_s);
  EXPECT_EQ(l.ekf.init_sigma_m, dl.ekf.init_sigma_m);
  EXPECT_EQ(l.ekf.init_sigma_rad, dl.ekf.init_sigma_rad);
  EXPECT_EQ(l.seed.range_near_m, dl.seed.range_near_m);
  EXPECT_EQ(l.seed.range_mid_m, dl.seed.range_mid_m);
  EXPECT_EQ(l.seed.w_near, dl.seed.w_near);
  EXPECT_EQ(l.seed.w_mid, dl.seed.w_mid);
  EXPECT_EQ(l.seed.w_far, dl.seed.w_far);
  EXPECT_EQ(l.seed.disk_radius_m, dl.seed.disk_radius_m);
  EXPECT_NEAR(l.seed.disk_angle_rad, dl.seed.disk_angle_rad, 1e-15);
  EXPECT_EQ(l.seed.odom_weight, dl.seed.odom_weight);
}

TEST(NodeOptions, UnknownKeyIsNamedWithASuggestion) {
  setRequired("/case_unknown");
  ros::param::set("/case_unknown/detector/decimat", 2.0);
  const std::string e = loadError("/case_unknown");
  EXPECT_NE(e.find("/case_unknown/detector/decimat: unknown parameter"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'detector/decimate'"), std::string::npos) << e;
}

TEST(NodeOptions, WrongTypesAndValuesAreNamed) {
  setRequired("/case_values");
  ros::param::set("/case_values/tf_rate_hz", std::string("fast"));
  ros::param::set("/case_values/fusion", std::string("kalman"));
  ros::param::set("/case_values/odom_source", std::string("wheels"));
  ros::param::set("/case_values/transform_tolerance_s", -1.0);
  ros::param::set("/case_values/image_queue_size", 1.5);
  ros::param::set("/case_values/ekf/gate_chi2", -1.0);      // checked by the core's one check
  ros::param::set("/case_values/odom_timeout_s", 0.0);      // an online-loop key, likewise
  const std::string e = loadError("/case_values");
  EXPECT_NE(e.find("/case_values/tf_rate_hz: must be a finite number"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/fusion: must be 'ekf', 'seed' or 'odometry', got 'kalman'"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/odom_source"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/transform_tolerance_s: must be in [0, 10]"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/image_queue_size: must be an integer"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/ekf/gate_chi2: must be > 0 (got -1)"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_values/odom_timeout_s: must be > 0 (got 0)"), std::string::npos) << e;
}

TEST(NodeOptions, RequiredFilesAreNamed) {
  ros::param::set("/case_required/fusion", std::string("seed"));
  const std::string e = loadError("/case_required");
  EXPECT_NE(e.find("/case_required/map_file: required"), std::string::npos) << e;
  EXPECT_NE(e.find("/case_required/rig_file: required"), std::string::npos) << e;
}

TEST(NodeProcess, MissingMapFileExitsNonZeroNamingTheFile) {
  const std::string cmd = std::string(VISUALLOC_NODE_EXE) +
                          " __name:=vl_missing_map _map_file:=/nonexistent/map.yaml _rig_file:=/nonexistent/rig.yaml 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("/nonexistent/map.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot start"), std::string::npos) << out;
}

// Runs a shell command; its output (stdout + stderr) and exit status.
int runCommand(const std::string& cmd, std::string* out) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) *out += buf.data();
  return pclose(p);
}

// A valid map (3 tags) and rig (cameras front, back) in dir.
void writeMapAndRig(const std::string& dir, visualloc::TagMap* map_out) {
  std::filesystem::create_directories(dir);
  visualloc::TagMap map;
  for (int id = 0; id < 3; ++id) {
    visualloc::MapTag t;
    t.id = id;
    t.size_m = 0.2;
    t.T_map_tag = visualloc::makePose(Eigen::Vector3d(2.0 * id, 3.0, 1.5),
                                      Eigen::Quaterniond(0.5, 0.5, -0.5, -0.5));
    map.add(t);
  }
  visualloc::saveTagMap(map, dir + "/map.yaml");
  visualloc::Rig rig;
  visualloc::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  k.model = visualloc::DistortionModel::kPlumbBob;
  k.coefficients = {0, 0, 0, 0, 0};
  for (const char* name : {"front", "back"}) {
    visualloc::RigCamera c;
    c.name = name;
    c.model = visualloc::CameraModel(k);
    rig.cameras.push_back(c);
  }
  visualloc::saveRig(rig, dir + "/rig.yaml");
  if (map_out) *map_out = map;
}

TEST(NodeProcess, MapStillMissingAfterWaitingExitsNonZeroNamingIt) {
  // The rig is there, the map never comes: after ~wait_for_files_s the node
  // gives up with the map's name (a simulator or a copy that never finished).
  const std::string dir = "/tmp/visualloc_node_options_test_wait";
  writeMapAndRig(dir, nullptr);
  std::filesystem::remove(dir + "/map.yaml");
  std::string out;
  const ros::WallTime t0 = ros::WallTime::now();
  const int status = runCommand(std::string(VISUALLOC_NODE_EXE) + " __name:=vl_map_never_comes _map_file:=" + dir +
                                    "/map.yaml _rig_file:=" + dir + "/rig.yaml _wait_for_files_s:=1.0",
                                &out);
  const double waited_s = (ros::WallTime::now() - t0).toSec();
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find(dir + "/map.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot start"), std::string::npos) << out;
  EXPECT_GE(waited_s, 1.0) << "did not wait ~wait_for_files_s";
  EXPECT_LT(waited_s, 30.0) << "waited far beyond ~wait_for_files_s";
}

TEST(NodeProcess, StartsAndLatchesMapAndRigAsYaml) {
  const std::string dir = "/tmp/visualloc_node_options_test";
  visualloc::TagMap map;
  writeMapAndRig(dir, &map);

  const std::string ns = "/vl_start";
  ros::param::set(ns + "/map_file", dir + "/map.yaml");
  ros::param::set(ns + "/rig_file", dir + "/rig.yaml");
  ros::param::set(ns + "/cameras", std::vector<std::string>{"back"});
  std::unique_ptr<Node> node;
  ASSERT_NO_THROW(node = std::make_unique<Node>(ros::NodeHandle(), ros::NodeHandle(ns)));
  ros::NodeHandle nh;
  const auto map_msg = ros::topic::waitForMessage<std_msgs::String>(ns + "/tag_map", nh, ros::Duration(5.0));
  const auto rig_msg = ros::topic::waitForMessage<std_msgs::String>(ns + "/rig", nh, ros::Duration(5.0));
  ASSERT_TRUE(map_msg && rig_msg);
  const visualloc::TagMap map_back = visualloc::parseTagMap(map_msg->data, "~tag_map");
  ASSERT_EQ(map_back.size(), 3u);
  EXPECT_TRUE(map_back.find("tag36h11", 2)->T_map_tag.isApprox(map.find("tag36h11", 2)->T_map_tag, 1e-9));
  const visualloc::Rig rig_back = visualloc::parseRig(rig_msg->data, "~rig");
  ASSERT_EQ(rig_back.cameras.size(), 1u) << "~cameras selects the cameras used";
  EXPECT_EQ(rig_back.cameras[0].name, "back");
  node.reset();
}

}  // namespace
}  // namespace visualloc_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_options_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
