#include "sim_node.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "msg_conversion.h"
#include "strict_params.h"
#include "time_conversion.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/sim/scenario.h"
#include "visualloc/sim/simulator.h"

namespace visualloc_ros {
namespace fs = std::filesystem;
namespace {

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

SimOptions loadSimOptions(const ros::NodeHandle& pnh) {
  SimOptions o;
  StrictParams p(pnh);
  p.get("dataset_dir", &o.dataset_dir);
  p.get("scenario", &o.scenario);
  p.get("seed", &o.seed);
  p.get("visualloc_cli", &o.visualloc_cli);
  p.get("output_dir", &o.output_dir);
  p.get("keep_dataset", &o.keep_dataset);
  p.get("render_first", &o.render_first);
  p.get("cameras", &o.cameras);
  p.get("rate", &o.rate);
  p.check(o.rate > 0.0 && o.rate <= 100.0, "rate", "must be in (0, 100]");
  p.get("duration_s", &o.duration_s);
  p.nonNegative("duration_s", o.duration_s);
  p.get("loop", &o.loop);
  p.get("loop_continue", &o.loop_continue);
  p.get("start_delay_s", &o.start_delay_s);
  p.nonNegative("start_delay_s", o.start_delay_s);
  p.get("wait_for_start", &o.wait_for_start);
  p.get("wait_for_subscribers", &o.wait_for_subscribers);
  p.get("clock_rate_hz", &o.clock_rate_hz);
  p.positive("clock_rate_hz", o.clock_rate_hz);
  p.get("exit_when_done", &o.exit_when_done);
  p.get("map_frame", &o.map_frame);
  p.get("odom_frame", &o.odom_frame);
  p.get("base_frame", &o.base_frame);
  p.get("truth_frame", &o.truth_frame);
  p.get("publish_odom_tf", &o.publish_odom_tf);
  p.get("image_encoding", &o.image_encoding);
  p.check(o.image_encoding == "mono8" || o.image_encoding == "bgr8" || o.image_encoding == "rgb8" ||
              o.image_encoding == "mono16",
          "image_encoding", "must be mono8, bgr8, rgb8 or mono16, got '" + o.image_encoding + "'");
  p.get("odom_sigma_m", &o.odom_sigma_m);
  p.positive("odom_sigma_m", o.odom_sigma_m);
  p.get("odom_sigma_rad", &o.odom_sigma_rad);
  p.positive("odom_sigma_rad", o.odom_sigma_rad);
  p.check(o.dataset_dir.empty() || pnh.hasParam("scenario") == false, "scenario",
          "give either ~dataset_dir or ~scenario, not both");
  p.finish();
  return o;
}

// The `visualloc` tool: ~visualloc_cli, else next to this executable (devel
// space: both in lib/visualloc), else <prefix>/bin (install space), else PATH.
std::string findCli(const std::string& configured) {
  if (!configured.empty()) return configured;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p : {self.parent_path() / "visualloc", self.parent_path() / "../../bin/visualloc"}) {
      if (fs::exists(p, ec)) return fs::weakly_canonical(p, ec).string();
    }
  }
  return "visualloc";  // execvp searches PATH
}

// Starts argv (no shell), stdout and stderr into log_path; returns its pid.
pid_t spawnTool(const std::vector<std::string>& argv, const std::string& log_path) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    FILE* log = std::fopen(log_path.c_str(), "w");
    if (log) {
      dup2(fileno(log), 1);
      dup2(fileno(log), 2);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s\n", args[0]);
    _exit(127);
  }
  return pid;
}

