#include "visualloc/eval/trajectory_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

// Colours (BGR), chosen to stay apart for colour-blind readers.
const cv::Scalar kWall(70, 70, 70), kColumn(150, 150, 150), kTag(180, 110, 0);
const cv::Scalar kTruth(20, 20, 20), kOdometry(0, 140, 255), kEstimate(200, 40, 200), kJump(0, 0, 220);
const cv::Scalar kText(30, 30, 30), kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

struct Frame {  // map metres -> page pixels
  double x0 = 0, y1 = 0, scale = 1;
  int left = 0, top = 0;
  cv::Point px(double x, double y) const {
    return cv::Point(static_cast<int>(std::lround(left + (x - x0) * scale)),
                     static_cast<int>(std::lround(top + (y1 - y) * scale)));
  }
  cv::Point px(const Eigen::Vector3d& p) const { return px(p.x(), p.y()); }
};

void text(cv::Mat& img, const std::string& s, cv::Point at, double size, const cv::Scalar& c, int thick = 1) {
  cv::putText(img, s, at, kFont, size, c, thick, cv::LINE_AA);
}

void polyline(cv::Mat& img, const Frame& f, const std::vector<StampedPose>& poses, const cv::Scalar& c, int thick,
              double max_step_m = 1e300) {
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const Eigen::Vector3d a = poses[i - 1].pose.translation(), b = poses[i].pose.translation();
    if ((a - b).head<2>().norm() > max_step_m) continue;  // a jump: no line across it
    cv::line(img, f.px(a), f.px(b), c, thick, cv::LINE_AA);
  }
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// Position error over time, below the map.
void drawErrorStrip(cv::Mat& img, cv::Rect area, const TrajectoryPlotInput& in, TimeNs t0) {
  cv::rectangle(img, area, kGrid, 1);
  double t_max = 1.0, e_max = 0.2;
  auto scan = [&](const TrajectoryMetrics* m) {
    if (!m) return;
    for (const auto& e : m->errors) {
      t_max = std::max(t_max, nsToSeconds(e.stamp_ns - t0));
      e_max = std::max(e_max, e.position_m);
    }
  };
  scan(in.metrics);
  scan(in.odometry_metrics);
  e_max = std::min(e_max * 1.05, 20.0);
  auto P = [&](double t, double e) {
    return cv::Point(area.x + static_cast<int>(area.width * t / t_max),
                     area.y + area.height - static_cast<int>(area.height * std::min(e, e_max) / e_max));
  };
  // Axes: a few round ticks.
  const double steps[] = {0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10};
  double step = 10;
  for (double s : steps)
    if (e_max / s <= 5) {
      step = s;
      break;
    }
  for (double e = 0; e <= e_max; e += step) {
    cv::line(img, P(0, e), P(t_max, e), kGrid, 1);
    text(img, fmt(e < 1 ? "%.2f m" : "%.0f m", e), P(0, e) + cv::Point(-70, 5), 0.45, kText);
  }
  const double t_step = t_max > 200 ? 50 : t_max > 60 ? 20 : t_max > 20 ? 5 : 1;
  for (double t = 0; t <= t_max; t += t_step)
    text(img, fmt("%.0f s", t), P(t, 0) + cv::Point(-12, 18), 0.45, kText);
  if (in.metrics && 0.1 <= e_max) {
    for (double t = 0; t < t_max; t += t_max / 120)  // dashed: the 10 cm convergence line
      cv::line(img, P(t, 0.1), P(std::min(t_max, t + t_max / 240), 0.1), kJump, 1);
  }
  auto curve = [&](const TrajectoryMetrics* m, const cv::Scalar& c) {
    if (!m) return;
    for (std::size_t i = 1; i < m->errors.size(); ++i)
      cv::line(img, P(nsToSeconds(m->errors[i - 1].stamp_ns - t0), m->errors[i - 1].position_m),
               P(nsToSeconds(m->errors[i].stamp_ns - t0), m->errors[i].position_m), c, 1, cv::LINE_AA);
  };
  curve(in.odometry_metrics, kOdometry);
  curve(in.metrics, kEstimate);
  text(img, "position error over time", cv::Point(area.x + 8, area.y + 20), 0.55, kText);
}

}  // namespace

