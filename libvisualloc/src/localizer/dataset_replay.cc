#include "visualloc/localizer/dataset_replay.h"

#include <algorithm>
#include <map>
#include <memory>

#include <opencv2/core.hpp>

#include "io/image_file.h"
#include "visualloc/core/error.h"

namespace visualloc {
namespace {

// One thing that arrives: an odometry sample or an image (its sightings or its file).
struct Arrival {
  TimeNs arrival_ns = 0;
  TimeNs stamp_ns = 0;
  int kind = 0;          // 0 odometry, 1 image
  std::size_t index = 0;  // odometry index, or image group index
};

struct ImageGroup {
  TimeNs stamp_ns = 0;
  int camera = 0;
  std::vector<TagDetection> detections;  // from sightings
  std::string path;                      // from frames.csv (relative to dataset dir)
};

}  // namespace

ReplayResult replayDataset(const Dataset& ds, const LocalizerOptions& options, const ReplayOptions& replay) {
  return replayDataset(ds, std::vector<ReplayVariant>{ReplayVariant{options, nullptr}}, replay).front();
}

std::vector<ReplayResult> replayDataset(const Dataset& ds, const std::vector<ReplayVariant>& variants,
                                        const ReplayOptions& replay) {
  std::vector<ReplayResult> outs(variants.size());
  std::vector<std::unique_ptr<OnlineLocalizer>> localizers;
  for (const ReplayVariant& v : variants)
    localizers.push_back(std::make_unique<OnlineLocalizer>(v.map ? *v.map : ds.map, ds.rig, v.options));

  // Group the inputs per image.
  std::vector<ImageGroup> images;
  const bool from_images = replay.use_images && ds.hasImages();
  if (from_images) {
    for (const auto& f : ds.frames) {
      ImageGroup g;
      g.stamp_ns = f.stamp_ns;
      g.camera = ds.rig.indexOf(f.camera);
      g.path = f.path;
      images.push_back(g);
    }
  } else {
    std::map<std::pair<TimeNs, int>, std::size_t> by_key;
    for (const auto& s : ds.sightings) {
      const int cam = ds.rig.indexOf(s.camera);
      const auto key = std::make_pair(s.stamp_ns, cam);
      auto it = by_key.find(key);
      if (it == by_key.end()) {
        it = by_key.emplace(key, images.size()).first;
        ImageGroup g;
        g.stamp_ns = s.stamp_ns;
        g.camera = cam;
        images.push_back(g);
      }
      TagDetection d;
      d.family = s.family;
      d.id = s.tag_id;
      d.corners_px = s.corners_px;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& p : s.corners_px) c += 0.25 * p;
      d.center_px = c;
      images[it->second].detections.push_back(d);
    }
  }

  std::vector<Arrival> arrivals;
  arrivals.reserve(ds.odometry.size() + images.size());
  for (std::size_t i = 0; i < ds.odometry.size(); ++i)
    arrivals.push_back(Arrival{ds.odometry[i].stamp_ns, ds.odometry[i].stamp_ns, 0, i});
  for (std::size_t i = 0; i < images.size(); ++i) {
    const double lag_ms = replay.image_latency_ms + replay.camera_latency_skew_ms * images[i].camera;
    arrivals.push_back(Arrival{images[i].stamp_ns + secondsToNs(lag_ms * 1e-3), images[i].stamp_ns, 1, i});
  }
  std::stable_sort(arrivals.begin(), arrivals.end(), [](const Arrival& a, const Arrival& b) {
    return a.arrival_ns != b.arrival_ns ? a.arrival_ns < b.arrival_ns : a.kind < b.kind;
  });

  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (!ds.initial_pose) break;
    const EkfOptions& e = variants[v].options.ekf;
    const Cov3 P = Eigen::Vector3d(e.init_sigma_m * e.init_sigma_m, e.init_sigma_m * e.init_sigma_m,
                                   e.init_sigma_rad * e.init_sigma_rad)
                       .asDiagonal();
    localizers[v]->setPose(ds.initial_pose->stamp_ns, toPose2(ds.initial_pose->pose), P);
  }

  // Each estimate once, at its stamp: with output_delay_s the estimate
  // published after a sample is an older sample's (or the same, when none
  // was released).
  const auto record = [&](std::size_t v, TimeNs clock_ns) {
    ReplayResult& out = outs[v];
    const auto online = localizers[v]->estimate(clock_ns);
    if (!online || (!out.estimates.empty() && online->estimate.stamp_ns <= out.estimates.back().stamp_ns)) return;
    const Estimate& est = online->estimate;
    out.estimates.push_back(StampedPose{est.stamp_ns, est.T_map_base});
    out.covariances.push_back(est.covariance);
    out.tags_used.push_back(est.tags_used);
  };
  cv::Mat image;
  for (const Arrival& a : arrivals) {
    if (a.kind == 0) {
      for (std::size_t v = 0; v < variants.size(); ++v) {
        // The robot's clock is the arrival time.
        localizers[v]->addOdometry(a.stamp_ns, ds.odometry[a.index].pose, a.arrival_ns);
        record(v, a.arrival_ns);
      }
      continue;
    }
    const ImageGroup& g = images[a.index];
    ImageView view;
    if (from_images) {
      const std::string path = ds.dir + "/" + g.path;
      image = io_internal::readImageFile(path, io_internal::ImageRead::kGrey);  // throws naming the path
      view = ImageView{image.cols, image.rows, 1, static_cast<int>(image.step), image.data};
    }
    // Each image goes first to another variant in turn (none always has the warm cache).
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const std::size_t v = (k + a.index) % variants.size();
      ReplayResult& out = outs[v];
      const ImageReport report = from_images ? localizers[v]->addImage(g.stamp_ns, g.camera, view)
                                             : localizers[v]->addDetections(g.stamp_ns, g.camera, g.detections);
      for (const auto& t : report.tags)
        out.detected.push_back(Sighting{g.stamp_ns, ds.rig.cameras[g.camera].name, t.family, t.id, t.corners_px});
      out.detect_ms.push_back(report.detect_ms);
      out.measure_ms.push_back(report.measure_ms);
      out.fuse_ms.push_back(report.fuse_ms);
      out.tags_per_image.push_back(static_cast<int>(report.tags.size()));
      out.image_stamps.push_back(g.stamp_ns);
      out.image_cameras.push_back(g.camera);
      out.searched_fraction.push_back(from_images ? report.searched_fraction : 0.0);
      if (from_images) ++out.searches[report.search];
      if (v == 0 && replay.on_image) replay.on_image(report);
    }
  }
  const TimeNs end_ns = arrivals.empty() ? 0 : arrivals.back().arrival_ns;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    // The end of the data: the samples still held by output_delay_s go out.
    for (const OnlineEstimate& online : localizers[v]->flushOutput(end_ns)) {
      ReplayResult& out = outs[v];
      const Estimate& est = online.estimate;
      if (!out.estimates.empty() && est.stamp_ns <= out.estimates.back().stamp_ns) continue;
      out.estimates.push_back(StampedPose{est.stamp_ns, est.T_map_base});
      out.covariances.push_back(est.covariance);
      out.tags_used.push_back(est.tags_used);
    }
    const OnlineStatus s = localizers[v]->status(end_ns);
    outs[v].status = s.localizer;
    outs[v].online = s;
  }
  return outs;
}

}  // namespace visualloc
