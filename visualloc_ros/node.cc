#include "node.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include <geometry_msgs/TransformStamped.h>
#include <std_msgs/String.h>

#include "msg_conversion.h"
#include "time_conversion.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc_ros {
namespace {

std::string opticalFrame(const std::string& camera) { return camera + "_optical_frame"; }

// The rig restricted to `names` (all cameras when empty), in that order.
visualloc::Rig selectCameras(const visualloc::Rig& rig, const std::vector<std::string>& names,
                             const std::string& rig_file) {
  if (names.empty()) return rig;
  visualloc::Rig out;
  out.base_frame = rig.base_frame;
  for (const std::string& n : names) {
    const visualloc::RigCamera* c = rig.find(n);
    if (!c) {
      std::string known;
      for (const visualloc::RigCamera& k : rig.cameras) known += " " + k.name;
      throw std::runtime_error("~cameras: '" + n + "' is not a camera of " + rig_file + " (it has:" + known + ")");
    }
    if (out.find(n)) throw std::runtime_error("~cameras: '" + n + "' is listed twice");
    out.cameras.push_back(*c);
  }
  return out;
}

// A relative path is relative to the node's working directory (ROS_HOME
// under roslaunch); made absolute so that the service can say where it is.
std::string absolutePath(const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  char buf[4096];
  if (!getcwd(buf, sizeof(buf))) return path;
  return std::string(buf) + "/" + path;
}

// Waits (wall time) until every file exists; the loaders then report what is
// missing or wrong. A simulator writing the files at start-up (demo.launch)
// renames its folder into place when complete.
void waitForFiles(const std::vector<std::string>& paths, double timeout_s) {
  if (timeout_s <= 0.0) return;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  bool told = false;
  for (;;) {
    bool all = true;
    for (const std::string& p : paths) all = all && visualloc::fileExists(p);
    if (all || ros::WallTime::now() > deadline || !ros::ok()) return;
    if (!told) {
      ROS_INFO("visualloc: waiting up to %.0f s for %s and %s", timeout_s, paths[0].c_str(), paths[1].c_str());
      told = true;
    }
    ros::WallDuration(0.2).sleep();
  }
}

}  // namespace