void writeTrajectoryPlot(const std::string& path, const TrajectoryPlotInput& in) {
  // Extent: the building, else every path.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto grow = [&](double x, double y) {
    lo = lo.cwiseMin(Eigen::Vector2d(x, y));
    hi = hi.cwiseMax(Eigen::Vector2d(x, y));
  };
  if (in.world)
    for (const auto& w : in.world->walls()) {
      grow(w.from.x(), w.from.y());
      grow(w.to.x(), w.to.y());
    }
  if (in.map)
    for (const auto& t : in.map->tags()) grow(t.T_map_tag.translation().x(), t.T_map_tag.translation().y());
  for (const auto& p : in.truth) grow(p.pose.translation().x(), p.pose.translation().y());
  if (!(lo.x() <= hi.x())) {
    for (const auto* list : {&in.estimates, &in.odometry})
      for (const auto& p : *list) grow(p.pose.translation().x(), p.pose.translation().y());
  }
  if (!(lo.x() <= hi.x())) throw InputError(path, 0, "", "nothing to plot");
  const double margin_m = 1.5;
  lo -= Eigen::Vector2d(margin_m, margin_m);
  hi += Eigen::Vector2d(margin_m, margin_m);
  const int width = 1600, header = 100, strip = in.metrics ? 230 : 0;
  Frame f;
  f.left = 20;
  f.top = 0;  // drawn into `view`, a part of the page: paths leaving the building are clipped
  f.x0 = lo.x();
  f.y1 = hi.y();
  f.scale = (width - 40) / std::max(hi.x() - lo.x(), 1.0);
  const int map_h = static_cast<int>(std::ceil((hi.y() - lo.y()) * f.scale));
  cv::Mat img(header + map_h + strip + 20, width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat view = img(cv::Rect(0, header, width, map_h));

  // Building.
  if (in.world) {
    for (const auto& c : in.world->columns()) {
      const cv::Point a = f.px(c.center.x() - c.size_m.x() / 2, c.center.y() + c.size_m.y() / 2);
      const cv::Point b = f.px(c.center.x() + c.size_m.x() / 2, c.center.y() - c.size_m.y() / 2);
      cv::rectangle(view, a, b, kColumn, cv::FILLED);
    }
    for (const auto& w : in.world->walls())
      cv::line(view, f.px(w.from.x(), w.from.y()), f.px(w.to.x(), w.to.y()), kWall, 4, cv::LINE_AA);
  }
  if (in.map)
    for (const auto& t : in.map->tags()) {
      const Eigen::Vector3d p = t.T_map_tag.translation();
      const Eigen::Vector3d n = t.T_map_tag.linear().col(2);  // the tag's face normal
      const Eigen::Vector3d x = t.T_map_tag.linear().col(0) * 0.5 * std::max(t.size_m, 0.3);
      cv::line(view, f.px(p - x), f.px(p + x), kTag, 3, cv::LINE_AA);
      cv::line(view, f.px(p), f.px(p + 0.5 * n), kTag, 1, cv::LINE_AA);
    }

  // Paths.
  polyline(view, f, in.odometry, kOdometry, 2);
  polyline(view, f, in.truth, kTruth, 2, 0.5);
  for (const auto& e : in.estimates) cv::circle(view, f.px(e.pose.translation()), 2, kEstimate, cv::FILLED, cv::LINE_AA);
  if (!in.truth.empty()) {
    cv::circle(view, f.px(in.truth.front().pose.translation()), 7, kTruth, 2, cv::LINE_AA);
    text(view, "start", f.px(in.truth.front().pose.translation()) + cv::Point(10, -8), 0.5, kTruth);
  }
  if (in.metrics && in.metrics->jump_ns) {
    if (const auto T = interpolatePoses(in.truth, *in.metrics->jump_ns)) {
      const cv::Point c = f.px(T->translation());
      cv::drawMarker(view, c, kJump, cv::MARKER_TILTED_CROSS, 18, 3, cv::LINE_AA);
      text(view, "jump (" + in.metrics->jump_source + ")", c + cv::Point(12, 18), 0.5, kJump);
    }
  }

  // Legend (under the title) and scale bar (bottom left of the map).
  struct Entry {
    std::string label;
    cv::Scalar colour;
    bool dots;
  };
  std::vector<Entry> legend{{"ground truth", kTruth, false}};
  if (!in.odometry.empty()) legend.push_back({"odometry alone (aligned at start)", kOdometry, false});
  if (!in.estimates.empty()) legend.push_back({"estimates", kEstimate, true});
  if (in.map) legend.push_back({"tags (face, normal)", kTag, false});
  if (in.world) legend.push_back({"walls, columns", kWall, false});
  int lx = 20;  // one row under the figures
  for (const Entry& e : legend) {
    const cv::Point at(lx, header - 14);
    if (e.dots)
      for (int k = 0; k < 5; ++k) cv::circle(img, at + cv::Point(4 + 8 * k, -5), 2, e.colour, cv::FILLED);
    else
      cv::line(img, at + cv::Point(0, -5), at + cv::Point(40, -5), e.colour, 3, cv::LINE_AA);
    text(img, e.label, at + cv::Point(50, 0), 0.5, kText);
    int base = 0;
    lx += 50 + cv::getTextSize(e.label, kFont, 0.5, 1, &base).width + 30;
  }
  const double bar_m = (hi.x() - lo.x()) > 30 ? 5.0 : (hi.x() - lo.x()) > 6 ? 1.0 : 0.5;
  const cv::Point s0(f.left + 20, header + map_h - 20), s1 = s0 + cv::Point(static_cast<int>(bar_m * f.scale), 0);
  cv::rectangle(img, cv::Rect(s0.x - 8, s0.y - 32, s1.x - s0.x + 16, 44), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::line(img, s0, s1, kText, 3);
  cv::line(img, s0 + cv::Point(0, -6), s0 + cv::Point(0, 6), kText, 2);
  cv::line(img, s1 + cv::Point(0, -6), s1 + cv::Point(0, 6), kText, 2);
  text(img, fmt(bar_m >= 1 ? "%.0f m" : "%.1f m", bar_m), s0 + cv::Point(0, -12), 0.55, kText);

  // Header: title and figures.
  text(img, in.title.empty() ? std::string("trajectory, top view") : in.title, cv::Point(20, 28), 0.75, kText, 2);
  if (in.metrics) {
    std::string line = "estimates: position RMSE " + fmt("%.3f m", in.metrics->pos_rmse_m) + ", max " +
                       fmt("%.3f m", in.metrics->pos_max_m) + ", yaw RMSE " + fmt("%.2f deg", in.metrics->yaw_rmse_deg) +
                       ", n " + std::to_string(in.metrics->n);
    if (in.metrics->jump_ns)
      line += in.metrics->converge_s ? ", converged in " + fmt("%.1f s", *in.metrics->converge_s) : ", did not converge";
    if (in.odometry_metrics) line += "   |   odometry alone: RMSE " + fmt("%.2f m", in.odometry_metrics->pos_rmse_m) +
                                     ", max " + fmt("%.2f m", in.odometry_metrics->pos_max_m);
    text(img, line, cv::Point(20, 56), 0.5, kText);
    const TimeNs t0 = in.truth.empty() ? in.metrics->errors.front().stamp_ns : in.truth.front().stamp_ns;
    drawErrorStrip(img, cv::Rect(90, header + map_h + 20, width - 110, strip - 40), in, t0);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw InputError(path, 0, "", "PNG encoding failed");
  writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace visualloc
