// Bad images (issue 9): empty, not an image, truncated, 1x1, 16-bit, grey +
// alpha, 4 channels (and 2 channels through ImageView), a 20000 x 20000 header, a real 9000 x 9000 PNG. Made here, in
// VISUALLOC_TEST_TMP (nothing big is committed), and fed to the image loader,
// TagDetector::detect, Localizer::addImage, `visualloc detect` and
// `visualloc localize` on a dataset of images: each gives a clear error
// naming the image, or a reported rejection, never a crash, a hang or
// gigabytes of memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "detection/synthetic_tag_image.h"
#include "io/image_file.h"
#include "testing/cli_runner.h"
#include "testing/synthetic_scene.h"
#include "visualloc/core/error.h"
#include "visualloc/detection/tag_detector.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/yaml_files.h"
#include "visualloc/localizer/localizer.h"

namespace visualloc {
namespace {

namespace fs = std::filesystem;
using io_internal::ImageRead;
using io_internal::readImageFile;

const std::string kTmp = std::string(VISUALLOC_TEST_TMP) + "/bad_images";

std::string tmp(const std::string& name) {
  fs::create_directories(kTmp);
  return kTmp + "/" + name;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// CRC-32 of PNG chunks (ISO 3309, as zlib's crc32).
std::uint32_t crc32(const std::string& data) {
  std::uint32_t c = 0xffffffffu;
  for (const unsigned char b : data) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

std::string be32(std::uint32_t v) {
  return {char(v >> 24), char((v >> 16) & 0xff), char((v >> 8) & 0xff), char(v & 0xff)};
}

std::string chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// A PNG of a signature, an IHDR of w x h 8-bit grey, and IEND: no pixel data.
std::string headerOnlyPng(std::uint32_t w, std::uint32_t h) {
  const std::string ihdr = be32(w) + be32(h) + std::string("\x08\x00\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IEND", "");
}

// A w x h 8-bit grey + alpha PNG (colour type 4, two samples a pixel),
// deflate "stored" blocks (no compression), so no zlib is needed here.
std::string greyAlphaPng(std::uint32_t w, std::uint32_t h) {
  std::string raw;
  for (std::uint32_t y = 0; y < h; ++y) {
    raw += '\0';  // filter: none
    for (std::uint32_t x = 0; x < w; ++x) raw += std::string{char(100), char(255)};
  }
  std::string z = "\x78\x01";
  for (std::size_t at = 0; at < raw.size(); at += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z += char(at + n == raw.size() ? 1 : 0);
    z += {char(n & 0xff), char(n >> 8), char(~n & 0xff), char((~n >> 8) & 0xff)};
    z += raw.substr(at, n);
  }
  std::uint32_t a = 1, b = 0;  // Adler-32
  for (const unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  z += be32((b << 16) | a);
  const std::string ihdr = be32(w) + be32(h) + std::string("\x08\x04\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", z) + chunk("IEND", "");
}

// A 640x480 grey image with tag36h11 id 3 in front of testCamera (no distortion matters here).
cv::Mat tagImage() {
  synthetic::SyntheticTag tag;
  tag.id = 3;
  tag.T_camera_tag = makePose(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Quaterniond(0, 1, 0, 0));
  return synthetic::renderTags(testing::testCamera(), {tag});
}

struct BadImage {
  std::string name, says;  // file name; what the loader's error says
};

// Writes the bad image files; returns them with what the error must say.
std::vector<BadImage> writeBadImages() {
  static bool written = false;  // once per run: the 9000 x 9000 PNG takes a while
  const std::vector<BadImage> images = {{"empty.png", "cannot read the image"},
                                        {"text.png", "cannot read the image"},
                                        {"truncated.png", "cannot read the image"},
                                        {"header_only_640x480.png", "cannot read the image"},
                                        {"header_only_20000x20000.png", "20000x20000 pixels is larger than"},
                                        {"huge_9000x9000.png", "9000x9000 pixels is larger than"},
                                        {"a_folder.png", "is a folder"},
                                        {"no_such_file.png", "not found"}};
  if (written) return images;
  written = true;
  writeBytes(tmp("empty.png"), "");
  writeBytes(tmp("text.png"), "this is not an image\n");
  std::vector<unsigned char> png;
  cv::imencode(".png", tagImage(), png);
  writeBytes(tmp("truncated.png"), std::string(png.begin(), png.begin() + png.size() / 2));
  writeBytes(tmp("header_only_640x480.png"), headerOnlyPng(640, 480));
  writeBytes(tmp("header_only_20000x20000.png"), headerOnlyPng(20000, 20000));
  cv::imwrite(tmp("one_pixel.png"), cv::Mat(1, 1, CV_8UC1, cv::Scalar(7)));
  cv::Mat deep;
  tagImage().convertTo(deep, CV_16UC1, 16.0);  // a 12-bit camera stored in 16 bits
  cv::imwrite(tmp("sixteen_bit.png"), deep);
  cv::Mat bgra;
  cv::cvtColor(tagImage(), bgra, cv::COLOR_GRAY2BGRA);
  cv::imwrite(tmp("four_channel.png"), bgra);
  writeBytes(tmp("grey_alpha.png"), greyAlphaPng(64, 48));
  cv::imwrite(tmp("huge_9000x9000.png"), cv::Mat(9000, 9000, CV_8UC1, cv::Scalar(0)));
  fs::create_directories(tmp("a_folder.png"));
  return images;
}

void expectLoadError(const std::string& path, ImageRead mode, const std::string& says) {
  try {
    const cv::Mat m = readImageFile(path, mode);
    ADD_FAILURE() << path << ": read as " << m.cols << "x" << m.rows << " with " << m.channels() << " channels";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what() << "\n  lacks: " << says;
  }
}

TEST(BadImages, TheLoaderNamesTheFileAndTheProblem) {
  for (const BadImage& b : writeBadImages()) {
    expectLoadError(tmp(b.name), ImageRead::kStrict, b.says);
    expectLoadError(tmp(b.name), ImageRead::kGrey, b.says);
  }
  expectLoadError(tmp("sixteen_bit.png"), ImageRead::kStrict, "16-bit");
}

// An alpha channel (screenshots, ViSP's benchmark images) is dropped, not
// refused: BGRA reads as BGR with the same colours, grey + alpha (which
// OpenCV decodes as BGRA) as its grey value in every channel, and as grey
// for detection.
TEST(BadImages, AnAlphaChannelIsDropped) {
  writeBadImages();
  const cv::Mat bgra = readImageFile(tmp("four_channel.png"), ImageRead::kStrict);
  EXPECT_EQ(bgra.type(), CV_8UC3);
  cv::Mat expected;
  cv::cvtColor(tagImage(), expected, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::norm(bgra, expected, cv::NORM_INF), 0.0);
  const cv::Mat ga_strict = readImageFile(tmp("grey_alpha.png"), ImageRead::kStrict);
  ASSERT_TRUE(ga_strict.type() == CV_8UC3 || ga_strict.type() == CV_8UC1) << ga_strict.channels() << " channels";
  EXPECT_EQ(ga_strict.cols, 64);
  EXPECT_EQ(ga_strict.rows, 48);
  for (int c = 0; c < ga_strict.channels(); ++c) EXPECT_EQ(ga_strict.ptr<std::uint8_t>(10)[10 * ga_strict.channels() + c], 100);
  const cv::Mat ga = readImageFile(tmp("grey_alpha.png"), ImageRead::kGrey);
  EXPECT_EQ(ga.type(), CV_8UC1);
  EXPECT_EQ(ga.cols, 64);
  EXPECT_EQ(ga.at<std::uint8_t>(10, 10), 100);
}

// For detection, 16-bit grey and BGRA become 8-bit grey that still shows the
// tag: the 12-bit range is stretched, not cut to its top 8 bits (which would
// leave a black image and no tag, silently).
TEST(BadImages, SixteenBitAndBgraAreConvertedAndTheTagIsStillFound) {
  writeBadImages();
  const TagDetector detector;
  for (const char* name : {"sixteen_bit.png", "four_channel.png"}) {
    const cv::Mat grey = readImageFile(tmp(name), ImageRead::kGrey);
    ASSERT_EQ(grey.type(), CV_8UC1) << name;
    const ImageView view{grey.cols, grey.rows, 1, static_cast<int>(grey.step[0]), grey.data};
    const auto dets = detector.detect(view);
    ASSERT_EQ(dets.size(), 1u) << name;
    EXPECT_EQ(dets[0].id, 3) << name;
  }
}

void expectDetectError(const ImageView& view, const std::string& says) {
  const TagDetector detector;
  try {
    detector.detect(view);
    ADD_FAILURE() << "detected in a bad image (" << says << ")";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what() << "\n  lacks: " << says;
  }
}

TEST(BadImages, TheDetectorAndTheLocalizerRefuseThemAndCarryOn) {
  std::vector<std::uint8_t> pixels(640 * 480 * 4, 128);
  expectDetectError(ImageView{0, 0, 1, 0, nullptr}, "empty image");
  expectDetectError(ImageView{640, 480, 1, 640, nullptr}, "empty image");
  expectDetectError(ImageView{1, 1, 1, 1, pixels.data()}, "smaller than the 8x8");
  expectDetectError(ImageView{640, 480, 2, 1280, pixels.data()}, "got 2 channels");
  expectDetectError(ImageView{640, 480, 4, 2560, pixels.data()}, "got 4 channels");
  expectDetectError(ImageView{640, 480, 1, 100, pixels.data()}, "row stride 100 bytes is shorter");
  // The size is refused before a pixel is read: the view's memory is small.
  expectDetectError(ImageView{20000, 20000, 1, 20000, pixels.data()}, "larger than the 8192x8192");

  // The localizer reports each bad image, counts it, and still uses the good one after them.
  TagMap map;
  map.frame_id = "map";
  map.default_family = "tag36h11";
  map.default_size_m = 0.2;
  Rig rig = testing::testRig();
  Localizer localizer(map, rig, LocalizerOptions{});
  const cv::Mat good = tagImage();
  const std::vector<std::pair<ImageView, std::string>> bad = {
      {ImageView{640, 480, 1, 640, nullptr}, "empty image"},
      {ImageView{1, 1, 1, 1, pixels.data()}, "image is 1x1"},
      {ImageView{640, 480, 2, 1280, pixels.data()}, "2 channels"},
      {ImageView{640, 480, 4, 2560, pixels.data()}, "4 channels"},
      {ImageView{20000, 20000, 1, 20000, pixels.data()}, "image is 20000x20000"},
  };
  for (const auto& [view, says] : bad) {
    const ImageReport r = localizer.addImage(1000, 0, view);
    EXPECT_TRUE(r.bad_image) << says;
    EXPECT_FALSE(r.measured) << says;
    EXPECT_NE(r.outcomeText().find(says), std::string::npos) << r.outcomeText() << "\n  lacks: " << says;
  }
  EXPECT_EQ(localizer.status().images_rejected, static_cast<long>(bad.size()));
  const ImageReport ok =
      localizer.addImage(2000, 0, ImageView{good.cols, good.rows, 1, static_cast<int>(good.step[0]), good.data});
  EXPECT_FALSE(ok.bad_image) << ok.outcomeText();
  ASSERT_EQ(ok.tags.size(), 1u) << ok.outcomeText();
  EXPECT_EQ(ok.tags[0].id, 3);
}

TEST(BadImages, VisuallocDetectSaysWhichImageAndWhyAndGoesOn) {
  std::vector<BadImage> images = writeBadImages();
  images.push_back({"sixteen_bit.png", "16-bit"});
  images.push_back({"one_pixel.png", "smaller than the 8x8"});
  cv::imwrite(tmp("good.png"), tagImage());
  for (const BadImage& b : images) {
    const testing::ToolRun r = testing::runTool({"detect", tmp(b.name), tmp("good.png")}, tmp("detect_run"), 60.0);
    EXPECT_TRUE(r.exitedWith(1)) << b.name << ": " << r.describe() << "\n" << r.err;
    EXPECT_NE(r.err.find(tmp(b.name)), std::string::npos) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.name << ": " << r.err << "\n  lacks: " << b.says;
    EXPECT_NE(r.out.find(",tag36h11,3,"), std::string::npos) << b.name << ": the good image after it: " << r.out;
  }
  // With an alpha channel: read, and the tag found, as in the same image without it.
  for (const char* name : {"four_channel.png", "grey_alpha.png"}) {
    const testing::ToolRun r = testing::runTool({"detect", tmp(name), tmp("good.png")}, tmp("detect_run"), 60.0);
    EXPECT_TRUE(r.exitedWith(0)) << name << ": " << r.describe() << "\n" << r.err;
    const std::size_t first = r.out.find(",tag36h11,3,");
    if (std::string(name) == "four_channel.png") {
      ASSERT_NE(first, std::string::npos) << r.out;
      EXPECT_NE(r.out.find(",tag36h11,3,", first + 1), std::string::npos) << "the tag in both images: " << r.out;
    } else {
      EXPECT_NE(first, std::string::npos) << "the good image after it: " << r.out;
    }
  }
}

// A dataset of images (frames.csv): an unreadable image stops localize with
// its path; a readable one of the wrong size is a reported rejection.
TEST(BadImages, VisuallocLocalizeOnImagesNamesTheImageOrReportsTheRejection) {
  writeBadImages();
  const std::string dir = tmp("dataset");
  fs::remove_all(dir);
  fs::create_directories(dir + "/images/left");
  TagMap map;
  map.frame_id = "map";
  map.default_family = "tag36h11";
  map.default_size_m = 0.2;
  saveTagMap(map, dir + "/map.yaml");
  Rig rig = testing::testRig();
  saveRig(rig, dir + "/rig.yaml");
  std::vector<StampedPose> odometry;
  for (int i = 0; i < 10; ++i) odometry.push_back({1000000000LL + i * 50000000LL, Pose3::Identity()});
  writePosesCsv(dir + "/odometry.csv", odometry);
  const std::string camera = rig.cameras[0].name;
  auto runWith = [&](const std::string& image) {
    fs::copy_file(tmp(image), dir + "/images/left/frame.png", fs::copy_options::overwrite_existing);
    writeFramesCsv(dir + "/frames.csv", {{1100000000LL, camera, "images/left/frame.png"}});
    fs::remove(dir + "/estimates.csv");
    return testing::runTool({"localize", dir, "--out", dir + "/estimates.csv"}, dir + "/run", 60.0);
  };
  for (const char* image : {"empty.png", "truncated.png", "header_only_20000x20000.png"}) {
    const testing::ToolRun r = runWith(image);
    EXPECT_TRUE(r.exitedWith(1)) << image << ": " << r.describe() << "\n" << r.err;
    EXPECT_NE(r.err.find(dir + "/images/left/frame.png"), std::string::npos) << image << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/estimates.csv")) << image;
  }
  const testing::ToolRun r = runWith("one_pixel.png");
  EXPECT_TRUE(r.exitedWith(0)) << r.describe() << "\n" << r.err;
  EXPECT_NE(r.out.find("warning: 1 images rejected as unusable (first: " + camera + " at 1100000000 ns: image is 1x1"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\"images_rejected\":1"), std::string::npos) << r.out;
  // A BGRA frame (alpha dropped) is used, not rejected.
  const testing::ToolRun rgba = runWith("four_channel.png");
  EXPECT_TRUE(rgba.exitedWith(0)) << rgba.describe() << "\n" << rgba.err;
  EXPECT_NE(rgba.out.find("\"images_rejected\":0"), std::string::npos) << rgba.out;
}

}  // namespace
}  // namespace visualloc
