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

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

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
      odom_health_(options_.odom_timeout_s),
      it_(nh),
      private_it_(pnh) {
  waitForFiles({options_.map_file, options_.rig_file}, options_.wait_for_files_s);
  map_ = visualloc::loadTagMap(options_.map_file);
  rig_ = selectCameras(visualloc::loadRig(options_.rig_file), options_.cameras, options_.rig_file);
  if (rig_.cameras.empty()) throw std::runtime_error(options_.rig_file + ": the rig has no cameras");
  if (options_.base_frame.empty()) options_.base_frame = rig_.base_frame;
  if (options_.base_frame != rig_.base_frame) {
    ROS_WARN("visualloc: ~base_frame '%s' differs from the rig's base_frame '%s': the rig's extrinsics are "
             "taken as relative to '%s'", options_.base_frame.c_str(), rig_.base_frame.c_str(),
             options_.base_frame.c_str());
  }
  if (map_.frame_id != options_.map_frame) {
    ROS_WARN("visualloc: the map file's frame_id is '%s', ~map_frame is '%s': publishing in '%s'",
             map_.frame_id.c_str(), options_.map_frame.c_str(), options_.map_frame.c_str());
  }
  have_intrinsics_.assign(rig_.cameras.size(), !options_.use_camera_info);

  odometry_pub_ = pnh_.advertise<nav_msgs::Odometry>("odometry", 10);
  pose_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
  detections_pub_ = pnh_.advertise<visualloc::ImageDetections>("detections", 10);
  tag_map_pub_ = pnh_.advertise<std_msgs::String>("tag_map", 1, /*latch=*/true);
  rig_pub_ = pnh_.advertise<std_msgs::String>("rig", 1, /*latch=*/true);
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    buildLocalizerLocked();  // throws InputError for options the core refuses; latches ~rig
  }
  std_msgs::String map_text;
  map_text.data = visualloc::tagMapToYaml(map_);
  tag_map_pub_.publish(map_text);
  publishStatic();

  updater_.setHardwareID("visualloc");
  updater_.add("odometry", [this](diagnostic_updater::DiagnosticStatusWrapper& s) {
    odom_health_.report(ros::Time::now(), s);
  });
  updater_.add("localizer", [this](diagnostic_updater::DiagnosticStatusWrapper& s) {
    visualloc::LocalizerStatus status;
    std::optional<visualloc::Estimate> e;
    const ros::Time now = ros::Time::now();
    double stale_s = 0.0;
    {
      std::lock_guard<std::mutex> lock(localizer_mutex_);
      if (localizer_) status = localizer_->status();
      e = estimate_;
      stale_s = odometryStaleLocked(now);
    }
    if (e && stale_s > 0.0) e->covariance = coastingCovariance(*e, stale_s);
    reportLocalizer(status, e, visualloc::fusionModeName(options_.localizer.mode), options_.max_position_sigma_m,
                    stale_s, odom_health_.resets(), sightings_.rowsWritten(), sightings_.rowsDropped(),
                    sightings_.active() ? sightings_.path() : "", s);
  });

  for (std::size_t i = 0; i < rig_.cameras.size(); ++i) {
    CameraChannelConfig c;
    c.name = rig_.cameras[i].name;
    c.index = static_cast<int>(i);
    c.frame_id = opticalFrame(c.name);
    c.model = rig_.cameras[i].model;
    c.T_base_camera = rig_.cameras[i].T_base_camera;
    c.detector = options_.localizer.detector;
    c.guided = options_.localizer.guided;
    c.axis_fraction = options_.debug_axis_fraction;
    c.queue_size = options_.image_queue_size;
    c.max_image_rate_hz = options_.max_image_rate_hz;
    c.time_jump_reset_s = options_.time_jump_reset_s;
    c.use_camera_info = options_.use_camera_info;
    cameras_.push_back(std::make_unique<CameraChannel>(
        c, nh_, it_, private_it_, map_, &detections_pub_, &sightings_,
        [this](long g, visualloc::TimeNs t, int ci, const std::vector<visualloc::TagDetection>& d,
               std::string* why) { return fuse(g, t, ci, d, why); },
        [this] {
          std::lock_guard<std::mutex> lock(localizer_mutex_);
          return generation_;
        },
        [this](visualloc::TimeNs stamp_ns) -> std::optional<visualloc::GuidedPrior> {
          std::lock_guard<std::mutex> lock(localizer_mutex_);
          // The filter's pose at the image stamp (ekf); seed / odometry: the estimate, nominal sigma.
          if (localizer_)
            if (auto p = localizer_->predict(stamp_ns)) return p;
          if (!estimate_) return std::nullopt;
          const visualloc::Cov3 c = publishedCovariance(*estimate_);
          return visualloc::GuidedPrior{estimate_->T_map_base, std::sqrt(c(0, 0) + c(1, 1)), std::sqrt(c(2, 2))};
        },
        [this](int ci, const visualloc::CameraIntrinsics& k) { onIntrinsics(ci, k); },
        options_.camera_timeout_s));
    CameraChannel* channel = cameras_.back().get();
    updater_.add("camera " + c.name, [channel](diagnostic_updater::DiagnosticStatusWrapper& s) {
      channel->health().report(ros::Time::now(), s);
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
  for (const visualloc::RigCamera& c : rig_.cameras) names += " " + c.name;
  ROS_INFO("visualloc: %zu tags, cameras:%s, fusion %s, odometry from %s; publishing %s -> %s at %.0f Hz",
           map_.size(), names.c_str(), visualloc::fusionModeName(options_.localizer.mode),
           options_.odom_source.c_str(), options_.map_frame.c_str(), options_.odom_frame.c_str(),
           options_.tf_rate_hz);
}

Node::~Node() {
  for (auto& c : cameras_) c->shutdown();
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    odometry_cv_.notify_all();
  }
  sightings_.stop();
}

void Node::buildLocalizerLocked() {
  for (bool have : have_intrinsics_) {
    if (!have) {
      localizer_.reset();
      return;  // built once every camera's CameraInfo has arrived
    }
  }
  localizer_ = std::make_unique<visualloc::Localizer>(map_, rig_, options_.localizer);
  std_msgs::String rig_text;
  rig_text.data = visualloc::rigToYaml(rig_);
  rig_pub_.publish(rig_text);
}

void Node::publishStatic() {
  if (!options_.publish_camera_tf) return;
  std::vector<geometry_msgs::TransformStamped> all;
  for (const visualloc::RigCamera& c : rig_.cameras) {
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
  std::lock_guard<std::mutex> lock(localizer_mutex_);
  const bool first = !have_intrinsics_[camera_index];
  rig_.cameras[camera_index].model = visualloc::CameraModel(k);
  have_intrinsics_[camera_index] = true;
  if (first) {
    ROS_INFO("visualloc: %s: intrinsics from camera_info (fx %.1f, %dx%d)",
             rig_.cameras[camera_index].name.c_str(), k.fx, k.width_px, k.height_px);
  } else {
    ROS_WARN("visualloc: %s: camera_info changed the intrinsics: localizer rebuilt",
             rig_.cameras[camera_index].name.c_str());
  }
  // The Localizer holds its own copy of the rig: rebuild it, keeping the pose.
  const std::optional<visualloc::Estimate> keep = estimate_;
  buildLocalizerLocked();
  if (localizer_ && keep) {
    localizer_->setPose(keep->stamp_ns, visualloc::toPose2(keep->T_map_base), publishedCovariance(*keep));
  }
}

void Node::onOdometry(const nav_msgs::OdometryConstPtr& msg) {
  if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.odom_frame) {
    ROS_WARN_THROTTLE(10.0, "visualloc: odometry in frame '%s', ~odom_frame is '%s' (used anyway)",
                      msg->header.frame_id.c_str(), options_.odom_frame.c_str());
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
  addOdometry(t->stamp, t->T_parent_child, &twist);
}

void Node::addOdometry(const ros::Time& stamp, const visualloc::Pose3& T_odom_base,
                       const geometry_msgs::Twist* twist) {
  const ros::Time now = ros::Time::now();
  if (stamp.isZero()) {
    ROS_WARN_THROTTLE(5.0, "visualloc: odometry with a zero stamp ignored");
    odom_health_.rejected(now, "zero stamp");
    return;
  }
  const visualloc::TimeNs stamp_ns = toTimeNs(stamp);
  visualloc::TimeNs newest;
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    newest = newest_odom_ns_;
  }
  if (newest != 0 && stamp_ns <= newest) {
    const double back_s = visualloc::nsToSeconds(newest - stamp_ns);
    if (back_s > options_.time_jump_reset_s) {
      odom_health_.timeJump(now, "odometry stamp by " + std::to_string(back_s) + " s");
      reset("odometry stamps jumped back by " + std::to_string(back_s) + " s");
    } else {
      if (stamp_ns < newest) {
        ROS_WARN_THROTTLE(5.0, "visualloc: odometry stamp %.3f s older than the previous one: ignored", back_s);
        odom_health_.rejected(now, "stamp in the past");
      }
      return;  // an equal stamp is a duplicate (tf republished): silently skipped
    }
  }
  std::optional<visualloc::Estimate> e;
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    if (newest_odom_ns_ != 0 && stamp_ns - newest_odom_ns_ > visualloc::secondsToNs(options_.odom_timeout_s)) {
      odom_gap_from_ns_ = newest_odom_ns_;  // the odometry stalled: remember where
      odom_gap_to_ns_ = stamp_ns;
    }
    newest_odom_ns_ = stamp_ns;
    last_odom_arrival_ = now;
    if (localizer_) {
      localizer_->addOdometry(stamp_ns, T_odom_base);
      estimate_ = localizer_->estimate();
      e = estimate_;
    }
  }
  odometry_cv_.notify_all();
  odom_health_.accepted(now, stamp);
  if (e) {
    {
      std::lock_guard<std::mutex> lock(tf_mutex_);
      T_map_odom_ = e->T_map_odom;
    }
    publishOdometry(*e, twist);
  }
}

