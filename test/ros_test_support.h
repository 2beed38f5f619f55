// Recorders shared by the node's rostests: ground truth (for interpolation at
// an estimate's stamp), the tf tree as published, and diagnostics. Each
// subscribes on construction; callbacks run on the test's AsyncSpinner.
// And the start of playback once the test is listening (startPlayback).
#pragma once

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fstream>
#include <sstream>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <ros/service.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <xmlrpcpp/XmlRpc.h>

namespace visualloc_test {

struct Planar {
  double x = 0, y = 0, yaw = 0;
};

inline double yawOfQuaternion(double qx, double qy, double qz, double qw) {
  return std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
}

inline double wrap(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

// Ground truth T_map_base from the sim node's `ground_truth` topic. When the
// sim loops, stamps go back and repeat with the same poses: they overwrite
// (restarts() counts the loops).
class GroundTruth {
 public:
  explicit GroundTruth(ros::NodeHandle& nh) : sub_(nh.subscribe("ground_truth", 1000, &GroundTruth::onPose, this)) {}

  // Truth at `stamp`, linearly interpolated (yaw along the short way); nullopt
  // outside the recorded span or across a gap of more than 0.2 s.
  std::optional<Planar> at(const ros::Time& stamp) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto hi = poses_.lower_bound(stamp);
    if (hi == poses_.end()) return std::nullopt;
    if (hi->first == stamp) return hi->second;
    if (hi == poses_.begin()) return std::nullopt;
    const auto lo = std::prev(hi);
    const double span = (hi->first - lo->first).toSec();
    if (span > 0.2) return std::nullopt;
    const double s = (stamp - lo->first).toSec() / span;
    Planar p;
    p.x = lo->second.x + s * (hi->second.x - lo->second.x);
    p.y = lo->second.y + s * (hi->second.y - lo->second.y);
    p.yaw = wrap(lo->second.yaw + s * wrap(hi->second.yaw - lo->second.yaw));
    return p;
  }
  // Robot time covered [s] by the samples so far.
  double span_s() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_.empty() ? 0.0 : (poses_.rbegin()->first - poses_.begin()->first).toSec();
  }
  int restarts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return restarts_;
  }
  // Stamp of the oldest sample (zero before the first).
  ros::Time firstStamp() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_.empty() ? ros::Time() : poses_.begin()->first;
  }
  // Stamp of the newest sample (zero before the first).
  ros::Time lastStamp() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return poses_.empty() ? ros::Time() : poses_.rbegin()->first;
  }
  const ros::Subscriber& subscriber() const { return sub_; }

 private:
  void onPose(const geometry_msgs::PoseStamped& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!last_.isZero() && m.header.stamp < last_) ++restarts_;
    last_ = m.header.stamp;
    const auto& q = m.pose.orientation;
    poses_[m.header.stamp] = Planar{m.pose.position.x, m.pose.position.y, yawOfQuaternion(q.x, q.y, q.z, q.w)};
  }
  mutable std::mutex mutex_;
  std::map<ros::Time, Planar> poses_;
  ros::Time last_;
  int restarts_ = 0;
  ros::Subscriber sub_;
};

// Every parent each child frame was published with (on /tf), and the arrival
// times of one transform of interest.
class TfRecorder {
 public:
  TfRecorder(ros::NodeHandle& nh, std::string parent, std::string child)
      : parent_(std::move(parent)), child_(std::move(child)),
        sub_(nh.subscribe("/tf", 1000, &TfRecorder::onTf, this)),
        static_sub_(nh.subscribe("/tf_static", 10, &TfRecorder::onTf, this)) {}

  std::set<std::string> parentsOf(const std::string& child) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = parents_.find(child);
    return it == parents_.end() ? std::set<std::string>{} : it->second;
  }
  // ROS (sim) and wall arrival times of parent -> child.
  std::vector<ros::Time> arrivals() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrivals_;
  }
  std::vector<ros::WallTime> wallArrivals() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return wall_arrivals_;
  }
  const ros::Subscriber& subscriber() const { return sub_; }  // /tf (/tf_static may have no publisher)
  // Stamp minus arrival time of the newest parent -> child [s].
  double lastFutureOffset_s() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_offset_s_;
  }

 private:
  void onTf(const tf2_msgs::TFMessage& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& t : m.transforms) {
      parents_[t.child_frame_id].insert(t.header.frame_id);
      if (t.header.frame_id == parent_ && t.child_frame_id == child_) {
        const ros::Time now = ros::Time::now();
        arrivals_.push_back(now);
        wall_arrivals_.push_back(ros::WallTime::now());
        last_offset_s_ = (t.header.stamp - now).toSec();
      }
    }
  }
  const std::string parent_, child_;
  mutable std::mutex mutex_;
  std::map<std::string, std::set<std::string>> parents_;
  std::vector<ros::Time> arrivals_;
  std::vector<ros::WallTime> wall_arrivals_;
  double last_offset_s_ = 0.0;
  ros::Subscriber sub_, static_sub_;
};

