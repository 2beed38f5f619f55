// Writing a simulated run as a dataset folder (doc/formats.md), images rendered
// on several threads: each frame has its own random stream, so that the
// output does not depend on the thread count or the scheduling.
#include <atomic>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "sim/image_renderer.h"
#include "sim/random.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/sim/simulator.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kFrameStreamBase = 1000;  // deriveSeed stream of frame i: kFrameStreamBase + i

void checkTarget(const std::string& dir, bool force) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "--out", "exists and is not a folder");
  if (!fs::is_empty(dir, ec) && !force)
    throw InputError(dir, 0, "--out", "the folder is not empty (use --force to write into it)");
}

// Moves everything under `from` into `to` (created if missing), file by file:
// each rename is atomic and replaces a file of the same name; other files in
// `to` stay.
void mergeInto(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to, ec);
  if (ec) throw InputError(to.string(), 0, "", "cannot create the folder: " + ec.message());
  for (const auto& e : fs::directory_iterator(from)) {
    const fs::path target = to / e.path().filename();
    if (e.is_directory()) {
      mergeInto(e.path(), target);
      continue;
    }
    if (fs::is_directory(target, ec))
      throw InputError(target.string(), 0, "", "is a folder; the dataset has a file of that name");
    fs::rename(e.path(), target, ec);
    if (ec) throw InputError(target.string(), 0, "", "cannot move the new file into place: " + ec.message());
  }
}

// "out/" and "out/." name the folder "out": its sibling is "out.partial...".
std::string withoutTrailingSlash(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty() && p.has_parent_path()) p = p.parent_path();
  return p.string();
}

// The temporary folder the dataset is built in; removed when done (after a
// success it has been renamed away or emptied into the target).
class PartialFolder {
 public:
  explicit PartialFolder(const std::string& dir) : path_(withoutTrailingSlash(dir) + ".partial." + std::to_string(::getpid())) {
    std::error_code ec;
    fs::remove_all(path_, ec);  // a previous run of this pid that died
    fs::create_directories(path_, ec);
    if (ec) throw InputError(path_, 0, "--out", "cannot create the temporary folder: " + ec.message());
  }
  ~PartialFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Images: written to a temporary name and renamed (never half-written), but
// without the fsync of writeFileAtomically, which costs more than the
// rendering for thousands of small files.
void writeImageFile(const std::string& path, const std::vector<unsigned char>& png) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!out) throw InputError(path, 0, "", "cannot write the image");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path, 0, "", "cannot rename the image into place: " + ec.message());
}

std::string simulationYaml(const SimulatedRun& run) {
  std::ostringstream out;
  out.precision(10);
  out << "# How this dataset was made (visualloc simulate).\n";
  out << "scenario: " << run.scenario.name << "\n";
  out << "scenario_file: \"" << run.scenario.source_file << "\"\n";
  out << "seed: " << run.seed << "\n";
  out << "start_stamp_ns: " << kStartStampNs << "\n";
  const double duration = run.groundtruth.empty() ? 0.0
                              : nsToSeconds(run.groundtruth.back().stamp_ns - run.groundtruth.front().stamp_ns);
  out << "duration_s: " << duration << "\n";
  out << "driven_m: " << run.driven_m << "\n";
  out << "tags: " << run.map.size() << "\n";
  out << "sightings: " << run.sightings.size() << "\n";
  out << "camera_frames: " << run.frames.size() << "\n";
  if (run.kidnap_stamp_ns) out << "kidnap_stamp_ns: " << *run.kidnap_stamp_ns << "\n";
  if (run.scenario.events.moved_tag) out << "moved_tag_id: " << run.scenario.events.moved_tag->id << "\n";
  return out.str();
}

}  // namespace

namespace {
// Writes every file of the dataset into `dir` (an empty folder).
std::size_t writeDatasetFiles(const SimulatedRun& run, const std::string& dir, const DatasetWriteOptions& opt);
}  // namespace