std::optional<visualloc::ImageReport> Node::fuse(long generation, visualloc::TimeNs stamp_ns, int camera_index,
                                                 const std::vector<visualloc::TagDetection>& detections,
                                                 std::string* why) {
  std::unique_lock<std::mutex> lock(localizer_mutex_);
  // Odometry may lag the image a little: wait for it (bounded), so that the
  // measurement is applied after the motion up to its stamp is known.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.odom_wait_s);
  odometry_cv_.wait_until(lock, deadline, [&] { return newest_odom_ns_ >= stamp_ns || generation != generation_; });
  if (generation != generation_) {
    *why = "dropped: arrived before a reset";
    return std::nullopt;
  }
  if (!localizer_) {
    *why = "waiting for camera_info";
    return std::nullopt;
  }
  // Still far past the newest odometry (it stalled): the motion since is
  // unknown, and the filter would take the robot as standing still there,
  // then add the motion once more when odometry resumes. Not fused.
  if (newest_odom_ns_ == 0 || stamp_ns - newest_odom_ns_ > visualloc::secondsToNs(options_.max_image_ahead_s)) {
    *why = newest_odom_ns_ == 0 ? "not fused: no odometry yet"
                                : "not fused: " + fmt(visualloc::nsToSeconds(stamp_ns - newest_odom_ns_)) +
                                      " s after the newest odometry";
    return std::nullopt;
  }
  // Taken during a stall of the odometry, processed once it resumed: the
  // filter would interpolate the odometry linearly over the gap (wrong in a
  // turn). Not fused either.
  if (stamp_ns > odom_gap_from_ns_ + visualloc::secondsToNs(options_.max_image_ahead_s) &&
      stamp_ns < odom_gap_to_ns_) {
    *why = "not fused: in a " + fmt(visualloc::nsToSeconds(odom_gap_to_ns_ - odom_gap_from_ns_)) +
           " s gap of the odometry";
    return std::nullopt;
  }
  const auto t0 = std::chrono::steady_clock::now();
  visualloc::ImageReport report = localizer_->addDetections(stamp_ns, camera_index, detections);
  report.fuse_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  estimate_ = localizer_->estimate();
  const std::optional<visualloc::Estimate> e = estimate_;
  lock.unlock();
  if (e) {
    {
      std::lock_guard<std::mutex> tf_lock(tf_mutex_);
      T_map_odom_ = e->T_map_odom;
    }
    if (report.applied) publishPose(*e);
  }
  return report;
}

