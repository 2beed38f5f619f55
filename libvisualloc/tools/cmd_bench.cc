// visualloc bench detect IMAGE... [--repeat N] [--family F]...
// visualloc bench localize DIR [--from-sightings] [--map-size N]   (bench_localize.cc)
// visualloc bench sweep [--seeds N] ...                            (bench_sweep.cc)
// visualloc bench survey [--scenario NAME] [--laps N] ...          (bench_survey.cc)
//
// bench detect: milliseconds per frame of our TagDetector next to
// libapriltag called directly with the same settings (families, quad_decimate,
// quad_sigma 0, refine_edges, decode_sharpening 0.25, bits corrected = our
// max_hamming, one thread) on the same 8-bit grey frames (loaded once, grey,
// before timing), at decimate 1 and 2. Both sides are timed in alternation,
// after one warm-up pass each. Prints a table, then as its last line one JSON
// object: {"frames":..,"repeat":..,"ours_ms_d1":..,"apriltag_ms_d1":..,
// "ratio_d1":..,"ours_ms_d2":..,"apriltag_ms_d2":..,"ratio_d2":..,
// "ratio":<the larger of the two>} where ratio = ours / libapriltag.
// The wrapper's extra work per frame: the result copy, the -0.5 px shift and
// the sort; the two must find the same tags (checked: a mismatch is an error).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <apriltag/apriltag.h>
#include <opencv2/imgcodecs.hpp>

#include "cli_args.h"
#include "commands.h"
#include "detection/apriltag_families.h"
#include "io/image_file.h"
#include "json_writer.h"
#include "visualloc/core/error.h"
#include "visualloc/detection/tag_detector.h"

namespace visualloc::cli {
namespace {

using Clock = std::chrono::steady_clock;

// libapriltag configured by hand, as a user of the C library would.
class RawApriltag {
 public:
  explicit RawApriltag(const DetectorOptions& o) : td_(apriltag_detector_create()) {
    td_->quad_decimate = o.decimate;
    td_->quad_sigma = o.blur_sigma;
    td_->nthreads = o.threads;
    td_->refine_edges = o.refine_edges;
    td_->decode_sharpening = o.sharpening;
    for (const auto& name : o.families) {
      families_.push_back(apriltag_families::create(name));
      if (!families_.back()) throw CliError("unknown tag family '" + name + "'");
      apriltag_detector_add_family_bits(td_, families_.back().get(), o.max_hamming);
    }
  }
  ~RawApriltag() { apriltag_detector_destroy(td_); }  // before the families (members die after)
  RawApriltag(const RawApriltag&) = delete;
  RawApriltag& operator=(const RawApriltag&) = delete;

  // Number of detections.
  int detect(const cv::Mat& grey) {
    image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
    zarray_t* dets = apriltag_detector_detect(td_, &im);
    const int n = zarray_size(dets);
    apriltag_detections_destroy(dets);
    return n;
  }