std::size_t writeSimulatedDataset(const SimulatedRun& run, const std::string& out_dir,
                                  const DatasetWriteOptions& opt) {
  checkTarget(out_dir, opt.force);
  const PartialFolder partial(out_dir);
  const std::size_t images = writeDatasetFiles(run, partial.path(), opt);
  std::error_code ec;
  if (fs::exists(out_dir, ec) && fs::is_empty(out_dir, ec)) fs::remove(out_dir, ec);  // an empty folder: replaced
  if (!fs::exists(out_dir, ec)) {
    fs::rename(partial.path(), out_dir, ec);
    if (ec) throw InputError(out_dir, 0, "--out", "cannot rename the new dataset into place: " + ec.message());
  } else {
    mergeInto(partial.path(), out_dir);  // --force into a folder holding files
  }
  return images;
}

namespace {

std::size_t writeDatasetFiles(const SimulatedRun& run, const std::string& dir, const DatasetWriteOptions& opt) {
  saveTagMap(run.map, dir + "/map.yaml");
  saveRig(run.rig, dir + "/rig.yaml");
  writePosesCsv(dir + "/odometry.csv", run.odometry);
  writePosesCsv(dir + "/groundtruth.csv", run.groundtruth);
  writeSightingsCsv(dir + "/sightings.csv", run.sightings);
  if (run.initial_pose) writePosesCsv(dir + "/initial_pose.csv", {*run.initial_pose});
  saveWorldYaml(run.world, dir + "/world.yaml");
  writeFileAtomically(dir + "/simulation.yaml", simulationYaml(run));
  if (!opt.images) return 0;

  std::vector<FrameRecord> records;
  std::vector<std::unique_ptr<CameraImageRenderer>> renderers;
  for (std::size_t c = 0; c < run.rig.cameras.size(); ++c) {
    std::error_code ec;
    fs::create_directories(dir + "/images/" + run.rig.cameras[c].name, ec);
    if (ec) throw InputError(dir + "/images/" + run.rig.cameras[c].name, 0, "", "cannot create: " + ec.message());
    renderers.push_back(std::make_unique<CameraImageRenderer>(
        run.rig.cameras[c].model, sim_internal::deriveSeed(run.seed, 100 + c)));
  }
  for (const SimulatedFrame& f : run.frames) {
    const std::string& cam = run.rig.cameras[static_cast<std::size_t>(f.camera)].name;
    records.push_back(FrameRecord{f.stamp_ns, cam, "images/" + cam + "/" + std::to_string(f.stamp_ns) + ".png"});
  }
  RenderOptions base = renderOptionsFromScenario(run.scenario);
  base.world = &run.world;

  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, 64));
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&]() {
    try {
      for (std::size_t i = next++; i < run.frames.size(); i = next++) {
        const SimulatedFrame& f = run.frames[i];
        RenderOptions o = base;
        o.T_map_camera_open = f.T_map_camera_open;
        o.T_map_camera_close = f.T_map_camera_close;
        o.spurious = f.spurious;
        sim_internal::Rng rng(sim_internal::deriveSeed(run.seed, kFrameStreamBase + i));
        const cv::Mat img = renderers[static_cast<std::size_t>(f.camera)]->render(f.T_map_camera, run.world_tags, o, rng);
        std::vector<unsigned char> png;
        // Huffman-only deflate: the sensor noise defeats matching anyway; this
        // is the fastest setting and, on these images, the smallest files.
        const std::vector<int> png_params{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                          cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
        if (!cv::imencode(".png", img, png, png_params))
          throw InputError(dir + "/" + records[i].path, 0, "", "PNG encoding failed");
        writeImageFile(dir + "/" + records[i].path, png);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = run.frames.size();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  writeFramesCsv(dir + "/frames.csv", records);
  return records.size();
}

}  // namespace

}  // namespace visualloc