Node::Node(ros::NodeHandle nh, ros::NodeHandle pnh)
    : options_(loadNodeOptions(pnh)),
      nh_(nh),
      pnh_(pnh),
      sightings_(),
      odom_health_(options_.localizer.online.odom_timeout_s),
      it_(nh),
      private_it_(pnh) {
  waitForFiles({options_.map_file, options_.rig_file}, options_.wait_for_files_s);
  visualloc::TagMap map = visualloc::loadTagMap(options_.map_file);
  visualloc::Rig rig = selectCameras(visualloc::loadRig(options_.rig_file), options_.cameras, options_.rig_file);
  if (rig.cameras.empty()) throw std::runtime_error(options_.rig_file + ": the rig has no cameras");
  if (options_.base_frame.empty()) options_.base_frame = rig.base_frame;
  if (options_.base_frame != rig.base_frame) {
    ROS_WARN("visualloc: ~base_frame '%s' differs from the rig's base_frame '%s': the rig's extrinsics are "
             "taken as relative to '%s'", options_.base_frame.c_str(), rig.base_frame.c_str(),
             options_.base_frame.c_str());
  }
  if (map.frame_id != options_.map_frame) {
    ROS_WARN("visualloc: the map file's frame_id is '%s', ~map_frame is '%s': publishing in '%s'",
             map.frame_id.c_str(), options_.map_frame.c_str(), options_.map_frame.c_str());
  }
  have_intrinsics_.assign(rig.cameras.size(), !options_.use_camera_info);
  core_ = std::make_unique<visualloc::OnlineLocalizer>(std::move(map), std::move(rig), options_.localizer);

  odometry_pub_ = pnh_.advertise<nav_msgs::Odometry>("odometry", 10);
  pose_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  detections_pub_ = pnh_.advertise<visualloc::ImageDetections>("detections", 10);
  tag_map_pub_ = pnh_.advertise<std_msgs::String>("tag_map", 1, /*latch=*/true);
  rig_pub_ = pnh_.advertise<std_msgs::String>("rig", 1, /*latch=*/true);
  std_msgs::String map_text;
  map_text.data = visualloc::tagMapToYaml(core_->map());
  tag_map_pub_.publish(map_text);
  publishRig();
  publishStatic();

  updater_.setHardwareID("visualloc");
  updater_.add("odometry", [this](diagnostic_updater::DiagnosticStatusWrapper& s) {
    odom_health_.report(ros::Time::now(), s);
  });
  updater_.add("localizer", [this](diagnostic_updater::DiagnosticStatusWrapper& s) {
    const ros::Time now = ros::Time::now();
    const visualloc::OnlineStatus status = core_->status(toTimeNs(now));
    reportLocalizer(status, core_->estimate(toTimeNs(now)), visualloc::fusionModeName(options_.localizer.mode),
                    options_.max_position_sigma_m, sightings_.rowsWritten(), sightings_.rowsDropped(),
                    sightings_.active() ? sightings_.path() : "", s);
  });

  const visualloc::Rig& used = core_->rig();
  for (std::size_t i = 0; i < used.cameras.size(); ++i) {
    CameraInputConfig c;
    c.name = used.cameras[i].name;
    c.index = static_cast<int>(i);
    c.frame_id = opticalFrame(c.name);
    c.axis_fraction = options_.debug_axis_fraction;
    c.queue_size = options_.image_queue_size;
    c.use_camera_info = options_.use_camera_info;
    c.camera_timeout_s = options_.camera_timeout_s;
    c.odom_wait_s = options_.odom_wait_s;
    cameras_.push_back(std::make_unique<CameraInput>(
        c, nh_, it_, private_it_, core_.get(), &detections_pub_, &sightings_,
        [this](const visualloc::ImageReport&) {
          const ros::Time now = ros::Time::now();
          if (const auto e = estimateNow(now)) publishPose(*e, toRosTime(e->estimate.stamp_ns));
        },
        [this](int ci, const visualloc::CameraIntrinsics& k) { onIntrinsics(ci, k); }));
    CameraInput* input = cameras_.back().get();
    updater_.add("camera " + c.name, [input](diagnostic_updater::DiagnosticStatusWrapper& s) {
      input->health().report(ros::Time::now(), s);
    });
  }

  if (options_.odom_source == "topic") {
    odom_sub_ = nh_.subscribe("odom", static_cast<uint32_t>(options_.odom_queue_size), &Node::onOdometry, this,
                              ros::TransportHints().tcpNoDelay());
  } else {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
    tf_bridge_ = std::make_unique<TfBridge>(tf_buffer_.get());
    odom_poll_timer_ = nh_.createTimer(ros::Duration(1.0 / options_.odom_tf_poll_hz), &Node::pollOdometryTf, this);
  }
  initial_pose_sub_ = nh_.subscribe("initialpose", 2, &Node::onInitialPose, this);
  log_service_ = pnh_.advertiseService("log_sightings", &Node::onLogSightings, this);

  tf_timer_ = nh_.createTimer(ros::Duration(1.0 / options_.tf_rate_hz), &Node::publishMapToOdom, this);
  diagnostics_timer_ = nh_.createTimer(ros::Duration(0.25), [this](const ros::TimerEvent&) { updater_.update(); });
  flush_timer_ = nh_.createTimer(ros::Duration(options_.sightings_flush_s),
                                 [this](const ros::TimerEvent&) { sightings_.flush(); });
  clock_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &Node::watchClock, this);

  if (options_.log_sightings) {
    std_srvs::SetBool::Request req;
    std_srvs::SetBool::Response res;
    req.data = true;
    onLogSightings(req, res);
    if (!res.success) throw std::runtime_error("~log_sightings: " + res.message);
  }
  std::string names;
  for (const visualloc::RigCamera& c : used.cameras) names += " " + c.name;
  ROS_INFO("visualloc: %zu tags, cameras:%s, fusion %s, detection %s, odometry from %s; publishing %s -> %s at %.0f Hz",
           core_->map().size(), names.c_str(), visualloc::fusionModeName(options_.localizer.mode),
           visualloc::detectionModeName(options_.localizer.detection), options_.odom_source.c_str(),
           options_.map_frame.c_str(), options_.odom_frame.c_str(), options_.tf_rate_hz);
}