void Node::onInitialPose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg) {
  visualloc::Pose3 T;
  if (!fromRosPose(msg->pose.pose, &T)) {
    ROS_WARN("visualloc: initialpose with a non-finite pose ignored");
    return;
  }
  const std::string& frame = msg->header.frame_id;
  if (frame == options_.odom_frame) {
    std::lock_guard<std::mutex> lock(tf_mutex_);
    if (!T_map_odom_) {
      ROS_WARN("visualloc: initialpose in '%s' ignored: %s -> %s is not known yet", frame.c_str(),
               options_.map_frame.c_str(), frame.c_str());
      return;
    }
    T = *T_map_odom_ * T;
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
  visualloc::Cov3 cov = planarFromRosCovariance(msg->pose.covariance);
  const bool usable = cov.allFinite() && cov(0, 0) > 0.0 && cov(1, 1) > 0.0 && cov(2, 2) > 0.0;
  if (!usable) {  // rviz sends a fixed covariance; a zero one would freeze the filter
    const double sm = options_.localizer.ekf.init_sigma_m, sr = options_.localizer.ekf.init_sigma_rad;
    cov = visualloc::Cov3::Zero();
    cov.diagonal() << sm * sm, sm * sm, sr * sr;
  }
  const visualloc::Pose2 p = visualloc::toPose2(T);
  std::lock_guard<std::mutex> lock(localizer_mutex_);
  if (!localizer_) {
    ROS_WARN("visualloc: initialpose ignored: the localizer waits for camera_info");
    return;
  }
  visualloc::TimeNs stamp_ns = toTimeNs(msg->header.stamp);
  if (stamp_ns == 0 || (newest_odom_ns_ != 0 && stamp_ns > newest_odom_ns_)) stamp_ns = newest_odom_ns_;
  localizer_->setPose(stamp_ns, p, cov);
  estimate_ = localizer_->estimate();
  if (estimate_) {
    std::lock_guard<std::mutex> tf_lock(tf_mutex_);
    T_map_odom_ = estimate_->T_map_odom;
  }
  ROS_INFO("visualloc: pose set by initialpose: x %.3f y %.3f yaw %.3f rad (sigma %.2f m)", p.x, p.y, p.yaw,
           std::sqrt(cov(0, 0)));
}

bool Node::onLogSightings(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
  if (req.data) {
    try {
      const std::string path = sightings_.start(absolutePath(options_.sightings_file));
      res.success = true;
      res.message = path;
      ROS_INFO("visualloc: logging sightings to %s", path.c_str());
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
  std::optional<visualloc::Estimate> e;
  double stale_s = 0.0;
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    e = estimate_;
    stale_s = odometryStaleLocked(now);
  }
  if (e && stale_s > 0.0) {
    // No odometry: map -> odom is withheld (consumers cannot look up
    // map -> base_link as if all were well) and the last estimate goes out
    // stamped now with the uncertainty of a robot that may have moved since.
    ROS_WARN_THROTTLE(5.0, "visualloc: no odometry for %.1f s: map -> odom withheld until it resumes", stale_s);
    publishCoasting(*e, now, coastingCovariance(*e, stale_s));
    return;
  }
  if (!options_.publish_tf) return;
  std::optional<visualloc::Pose3> T;
  {
    std::lock_guard<std::mutex> lock(tf_mutex_);
    T = T_map_odom_;
  }
  if (!T) return;
  geometry_msgs::TransformStamped t;
  // Stamped in the future (as amcl): consumers can look up map -> base_link
  // at the newest odometry stamp before the next republication arrives.
  t.header.stamp = now + ros::Duration(options_.transform_tolerance_s);
  // Under sim time the timer can fire twice on one /clock value: tf2 would
  // reject the second (TF_REPEATED_DATA warnings in every listener).
  if (now == last_map_odom_now_) return;
  last_map_odom_now_ = now;
  t.header.frame_id = options_.map_frame;
  t.child_frame_id = options_.odom_frame;
  t.transform = toRosTransform(*T);
  tf_broadcaster_.sendTransform(t);
}

void Node::publishOdometry(const visualloc::Estimate& e, const geometry_msgs::Twist* twist) {
  if (odometry_pub_.getNumSubscribers() == 0) return;
  nav_msgs::Odometry msg;
  msg.header.stamp = toRosTime(e.stamp_ns);
  msg.header.frame_id = options_.map_frame;
  msg.child_frame_id = options_.base_frame;
  msg.pose.pose = toRosPose(e.T_map_base);
  msg.pose.covariance = toRosCovariance(publishedCovariance(e));
  if (twist) msg.twist.twist = *twist;  // in base_frame, as the odometry gave it
  odometry_pub_.publish(msg);
}

visualloc::Cov3 Node::publishedCovariance(const visualloc::Estimate& e) const {
  const visualloc::Cov3& c = e.covariance;
  if (c.allFinite() && c(0, 0) > 0.0 && c(1, 1) > 0.0 && c(2, 2) > 0.0) return c;
  // seed / odometry fusion: no covariance estimated; a nominal one instead of zeros.
  visualloc::Cov3 nominal = visualloc::Cov3::Zero();
  const double sm = options_.nominal_sigma_m, sr = options_.nominal_sigma_rad;
  nominal.diagonal() << sm * sm, sm * sm, sr * sr;
  return nominal;
}

void Node::publishPose(const visualloc::Estimate& e) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = toRosTime(e.stamp_ns);
  msg.header.frame_id = options_.map_frame;
  msg.pose.pose = toRosPose(e.T_map_base);
  msg.pose.covariance = toRosCovariance(publishedCovariance(e));
  pose_pub_.publish(msg);
}

void Node::watchClock(const ros::WallTimerEvent&) {
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // sim time, no /clock yet
  if (!last_now_.isZero() && now < last_now_) {
    const double back_s = (last_now_ - now).toSec();
    if (back_s > options_.time_jump_reset_s) {
      odom_health_.timeJump(now, "ROS time by " + std::to_string(back_s) + " s");
      reset("ROS time jumped back by " + std::to_string(back_s) + " s (bag loop? simulator restart?)");
    }
  }
  last_now_ = now;
}

void Node::reset(const std::string& why) {
  ROS_WARN("visualloc: %s: resetting the localizer (lost until it sees tags again)", why.c_str());
  {
    std::lock_guard<std::mutex> lock(localizer_mutex_);
    ++generation_;
    newest_odom_ns_ = 0;
    odom_gap_from_ns_ = odom_gap_to_ns_ = 0;
    last_odom_arrival_ = ros::Time();
    estimate_.reset();
    last_tf_odom_.reset();
    last_tf_odom_stamp_ = ros::Time();
    buildLocalizerLocked();
  }
  odometry_cv_.notify_all();
  {
    std::lock_guard<std::mutex> lock(tf_mutex_);
    T_map_odom_.reset();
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