 private:
  apriltag_detector_t* td_;
  std::vector<apriltag_families::FamilyPtr> families_;
};

struct Row {
  float decimate;
  double ours_ms;
  double apriltag_ms;
  long tags_ours;
  long tags_apriltag;
};

Row benchDecimate(const std::vector<cv::Mat>& frames, int repeat, DetectorOptions o, float decimate) {
  o.decimate = decimate;
  const TagDetector ours(o);
  RawApriltag raw(o);
  auto view = [](const cv::Mat& m) {
    ImageView v;
    v.width = m.cols;
    v.height = m.rows;
    v.channels = 1;
    v.stride_bytes = static_cast<int>(m.step[0]);
    v.data = m.data;
    return v;
  };
  Row row{decimate, 0, 0, 0, 0};
  for (const auto& f : frames) {  // warm-up, and the tag counts
    row.tags_ours += static_cast<long>(ours.detect(view(f)).size());
    row.tags_apriltag += raw.detect(f);
  }
  if (row.tags_ours != row.tags_apriltag)
    throw std::runtime_error("bench: TagDetector found " + std::to_string(row.tags_ours) +
                             " tags but libapriltag " + std::to_string(row.tags_apriltag) +
                             " with the same settings (decimate " + std::to_string(decimate) + ")");
  std::chrono::duration<double, std::milli> t_ours{0}, t_raw{0};
  for (int r = 0; r < repeat; ++r) {
    // Alternate which side goes first, so that neither always runs on a warm cache.
    for (int side = 0; side < 2; ++side) {
      const bool ours_now = (side == 0) == (r % 2 == 0);
      const auto t0 = Clock::now();
      if (ours_now) {
        for (const auto& f : frames) (void)ours.detect(view(f));
        t_ours += Clock::now() - t0;
      } else {
        for (const auto& f : frames) (void)raw.detect(f);
        t_raw += Clock::now() - t0;
      }
    }
  }
  const double n = static_cast<double>(frames.size()) * repeat;
  row.ours_ms = t_ours.count() / n;
  row.apriltag_ms = t_raw.count() / n;
  return row;
}

int runBenchDetect(int argc, char** argv) {
  Args args("visualloc bench detect IMAGE... [--repeat N] [--family F]...",
            {{"repeat", true, false, "timed passes over all images per setting (default 5)", "N"},
             {"family", true, true, "tag family (default tag36h11)", "F"}},
            argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    return 0;
  }
  if (args.positional().empty()) throw CliError("expects at least one image (see --help)");
  const long long repeat = args.getInt("repeat", 5);
  if (repeat < 1 || repeat > 100000) throw CliError("--repeat must be in 1..100000");
  DetectorOptions o;
  if (args.has("family")) o.families = args.all("family");

  std::vector<cv::Mat> frames;
  for (const auto& path : args.positional()) {
    cv::Mat m = io_internal::readImageFile(path, io_internal::ImageRead::kGrey);  // throws naming the path
    if (m.cols < 8 || m.rows < 8) throw InputError(path, 0, "", "image smaller than 8x8 pixels");
    frames.push_back(m);
  }

  std::vector<Row> rows;
  try {
    for (float d : {1.0f, 2.0f}) rows.push_back(benchDecimate(frames, static_cast<int>(repeat), o, d));
  } catch (const InputError& e) {
    throw CliError(e.what());  // a bad --family
  }

  std::printf("bench detect: %zu frames (%dx%d first), %lld passes each, 1 thread\n", frames.size(),
              frames[0].cols, frames[0].rows, repeat);
  std::printf("%-9s %12s %16s %8s %10s\n", "decimate", "ours ms", "libapriltag ms", "ratio", "tags/frame");
  JsonObject json;
  json.add("frames", static_cast<long long>(frames.size())).add("repeat", repeat);
  double worst = 0.0;
  for (const auto& r : rows) {
    const double ratio = r.ours_ms / r.apriltag_ms;
    worst = std::max(worst, ratio);
    std::printf("%-9.0f %12.3f %16.3f %8.3f %10.1f\n", r.decimate, r.ours_ms, r.apriltag_ms, ratio,
                static_cast<double>(r.tags_ours) / frames.size());
    const std::string d = "_d" + std::to_string(static_cast<int>(r.decimate));
    json.add("ours_ms" + d, r.ours_ms).add("apriltag_ms" + d, r.apriltag_ms).add("ratio" + d, ratio);
  }
  json.add("ratio", worst);
  std::printf("%s\n", json.str().c_str());
  return 0;
}


}  // namespace

int runBench(int argc, char** argv) {
  const char* usage =
      "usage: visualloc bench detect IMAGE... [--repeat N] [--family F]...\n"
      "       visualloc bench localize DIR [--from-sightings] [--map-size N]\n"
      "       visualloc bench sweep [--seeds N] [--first S] [--duration S] [--models any|pinhole|equidistant] [--images DIR]\n"
      "       visualloc bench survey [--scenario NAME | --random-world N [--survey-drive]] [--laps N] [--seed S] [--threads N] [--no-anchors]\n"
      "       visualloc bench calibration [--seeds N] [--first S] [--tag-noise PX] [--bootstrap N]\n";
  if (argc < 2) throw CliError(std::string("expects a benchmark: detect, localize, sweep, survey or calibration\n") + usage);
  const std::string what = argv[1];
  if (what == "--help" || what == "-h") {
    std::printf("%s", usage);
    return 0;
  }
  if (what == "detect") return runBenchDetect(argc - 1, argv + 1);
  if (what == "localize") return runBenchLocalize(argc - 1, argv + 1);
  if (what == "sweep") return runBenchSweep(argc - 1, argv + 1);
  if (what == "survey") return runBenchSurvey(argc - 1, argv + 1);
  if (what == "calibration") return runBenchCalibration(argc - 1, argv + 1);  // bench_calibration.cc
  throw CliError("unknown benchmark '" + what + "' (detect, localize, sweep, survey or calibration)");
}

}  // namespace visualloc::cli