int exitStatus(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

// Runs argv (no shell), stdout and stderr into log_path; returns the exit status.
int runTool(const std::vector<std::string>& argv, const std::string& log_path) {
  const pid_t pid = spawnTool(argv, log_path);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  return exitStatus(status);
}

std::string tail(const std::string& path, std::size_t max_chars = 2000) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string all = s.str();
  return all.size() > max_chars ? "..." + all.substr(all.size() - max_chars) : all;
}

}  // namespace

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : o_(loadSimOptions(pnh)), nh_(nh), pnh_(pnh), it_(nh) {
  nh_.param("/use_sim_time", sim_time_, false);
  if (!sim_time_ && o_.rate != 1.0) {
    throw std::runtime_error(pnh_.resolveName("rate") +
                             ": a rate other than 1 needs use_sim_time (then this node publishes /clock)");
  }
  std::string dir;
  if (o_.dataset_dir.empty() && !o_.render_first) {
    simulateWhilePlaying();
    dir = data_.dir;
  } else {
    dir = o_.dataset_dir.empty() ? simulate() : o_.dataset_dir;
    visualloc::DatasetLoadOptions load;
    load.require_odometry = true;
    load.load_sightings = false;
    data_ = visualloc::loadDataset(dir, load);
  }
  if (!data_.hasImages()) {
    throw std::runtime_error(dir + ": the dataset has no images (frames.csv + images/); the node plays images");
  }
  if (o_.base_frame.empty()) o_.base_frame = data_.rig.base_frame;

  camera_slot_.assign(data_.rig.cameras.size(), -1);
  for (std::size_t i = 0; i < data_.rig.cameras.size(); ++i) {
    const std::string& name = data_.rig.cameras[i].name;
    if (!o_.cameras.empty() && std::find(o_.cameras.begin(), o_.cameras.end(), name) == o_.cameras.end()) continue;
    camera_slot_[i] = static_cast<int>(camera_pubs_.size());
    camera_pubs_.push_back(it_.advertiseCamera(name + "/image_raw", 5));
    camera_infos_.push_back(toRosCameraInfo(data_.rig.cameras[i].model.intrinsics()));
    camera_frames_.push_back(name + "_optical_frame");
  }
  for (const std::string& n : o_.cameras) {
    if (data_.rig.indexOf(n) < 0) throw std::runtime_error(pnh_.resolveName("cameras") + ": no camera '" + n + "' in the rig");
  }
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 50);
  truth_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("ground_truth", 50);
  if (sim_time_) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  for (const std::string& t : o_.wait_for_subscribers) {
    bool known = t == "odom" || t == "ground_truth";
    for (std::size_t i = 0; i < camera_slot_.size(); ++i) {
      known = known || (camera_slot_[i] >= 0 && t == data_.rig.cameras[i].name + "/image_raw");
    }
    if (!known) {
      throw std::runtime_error(pnh_.resolveName("wait_for_subscribers") + ": '" + t +
                               "' is not a topic of this node (odom, ground_truth, <camera>/image_raw)");
    }
  }
  if (o_.wait_for_start) {
    start_srv_ = pnh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        "start", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          started_ = true;
          res.success = true;
          res.message = "playback starts once the subscribers are connected";
          return true;
        });
  }

  timeline_ = buildTimeline(data_, visualloc::secondsToNs(o_.duration_s));
  if (timeline_.empty()) throw std::runtime_error(dir + ": nothing to play");
  ROS_INFO("visualloc_sim: %s: %zu odometry, %zu ground truth, %zu frames; %.1f s of robot time at rate %.2f%s",
           dir.c_str(), data_.odometry.size(), data_.groundtruth.size(), data_.frames.size(),
           visualloc::nsToSeconds(timeline_.back().stamp_ns - timeline_.front().stamp_ns), o_.rate,
           sim_time_ ? " (sim time, publishing /clock)" : " (wall time)");
}

SimNode::~SimNode() {
  stopRenderer();
  if (!temp_dir_.empty() && !o_.keep_dataset) {
    std::error_code ec;
    fs::remove_all(temp_dir_, ec);
  }
}

std::string SimNode::prepareOutputDir() {
  std::string out = o_.output_dir;
  if (out.empty()) {
    char templ[] = "/tmp/visualloc_sim_XXXXXX";
    if (!mkdtemp(templ)) throw std::runtime_error("cannot create a temporary folder in /tmp");
    out = std::string(templ) + "/dataset";
    temp_dir_ = templ;
  } else {
    std::error_code ec;
    if (fs::exists(out, ec)) {
      throw std::runtime_error(pnh_.resolveName("output_dir") + ": " + out + " exists; give a new folder");
    }
    temp_dir_ = out;
  }
  return out;
}

