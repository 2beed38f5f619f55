#include "debug_image.h"

#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace visualloc_ros {
namespace {

cv::Point toCv(const Eigen::Vector2d& p) {
  // Pixel centres are at integer coordinates (doc/formats.md); cv::Point rounds.
  return cv::Point(cvRound(p.x()), cvRound(p.y()));
}

}  // namespace

void drawDetections(const visualloc::ImageReport& report, const visualloc::CameraModel& camera,
                    const visualloc::TagMap& map, double axis_fraction, cv::Mat* bgr) {
  const cv::Scalar kGreen(0, 200, 0), kRed(0, 0, 230), kBlue(230, 0, 0), kYellow(0, 220, 220);
  for (const visualloc::TagReport& tag : report.tags) {
    const cv::Scalar color = tag.accepted ? kGreen : kRed;
    for (int k = 0; k < 4; ++k) {
      cv::line(*bgr, toCv(tag.corners_px[k]), toCv(tag.corners_px[(k + 1) % 4]), color, 2, cv::LINE_AA);
    }
    cv::circle(*bgr, toCv(tag.corners_px[0]), 4, kYellow, -1, cv::LINE_AA);  // corner 0: bottom-left

    const visualloc::MapTag* mapped = map.find(tag.family, tag.id);
    const double size_m = mapped ? mapped->size_m : map.default_size_m;
    const double length_m = axis_fraction * size_m;
    Eigen::Vector2d origin, tip;
    const Eigen::Vector3d o_cam = tag.T_camera_tag * Eigen::Vector3d::Zero();
    // A tag without a pose has T_camera_tag = identity: its origin does not
    // project (z = 0) and no axes are drawn.
    if (camera.project(o_cam, &origin)) {
      const cv::Scalar axis_color[3] = {kRed, kGreen, kBlue};
      for (int a = 0; a < 3; ++a) {
        const Eigen::Vector3d end = tag.T_camera_tag * (length_m * Eigen::Vector3d::Unit(a));
        if (camera.project(end, &tip)) cv::line(*bgr, toCv(origin), toCv(tip), axis_color[a], 2, cv::LINE_AA);
      }
    }
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& c : tag.corners_px) centre += 0.25 * c;
    char label[96];
    std::snprintf(label, sizeof(label), "%d%s%s", tag.id, tag.accepted ? "" : " ",
                  tag.accepted ? "" : tag.reasonText().c_str());
    cv::putText(*bgr, label, toCv(centre) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5, color, 2, cv::LINE_AA);
  }
  char status[128];
  std::snprintf(status, sizeof(status), "%zu tags  %s", report.tags.size(), report.outcomeText().c_str());
  cv::putText(*bgr, status, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, kYellow, 2, cv::LINE_AA);
}

}  // namespace visualloc_ros