// Every diagnostic status seen, by name ("visualloc: camera left", ...).
class DiagnosticsRecorder {
 public:
  struct Entry {
    ros::Time time;
    int level = 0;
    std::string message;
    std::map<std::string, std::string> values;
  };
  explicit DiagnosticsRecorder(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/diagnostics", 100, &DiagnosticsRecorder::onDiagnostics, this)) {}

  std::vector<Entry> of(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(name);
    return it == entries_.end() ? std::vector<Entry>{} : it->second;
  }
  // True if some status `name` had at least `level` and a message containing `text`.
  bool saw(const std::string& name, int level, const std::string& text) const {
    for (const Entry& e : of(name)) {
      if (e.level >= level && e.message.find(text) != std::string::npos) return true;
    }
    return false;
  }
  const ros::Subscriber& subscriber() const { return sub_; }
  std::vector<std::string> names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const auto& kv : entries_) out.push_back(kv.first);
    return out;
  }

 private:
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray& a) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : a.status) {
      Entry e;
      e.time = ros::Time::now();
      e.level = s.level;
      e.message = s.message;
      for (const auto& kv : s.values) e.values[kv.key] = kv.value;
      entries_[s.name].push_back(e);
    }
  }
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<Entry>> entries_;
  ros::Subscriber sub_;
};

// Starts the sim node's playback (its ~wait_for_start): waits until each of
// `subscribers` has a publisher connected (the localizer comes up only once the
// sim node has simulated its dataset: slow on a loaded machine, hence the
// generous wall-time safety net), then calls visualloc_sim/start. Whatever the
// load, the test then sees the run from its first message; its deadlines are
// in robot time (GroundTruth::span_s, the sim's /clock).
inline ::testing::AssertionResult startPlayback(const std::vector<const ros::Subscriber*>& subscribers,
                                                double wall_timeout_s = 600.0) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_timeout_s);
  for (const ros::Subscriber* s : subscribers) {
    while (ros::ok() && s->getNumPublishers() == 0 && ros::WallTime::now() < deadline) ros::WallDuration(0.05).sleep();
    if (s->getNumPublishers() == 0) {
      return ::testing::AssertionFailure() << "no publisher on " << s->getTopic() << " within " << wall_timeout_s
                                           << " s of wall time";
    }
  }
  // Advertised as soon as the sim node has its dataset, before the localizer
  // (whose publishers are connected now) could load it: 60 s (wall time in
  // roscpp) is ample; a sim node without ~wait_for_start fails here.
  const double left_s = std::min(60.0, std::max(1.0, (deadline - ros::WallTime::now()).toSec()));
  if (!ros::service::waitForService("visualloc_sim/start", ros::Duration(left_s))) {
    return ::testing::AssertionFailure() << "no service visualloc_sim/start (the sim node's ~wait_for_start)";
  }
  std_srvs::Trigger start;
  if (!ros::service::call("visualloc_sim/start", start) || !start.response.success) {
    return ::testing::AssertionFailure() << "visualloc_sim/start failed: " << start.response.message;
  }
  return ::testing::AssertionSuccess();
}

// Waits, up to a wall-time safety net, until `done()`; true if it came true.
template <class Done>
bool waitFor(Done done, double wall_timeout_s, double poll_s = 0.2) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_timeout_s);
  while (ros::ok() && !done() && ros::WallTime::now() < deadline) ros::WallDuration(poll_s).sleep();
  return done();
}

// The process id of a running node (its XML-RPC getPid), or -1.
inline int nodePid(const std::string& node_name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node_name;
  if (!ros::master::execute("lookupNode", args, result, payload, false)) return -1;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue params, reply;
  params[0] = ros::this_node::getName();
  if (!client.execute("getPid", params, reply) || reply.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      reply.size() < 3 || reply[2].getType() != XmlRpc::XmlRpcValue::TypeInt) {
    return -1;
  }
  return static_cast<int>(reply[2]);
}

// Resident memory of a process [kB] (VmRSS of /proc/<pid>/status), or -1.
inline long residentKb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

}  // namespace visualloc_test