void SimNode::simulateWhilePlaying() {
  const std::string out = prepareOutputDir();
  const double t0 = steadyNow();
  // The scenario file and the options the renderer gets too: the same run.
  const std::string scenario_path = visualloc::resolveScenarioPath(o_.scenario);
  visualloc::SimulationOptions sim;
  sim.seed = static_cast<std::uint64_t>(o_.seed);
  const std::string duration = std::to_string(o_.duration_s + 1.0);  // render only what will be played
  if (o_.duration_s > 0.0) sim.duration_s = std::stod(duration);
  const visualloc::SimulatedRun run = visualloc::simulate(visualloc::loadScenario(scenario_path), sim);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error("cannot create " + out + ": " + ec.message());
  // What the localizer waits for, now (each written atomically).
  visualloc::saveTagMap(run.map, out + "/map.yaml");
  visualloc::saveRig(run.rig, out + "/rig.yaml");
  data_.dir = out;
  data_.map = run.map;
  data_.rig = run.rig;
  data_.odometry = run.odometry;
  data_.groundtruth = run.groundtruth;
  data_.initial_pose = run.initial_pose;
  for (const visualloc::SimulatedFrame& f : run.frames) {
    const std::string& cam = run.rig.cameras[static_cast<std::size_t>(f.camera)].name;
    // The image's name in a dataset folder (sim/simulator.h, doc/formats.md).
    data_.frames.push_back(
        visualloc::FrameRecord{f.stamp_ns, cam, "images/" + cam + "/" + std::to_string(f.stamp_ns) + ".png"});
  }
  // The renderer: `visualloc simulate` into out (--force: map.yaml and
  // rig.yaml are there already, and are replaced by the same files).
  const std::string cli = findCli(o_.visualloc_cli);
  std::vector<std::string> argv = {cli,   "simulate", "--scenario", scenario_path, "--seed", std::to_string(o_.seed),
                                   "--out", out,      "--force",    "--images"};
  if (o_.duration_s > 0.0) {
    argv.push_back("--duration");
    argv.push_back(duration);
  }
  render_argv_ = argv;
  ROS_INFO("visualloc_sim: simulated '%s' (seed %d) in %.2f s: %zu frames, rendered into %s by %s while playing",
           o_.scenario.c_str(), o_.seed, steadyNow() - t0, data_.frames.size(), out.c_str(), cli.c_str());
}

void SimNode::startRenderer() {
  if (render_argv_.empty()) return;
  render_log_ = data_.dir + ".simulate.log";
  render_pid_ = spawnTool(render_argv_, render_log_);
  render_partial_ = data_.dir + ".partial." + std::to_string(render_pid_);  // writeSimulatedDataset's temporary folder
  render_argv_.clear();
}

bool SimNode::pollRenderer() {
  if (render_pid_ <= 0) return !render_failed_;
  int status = 0;
  const pid_t r = waitpid(render_pid_, &status, WNOHANG);
  if (r == 0) return true;  // still rendering
  render_pid_ = -1;
  const int code = r < 0 ? -1 : exitStatus(status);
  if (code != 0) {
    render_failed_ = true;
    ROS_FATAL("visualloc_sim: 'visualloc simulate --images' failed (exit %d):\n%s", code, tail(render_log_).c_str());
    return false;
  }
  std::error_code ec;
  fs::remove(render_log_, ec);
  // The determinism this node relies on, checked: the renderer's frames are
  // the ones played.
  const std::vector<visualloc::FrameRecord> rendered = visualloc::readFramesCsv(data_.dir + "/frames.csv");
  bool same = rendered.size() == data_.frames.size();
  for (std::size_t i = 0; same && i < rendered.size(); ++i)
    same = rendered[i].stamp_ns == data_.frames[i].stamp_ns && rendered[i].path == data_.frames[i].path;
  if (!same) ROS_ERROR("visualloc_sim: the rendered frames.csv differs from the simulated run's frames");
  ROS_INFO("visualloc_sim: all %zu images rendered into %s", rendered.size(), data_.dir.c_str());
  return true;
}

void SimNode::stopRenderer() {
  if (render_pid_ > 0) {
    if (o_.keep_dataset) ROS_WARN("visualloc_sim: stopped before every image was rendered: %s is incomplete", data_.dir.c_str());
    kill(render_pid_, SIGTERM);
    int status = 0;
    while (waitpid(render_pid_, &status, 0) < 0 && errno == EINTR) {
    }
    render_pid_ = -1;
    std::error_code ec;
    fs::remove_all(render_partial_, ec);  // the killed renderer leaves it
    fs::remove(render_log_, ec);
  }
}

