// fuzz_detector_seeds IMAGE CORNERS_TXT OUT_DIR: writes seeds for the
// detector fuzzer (the input format of detector_entry.cc) from a real image
// and its tags' corners (apriltag-test-images: "id, (x y), (x y), (x y), (x y)"
// a line, pixels): for the first tags, a crop around the tag (at most 120 px
// a side, resized if larger) in grey and BGR with various options and
// regions, and the whole image shrunk to 160 x 120. Exits 1 on bad input.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

void put16(std::vector<std::uint8_t>* out, int v) {
  out->push_back(static_cast<std::uint8_t>(v & 0xff));
  out->push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
}

// Header (detector_entry.cc) + the pixels, rows packed (stride = row).
bool writeSeed(const std::string& path, const cv::Mat& image, const cv::Rect& roi, int options) {
  std::vector<std::uint8_t> out;
  put16(&out, image.cols);
  put16(&out, image.rows);
  out.push_back(static_cast<std::uint8_t>(image.channels()));
  out.push_back(0);
  put16(&out, roi.x);
  put16(&out, roi.y);
  put16(&out, roi.width);
  put16(&out, roi.height);
  out.push_back(static_cast<std::uint8_t>(options));
  out.push_back(0);
  for (int r = 0; r < image.rows; ++r)
    out.insert(out.end(), image.ptr<std::uint8_t>(r), image.ptr<std::uint8_t>(r) + image.cols * image.channels());
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
  return static_cast<bool>(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: fuzz_detector_seeds IMAGE CORNERS_TXT OUT_DIR\n";
    return 1;
  }
  const cv::Mat bgr = cv::imread(argv[1], cv::IMREAD_COLOR);
  std::ifstream txt(argv[2]);
  if (bgr.empty() || !txt) {
    std::cerr << "fuzz_detector_seeds: cannot read " << argv[1] << " or " << argv[2] << "\n";
    return 1;
  }
  const std::string out_dir = argv[3];
  const std::string stem = std::string(argv[1]).substr(std::string(argv[1]).rfind('/') + 1);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  bool ok = true;
  std::string line;
  for (int n = 0; n < 3 && std::getline(txt, line); ++n) {
    double xs[4], ys[4];
    int id = 0;
    if (std::sscanf(line.c_str(), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &id, &xs[0], &ys[0],
                    &xs[1], &ys[1], &xs[2], &ys[2], &xs[3], &ys[3]) != 9)
      break;
    double x0 = xs[0], x1 = xs[0], y0 = ys[0], y1 = ys[0];
    for (int k = 1; k < 4; ++k) {
      x0 = std::min(x0, xs[k]), x1 = std::max(x1, xs[k]);
      y0 = std::min(y0, ys[k]), y1 = std::max(y1, ys[k]);
    }
    const int side = std::max(24, static_cast<int>(2.5 * std::max(x1 - x0, y1 - y0)));
    cv::Rect crop(static_cast<int>((x0 + x1 - side) / 2), static_cast<int>((y0 + y1 - side) / 2), side, side);
    crop &= cv::Rect(0, 0, bgr.cols, bgr.rows);
    if (crop.width < 8 || crop.height < 8) continue;
    const double scale = std::min(1.0, 120.0 / std::max(crop.width, crop.height));
    cv::Mat g, c;
    cv::resize(grey(crop), g, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::resize(bgr(crop), c, cv::Size(), scale, scale, cv::INTER_AREA);
    const std::string base = out_dir + "/" + stem + "_tag" + std::to_string(n);
    const cv::Rect centre(g.cols / 4, g.rows / 4, g.cols / 2, g.rows / 2);
    ok = writeSeed(base + "_grey", g, cv::Rect(0, 0, g.cols, g.rows), 0) && ok;
    ok = writeSeed(base + "_grey_roi_blur", g, centre, 4) && ok;
    ok = writeSeed(base + "_bgr_dec2_roi", c, centre, 1) && ok;
    ok = writeSeed(base + "_bgr_dec15_two_families", c, cv::Rect(-5, -5, c.cols + 10, c.rows + 10), 2 | 8) && ok;
  }
  cv::Mat small;
  cv::resize(grey, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  ok = writeSeed(out_dir + "/" + stem + "_whole_grey", small, cv::Rect(0, 0, 160, 120), 16) && ok;
  if (!ok) std::cerr << "fuzz_detector_seeds: cannot write into " << out_dir << "\n";
  return ok ? 0 : 1;
}