Node::~Node() {
  for (auto& c : cameras_) c->shutdown();
  sightings_.stop();
}

void Node::publishRig() {
  if (core_->status(0).waiting_for_intrinsics) return;  // once every camera's CameraInfo has arrived
  std_msgs::String rig_text;
  rig_text.data = visualloc::rigToYaml(core_->rig());
  rig_pub_.publish(rig_text);
}

void Node::publishStatic() {
  if (!options_.publish_camera_tf) return;
  std::vector<geometry_msgs::TransformStamped> all;
  const visualloc::Rig rig = core_->rig();
  for (const visualloc::RigCamera& c : rig.cameras) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time::now();
    t.header.frame_id = options_.base_frame;
    t.child_frame_id = opticalFrame(c.name);
    t.transform = toRosTransform(c.T_base_camera);
    all.push_back(t);
  }
  static_broadcaster_.sendTransform(all);
}

void Node::onIntrinsics(int camera_index, const visualloc::CameraIntrinsics& k) {
  const std::string name = core_->rig().cameras[camera_index].name;  // a copy: rig() returns a copy
  if (!have_intrinsics_[camera_index]) {
    ROS_INFO("visualloc: %s: intrinsics from camera_info (fx %.1f, %dx%d)", name.c_str(), k.fx, k.width_px,
             k.height_px);
  } else {
    ROS_WARN("visualloc: %s: camera_info changed the intrinsics: localizer rebuilt", name.c_str());
  }
  have_intrinsics_[camera_index] = true;
  publishRig();
}

void Node::onOdometry(const nav_msgs::OdometryConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.odom_frame) {
    ROS_WARN_THROTTLE(10.0, "visualloc: odometry in frame '%s' ignored: ~odom_frame is '%s'",
                      msg->header.frame_id.c_str(), options_.odom_frame.c_str());
    odom_health_.rejected(ros::Time::now(), "frame '" + msg->header.frame_id + "' is not ~odom_frame");
    return;
  }
  visualloc::Pose3 T_odom_base;
  if (!fromRosPose(msg->pose.pose, &T_odom_base)) {
    ROS_WARN_THROTTLE(2.0, "visualloc: odometry with a non-finite pose or zero quaternion ignored");
    odom_health_.rejected(ros::Time::now(), "non-finite pose");
    return;
  }
  addOdometry(msg->header.stamp, T_odom_base, &msg->twist.twist);
}

void Node::pollOdometryTf(const ros::TimerEvent&) {
  std::string error;
  const std::optional<StampedTransform> t =
      tf_bridge_->lookup(options_.odom_frame, options_.base_frame, ros::Time(0), &error);
  if (!t) {
    ROS_WARN_THROTTLE(5.0, "visualloc: no odometry from tf %s -> %s: %s", options_.odom_frame.c_str(),
                      options_.base_frame.c_str(), error.c_str());
    return;
  }
  std::unique_lock<std::mutex> lock(tf_mutex_);
  if (t->stamp == last_tf_odom_stamp_) return;  // nothing new
  geometry_msgs::Twist twist;
  if (last_tf_odom_ && t->stamp > last_tf_odom_stamp_) {  // finite difference, in base_link
    const double dt = (t->stamp - last_tf_odom_stamp_).toSec();
    const visualloc::Pose2 d = visualloc::between(visualloc::toPose2(*last_tf_odom_), visualloc::toPose2(t->T_parent_child));
    twist.linear.x = d.x / dt;
    twist.linear.y = d.y / dt;
    twist.angular.z = d.yaw / dt;
  }
  last_tf_odom_ = t->T_parent_child;
  last_tf_odom_stamp_ = t->stamp;
  lock.unlock();
  addOdometry(t->stamp, t->T_parent_child, &twist);
}