cv::Mat SimNode::readFrame(std::size_t index, visualloc::TimeNs clock_ns, bool* waited) {
  const std::string& rel = data_.frames[index].path;
  const double t0 = steadyNow();
  double next_log = t0 + 5.0;
  for (;;) {
    // Moved from the renderer's folder into the dataset folder at its end:
    // look in both (a file is moved by an atomic rename).
    const bool rendering = pollRenderer() && render_pid_ > 0;
    for (const std::string& dir : {data_.dir, render_partial_}) {
      if (dir.empty()) continue;
      std::error_code ec;
      if (!fs::exists(dir + "/" + rel, ec)) continue;
      cv::Mat img = cv::imread(dir + "/" + rel, cv::IMREAD_GRAYSCALE);
      if (!img.empty()) return img;
    }
    if (!rendering || !ros::ok()) {
      if (render_failed_) ros::shutdown();
      return cv::Mat();
    }
    *waited = true;
    if (steadyNow() >= next_log) {
      ROS_INFO("visualloc_sim: playback waits for the renderer (%s)", rel.c_str());
      next_log += 10.0;
    }
    if (steadyNow() - last_clock_wall_s_ > 0.1) publishClock(clock_ns);  // time stands still meanwhile
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::string SimNode::simulate() {
  const std::string out = prepareOutputDir();
  // Written beside its final place, renamed when complete.
  const std::string partial = out + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  const std::string cli = findCli(o_.visualloc_cli);
  std::vector<std::string> argv = {cli, "simulate", "--scenario", o_.scenario, "--seed",
                                   std::to_string(o_.seed), "--out", partial, "--images"};
  if (o_.duration_s > 0.0) {  // render only what will be played
    argv.push_back("--duration");
    argv.push_back(std::to_string(o_.duration_s + 1.0));
  }
  ROS_INFO("visualloc_sim: simulating '%s' (seed %d) into %s with %s", o_.scenario.c_str(), o_.seed, out.c_str(),
           cli.c_str());
  const double t0 = steadyNow();
  const std::string log = out + ".simulate.log";
  const int status = runTool(argv, log);
  if (status != 0) {
    const std::string message = "'" + cli + " simulate --scenario " + o_.scenario + "' failed (exit " +
                                std::to_string(status) + "):\n" + tail(log);
    fs::remove_all(partial, ec);
    throw std::runtime_error(message);
  }
  fs::remove(log, ec);
  fs::rename(partial, out, ec);
  if (ec) throw std::runtime_error("cannot rename " + partial + " to " + out + ": " + ec.message());
  ROS_INFO("visualloc_sim: simulated in %.1f s", steadyNow() - t0);
  return out;
}

void SimNode::publishClock(visualloc::TimeNs stamp_ns) {
  if (!sim_time_) return;
  rosgraph_msgs::Clock c;
  c.clock = toRosTime(stamp_ns);
  clock_pub_.publish(c);
  last_clock_wall_s_ = steadyNow();
}

bool SimNode::waitUntil(double wall_s, visualloc::TimeNs from_ns, visualloc::TimeNs to_ns,
                        visualloc::TimeNs offset_ns) {
  const double clock_period_s = 1.0 / o_.clock_rate_hz;
  for (;;) {
    if (!ros::ok()) return false;
    const double now = steadyNow();
    if (now >= wall_s) return true;
    if (sim_time_ && now - last_clock_wall_s_ >= clock_period_s) {
      // Between events the clock advances smoothly (timers of other nodes fire on time).
      visualloc::TimeNs t = clock_.datasetAt(now);
      t = std::max(from_ns, std::min(t, to_ns));
      publishClock(t + offset_ns);
    }
    const double next_clock = sim_time_ ? last_clock_wall_s_ + clock_period_s : wall_s;
    const double sleep_s = std::max(0.0, std::min(wall_s, next_clock) - steadyNow());
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(sleep_s, 0.05)));
  }
}

std::string SimNode::missingSubscribers() const {
  std::string missing;
  for (const std::string& t : o_.wait_for_subscribers) {
    std::uint32_t n = 0;
    if (t == "odom") n = odom_pub_.getNumSubscribers();
    if (t == "ground_truth") n = truth_pub_.getNumSubscribers();
    for (std::size_t i = 0; i < camera_slot_.size(); ++i) {
      if (camera_slot_[i] >= 0 && t == data_.rig.cameras[i].name + "/image_raw") {
        n = camera_pubs_[camera_slot_[i]].getNumSubscribers();
      }
    }
    if (n == 0) missing += (missing.empty() ? "" : ", ") + t;
  }
  return missing;
}