void Node::addOdometry(const ros::Time& stamp, const visualloc::Pose3& T_odom_base,
                       const geometry_msgs::Twist* twist) {
  const ros::Time now = ros::Time::now();
  const visualloc::OdometryOutcome outcome = core_->addOdometry(toTimeNs(stamp), T_odom_base, toTimeNs(now));
  switch (outcome) {
    case visualloc::OdometryOutcome::kDuplicate: return;  // tf republished: silently skipped
    case visualloc::OdometryOutcome::kInPast:
    case visualloc::OdometryOutcome::kNonFinite:
    case visualloc::OdometryOutcome::kZeroStamp:
      ROS_WARN_THROTTLE(5.0, "visualloc: odometry ignored: %s", visualloc::odometryOutcomeName(outcome));
      odom_health_.rejected(now, visualloc::odometryOutcomeName(outcome));
      return;
    case visualloc::OdometryOutcome::kReset:
      odom_health_.timeJump(now, "odometry stamps");
      afterReset(core_->status(toTimeNs(now)).last_reset);
      break;
    case visualloc::OdometryOutcome::kAccepted:
    case visualloc::OdometryOutcome::kNoLocalizer: break;
  }
  odom_health_.accepted(now, stamp);
  sightings_.addOdometry(toTimeNs(stamp), T_odom_base);
  if (const auto e = estimateNow(now)) publishOdometry(*e, toRosTime(e->estimate.stamp_ns), twist);
}

std::optional<visualloc::OnlineEstimate> Node::estimateNow(const ros::Time& now) {
  const auto e = core_->estimate(toTimeNs(now));
  if (!e) {
    const std::string fault = core_->status(toTimeNs(now)).fault;
    std::lock_guard<std::mutex> lock(tf_mutex_);
    if (!fault.empty() && fault != last_fault_) ROS_ERROR("visualloc: estimate withheld: %s", fault.c_str());
    last_fault_ = fault;
  }
  return e;
}

void Node::onInitialPose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg) {
  visualloc::Pose3 T;
  if (!fromRosPose(msg->pose.pose, &T)) {
    ROS_WARN("visualloc: initialpose with a non-finite pose ignored");
    return;
  }
  const std::string& frame = msg->header.frame_id;
  if (frame == options_.odom_frame) {
    const auto e = core_->estimate(toTimeNs(ros::Time::now()));
    if (!e || e->stale) {
      ROS_WARN("visualloc: initialpose in '%s' ignored: %s -> %s is not known now", frame.c_str(),
               options_.map_frame.c_str(), frame.c_str());
      return;
    }
    T = e->estimate.T_map_odom * T;
  } else if (!frame.empty() && frame != options_.map_frame) {
    std::optional<StampedTransform> t;
    std::string error = "odom_source is not tf, the node does not listen to tf";
    if (tf_bridge_) t = tf_bridge_->lookup(options_.map_frame, frame, ros::Time(0), &error);
    if (!t) {
      ROS_WARN("visualloc: initialpose in '%s' ignored (give it in '%s'): %s", frame.c_str(),
               options_.map_frame.c_str(), error.c_str());
      return;
    }
    T = t->T_parent_child * T;
  }
  if (core_->status(0).waiting_for_intrinsics) {
    ROS_WARN("visualloc: initialpose ignored: the localizer waits for camera_info");
    return;
  }
  const visualloc::Cov3 cov = planarFromRosCovariance(msg->pose.covariance);
  const visualloc::Pose2 p = visualloc::toPose2(T);
  core_->setPose(toTimeNs(msg->header.stamp), p, cov);  // the core's rules: stamp, a missing covariance
  ROS_INFO("visualloc: pose set by initialpose: x %.3f y %.3f yaw %.3f rad", p.x, p.y, p.yaw);
}