bool SimNode::waitForAudience(visualloc::TimeNs clock_ns) {
  if (!o_.wait_for_start && o_.wait_for_subscribers.empty()) return true;
  const double t0 = steadyNow();
  double next_log = t0;
  for (;;) {
    if (!ros::ok()) return false;
    const std::string missing = missingSubscribers();
    if ((!o_.wait_for_start || started_) && missing.empty()) break;
    const double now = steadyNow();
    if (now >= next_log) {
      ROS_INFO("visualloc_sim: waiting for %s%s%s before playing", o_.wait_for_start && !started_ ? "~start" : "",
               o_.wait_for_start && !started_ && !missing.empty() ? " and " : "",
               missing.empty() ? "" : ("subscribers on " + missing).c_str());
      next_log = now + 10.0;
    }
    publishClock(clock_ns);  // nodes starting meanwhile get a time (/clock is not latched)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ROS_INFO("visualloc_sim: playing after %.1f s of waiting for the subscribers", steadyNow() - t0);
  return true;
}

sensor_msgs::ImagePtr SimNode::loadImage(const PlaybackEvent& e, visualloc::TimeNs offset_ns,
                                         visualloc::TimeNs hold_clock_ns, bool* waited) {
  const visualloc::FrameRecord& f = data_.frames[e.index];
  const std::string path = data_.dir + "/" + f.path;
  cv::Mat img = readFrame(e.index, hold_clock_ns, waited);
  if (img.empty()) {
    ROS_WARN_THROTTLE(5.0, "visualloc_sim: cannot read %s: frame skipped", path.c_str());
    return nullptr;
  }
  cv::Mat out;
  if (o_.image_encoding == "mono8") {
    out = img;
  } else if (o_.image_encoding == "bgr8") {
    cv::cvtColor(img, out, cv::COLOR_GRAY2BGR);
  } else if (o_.image_encoding == "rgb8") {
    cv::cvtColor(img, out, cv::COLOR_GRAY2RGB);
  } else {  // mono16: the 8-bit values scaled to the full 16-bit range
    img.convertTo(out, CV_16UC1, 257.0);
  }
  const int rig_index = data_.rig.indexOf(f.camera);
  std_msgs::Header h;
  h.stamp = toRosTime(f.stamp_ns + offset_ns);
  h.frame_id = camera_frames_[camera_slot_[rig_index]];
  return cv_bridge::CvImage(h, o_.image_encoding, out).toImageMsg();
}

void SimNode::publishEvent(const PlaybackEvent& e, visualloc::TimeNs offset_ns, const sensor_msgs::ImagePtr& image) {
  if (e.kind == PlaybackEvent::kFrame) {
    if (!image) return;
    const int slot = camera_slot_[data_.rig.indexOf(data_.frames[e.index].camera)];
    sensor_msgs::CameraInfo info = camera_infos_[slot];
    info.header = image->header;
    camera_pubs_[slot].publish(*image, info);
    return;
  }
  const bool odom = e.kind == PlaybackEvent::kOdometry;
  const visualloc::StampedPose& p = odom ? data_.odometry[e.index] : data_.groundtruth[e.index];
  const ros::Time stamp = toRosTime(p.stamp_ns + offset_ns);
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = odom ? o_.odom_frame : o_.map_frame;
  t.child_frame_id = odom ? o_.base_frame : o_.truth_frame;
  // loop_continue: lap k's odometry goes on from where lap k-1 ended.
  const visualloc::Pose3 pose = odom ? odom_lap_ * p.pose : p.pose;
  t.transform = toRosTransform(pose);
  if (odom) {
    nav_msgs::Odometry m;
    m.header = t.header;
    m.child_frame_id = o_.base_frame;
    m.pose.pose = toRosPose(pose);
    visualloc::Cov3 c = visualloc::Cov3::Zero();
    c.diagonal() << o_.odom_sigma_m * o_.odom_sigma_m, o_.odom_sigma_m * o_.odom_sigma_m,
        o_.odom_sigma_rad * o_.odom_sigma_rad;
    m.pose.covariance = toRosCovariance(c);
    if (e.index > 0) {  // velocity in base_link by finite difference
      const visualloc::StampedPose& q = data_.odometry[e.index - 1];
      const double dt = visualloc::nsToSeconds(p.stamp_ns - q.stamp_ns);
      if (dt > 0.0) {
        const visualloc::Pose2 d = visualloc::between(visualloc::toPose2(q.pose), visualloc::toPose2(p.pose));
        m.twist.twist.linear.x = d.x / dt;
        m.twist.twist.linear.y = d.y / dt;
        m.twist.twist.angular.z = d.yaw / dt;
      }
    }
    m.twist.covariance = m.pose.covariance;
    odom_pub_.publish(m);
    if (o_.publish_odom_tf) tf_.sendTransform(t);
  } else {
    geometry_msgs::PoseStamped m;
    m.header = t.header;
    m.pose = toRosPose(p.pose);
    truth_pub_.publish(m);
    tf_.sendTransform(t);
  }
}

void SimNode::playOnce(visualloc::TimeNs offset_ns, double wall0_s) {
  clock_.t0_ns = timeline_.front().stamp_ns;
  clock_.wall0_s = wall0_s;
  clock_.rate = o_.rate;
  visualloc::TimeNs previous = timeline_.front().stamp_ns;
  for (const PlaybackEvent& e : timeline_) {
    sensor_msgs::ImagePtr image;
    if (e.kind == PlaybackEvent::kFrame) {
      const int rig_index = data_.rig.indexOf(data_.frames[e.index].camera);
      if (rig_index < 0 || camera_slot_[rig_index] < 0) continue;
      bool waited = false;  // for the renderer, holding /clock at the previous event
      image = loadImage(e, offset_ns, previous + offset_ns, &waited);  // decoded before its time comes, not after
      if (!ros::ok()) return;
      // A pause, not a burst: what is played after the wait keeps its pace.
      const double late = steadyNow() - clock_.wallAt(e.stamp_ns);
      if (waited && late > 0.0) clock_.wall0_s += late;
    }
    if (!waitUntil(clock_.wallAt(e.stamp_ns), previous, e.stamp_ns, offset_ns)) return;
    if (e.stamp_ns != previous || last_clock_wall_s_ < 0.0) publishClock(e.stamp_ns + offset_ns);
    publishEvent(e, offset_ns, image);
    previous = e.stamp_ns;
  }
}

void SimNode::run() {
  startRenderer();  // first: it gets ahead while the audience connects
  const visualloc::TimeNs t0 = timeline_.front().stamp_ns;
  const visualloc::TimeNs span = timeline_.back().stamp_ns - t0;
  visualloc::TimeNs offset_ns = 0;
  if (sim_time_) {
    offset_ns = t0 < 1000000000LL ? 1000000000LL - t0 : 0;  // ROS time 0 means "unset"
    publishClock(t0 + offset_ns);  // other nodes' clocks start here during the start delay
    if (!waitForAudience(t0 + offset_ns)) return;
  } else {
    if (!waitForAudience(0)) return;
    offset_ns = toTimeNs(ros::Time::now()) + visualloc::secondsToNs(o_.start_delay_s) - t0;
  }
  double wall0 = steadyNow() + o_.start_delay_s;
  for (int lap = 0; ros::ok(); ++lap) {
    if (lap > 0) {
      ROS_INFO("visualloc_sim: lap %d%s", lap + 1,
               o_.loop_continue ? " (time and odometry go on)" : sim_time_ ? " (/clock jumps back)" : "");
    }
    playOnce(offset_ns, wall0);
    if (!o_.loop || !ros::ok()) break;
    if (o_.loop_continue) {
      // One odometry period after the lap's last stamp, and the odometry
      // carried on: T_odom(new lap start) = T_odom(last lap end).
      const visualloc::TimeNs step = data_.odometry.size() > 1
                                         ? data_.odometry[1].stamp_ns - data_.odometry[0].stamp_ns
                                         : visualloc::secondsToNs(0.02);
      offset_ns += span + step;
      wall0 = clock_.wallAt(timeline_.back().stamp_ns) + visualloc::nsToSeconds(step) / o_.rate;
      std::size_t first = data_.odometry.size(), last = 0;  // the odometry samples played
      for (const PlaybackEvent& e : timeline_) {
        if (e.kind != PlaybackEvent::kOdometry) continue;
        first = std::min(first, e.index);
        last = std::max(last, e.index);
      }
      if (first < data_.odometry.size()) {
        odom_lap_ = odom_lap_ * data_.odometry[last].pose * data_.odometry[first].pose.inverse();
      }
      continue;
    }
    const double period_s = 0.1;
    wall0 = steadyNow() + period_s;
    if (!sim_time_) offset_ns += span + visualloc::secondsToNs(period_s);  // wall time moves on
  }
  ROS_INFO("visualloc_sim: done playing");
  if (o_.exit_when_done) return;
  // Stay up until shutdown (with sim time the clock stays at its last value).
  while (ros::ok()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace visualloc_ros