bool Node::onLogSightings(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
  if (req.data) {
    try {
      const std::string path = sightings_.start(absolutePath(options_.sightings_file));
      res.success = true;
      res.message = path;
      ROS_INFO("visualloc: logging sightings to %s, odometry to %s", path.c_str(), sightings_.odometryPath().c_str());
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      ROS_ERROR("visualloc: cannot log sightings: %s", e.what());
    }
  } else {
    const bool was = sightings_.active();
    const std::string path = sightings_.path();
    sightings_.stop();
    res.success = true;
    res.message = was ? "wrote " + std::to_string(sightings_.rowsWritten()) + " sightings to " + path
                      : "was not logging";
    ROS_INFO("visualloc: %s", res.message.c_str());
  }
  return true;
}

void Node::publishMapToOdom(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;
  const auto e = estimateNow(now);
  if (!e) return;
  if (e->stale) {
    // No odometry: map -> odom is withheld (consumers cannot look up
    // map -> base_link as if all were well) and the core's coasting estimate
    // goes out stamped now.
    ROS_WARN_THROTTLE(5.0, "visualloc: no odometry for %.1f s: map -> odom withheld until it resumes", e->stale_s);
    publishOdometry(*e, now, nullptr);
    publishPose(*e, now);
    return;
  }
  if (!options_.publish_tf) return;
  {
    // Under sim time the timer can fire twice on one /clock value: tf2 would
    // reject the second (TF_REPEATED_DATA warnings in every listener).
    std::lock_guard<std::mutex> lock(tf_mutex_);
    if (now == last_map_odom_now_) return;
    last_map_odom_now_ = now;
  }
  geometry_msgs::TransformStamped t;
  // Stamped in the future (as amcl): consumers can look up map -> base_link
  // at the newest odometry stamp before the next republication arrives.
  t.header.stamp = now + ros::Duration(options_.transform_tolerance_s);
  t.header.frame_id = options_.map_frame;
  t.child_frame_id = options_.odom_frame;
  t.transform = toRosTransform(e->estimate.T_map_odom);
  tf_broadcaster_.sendTransform(t);
}

void Node::publishOdometry(const visualloc::OnlineEstimate& e, const ros::Time& stamp,
                           const geometry_msgs::Twist* twist) {
  if (odometry_pub_.getNumSubscribers() == 0) return;
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = options_.map_frame;
  msg.child_frame_id = options_.base_frame;
  msg.pose.pose = toRosPose(e.estimate.T_map_base);
  msg.pose.covariance = toRosCovariance(e.estimate.covariance);
  if (twist) msg.twist.twist = *twist;  // in base_frame, as the odometry gave it
  if (e.stale) msg.twist.covariance = toRosCovariance(e.stale_velocity_covariance, 0.0);  // unknown: zero, this variance
  odometry_pub_.publish(msg);
}

void Node::publishPose(const visualloc::OnlineEstimate& e, const ros::Time& stamp) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = options_.map_frame;
  msg.pose.pose = toRosPose(e.estimate.T_map_base);
  msg.pose.covariance = toRosCovariance(e.estimate.covariance);
  pose_pub_.publish(msg);
}

void Node::watchClock(const ros::WallTimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // sim time, no /clock yet
  if (core_->observeClock(toTimeNs(now))) {
    odom_health_.timeJump(now, "ROS time");
    afterReset(core_->status(toTimeNs(now)).last_reset + " (bag loop? simulator restart?)");
  }
}

void Node::afterReset(const std::string& why) {
  ROS_WARN("visualloc: %s: the localizer was reset (lost until it sees tags again)", why.c_str());
  {
    std::lock_guard<std::mutex> lock(tf_mutex_);
    last_tf_odom_.reset();
    last_tf_odom_stamp_ = ros::Time();
    last_map_odom_now_ = ros::Time();
  }
  if (tf_buffer_) tf_buffer_->clear();
  // diagnostic_updater schedules by ROS time and would stay silent until the
  // clock caught up again: reschedule it from the new time, publishing now.
  updater_.force_update();
  if (sightings_.active()) {  // stamps restart: a new file keeps each one sorted
    sightings_.stop();
    try {
      ROS_INFO("visualloc: sightings continue in %s", sightings_.start(absolutePath(options_.sightings_file)).c_str());
    } catch (const std::exception& e) {
      ROS_ERROR("visualloc: cannot continue logging sightings: %s", e.what());
    }
  }
}

}  // namespace visualloc_ros
