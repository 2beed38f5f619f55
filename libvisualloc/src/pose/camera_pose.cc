#include "visualloc/pose/camera_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/ceres_compat.h"
#include "visualloc/pose/tag_pose.h"

namespace visualloc {
namespace {

// r = pi(R(q) * P_map + t) - u: one corner, 2 residuals; parameters the
// Eigen-layout quaternion q = [x, y, z, w] and t of T_camera_map.
struct CornerReprojectionCost {
  CornerReprojectionCost(const CameraModel* camera, const Eigen::Vector3d& p_map, const Eigen::Vector2d& u)
      : camera_(camera), p_map_(p_map), u_(u) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    const Eigen::Map<const Eigen::Quaternion<T>> R(q);
    const Eigen::Matrix<T, 3, 1> p = R * p_map_.cast<T>() + Eigen::Map<const Eigen::Matrix<T, 3, 1>>(t);
    if (!camera_->canProjectT(p.data())) return false;  // outside the model's domain: reject the step
    T px[2];
    camera_->projectT(p.data(), px);
    r[0] = px[0] - T(u_.x());
    r[1] = px[1] - T(u_.y());
    return true;
  }

  static ceres::CostFunction* Create(const CameraModel* camera, const Eigen::Vector3d& p_map,
                                     const Eigen::Vector2d& u) {
    return new ceres::AutoDiffCostFunction<CornerReprojectionCost, 2, 4, 3>(
        new CornerReprojectionCost(camera, p_map, u));
  }

  const CameraModel* camera_;
  const Eigen::Vector3d p_map_;
  const Eigen::Vector2d u_;
};

struct MappedObservation {
  int index;  // into the caller's observations
  const MapTag* tag;
  std::array<Eigen::Vector3d, 4> corners_map;
};

// RMS [px] of one tag under T_map_camera; +inf if a corner is behind.
double tagRms(const CameraModel& camera, const Pose3& T_camera_map, const MappedObservation& m,
              const TagCornersPx& corners_px) {
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector2d px;
    if (!camera.project(T_camera_map * m.corners_map[k], &px)) return std::numeric_limits<double>::infinity();
    sum += (px - corners_px[k]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

// Minimises the pixel error of the given tags' corners over T_camera_map,
// from T_camera_map's value; `loss_scale_px` of a Cauchy (robust = true) or
// Huber loss. Returns false if Ceres finds no usable solution. Tags with a
// corner behind the camera at the start are left out.
bool refine(const CameraModel& camera, const std::vector<MappedObservation>& mapped,
            const std::vector<CameraTagObservation>& observations, const std::vector<int>& subset, bool robust,
            const CameraPoseOptions& options, Pose3* T_camera_map) {
  Eigen::Quaterniond q(T_camera_map->linear());
  q.normalize();
  Eigen::Vector3d t = T_camera_map->translation();
  ceres::Problem problem;
  int blocks = 0;
  for (int j : subset) {
    const auto& m = mapped[j];
    bool in_front = true;
    for (const auto& p : m.corners_map) in_front = in_front && camera.canProject((*T_camera_map) * p);
    if (!in_front) continue;
    for (int k = 0; k < 4; ++k) {
      ceres::LossFunction* loss = robust ? static_cast<ceres::LossFunction*>(new ceres::CauchyLoss(options.huber_px))
                                         : new ceres::HuberLoss(options.huber_px);
      problem.AddResidualBlock(
          CornerReprojectionCost::Create(&camera, m.corners_map[k], observations[m.index].corners_px[k]), loss,
          q.coeffs().data(), t.data());
      ++blocks;
    }
  }
  if (blocks == 0) return false;
  ceres_compat::setEigenQuaternion(&problem, q.coeffs().data());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  T_camera_map->linear() = q.normalized().toRotationMatrix();
  T_camera_map->translation() = t;
  return T_camera_map->matrix().allFinite();
}

}  // namespace

CameraPoseResult solveCameraPose(const CameraModel& camera, const TagMap& map,
                                 const std::vector<CameraTagObservation>& observations,
                                 const CameraPoseOptions& options) {
  CameraPoseResult result;
  std::vector<MappedObservation> mapped;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const MapTag* tag = map.find(observations[i].family, observations[i].tag_id);
    if (!tag) continue;
    MappedObservation m{static_cast<int>(i), tag, {}};
    for (int k = 0; k < 4; ++k) m.corners_map[k] = tag->T_map_tag * tagCornerInTag(k, tag->size_m);
    mapped.push_back(m);
  }
  if (mapped.empty()) return result;
  std::vector<int> all(mapped.size());
  for (std::size_t j = 0; j < mapped.size(); ++j) all[j] = static_cast<int>(j);

  // Consensus: every IPPE candidate of every tag, refined over all tags with
  // a redescending loss; the one that most tags agree with (their RMS below
  // max_tag_rms_px), then with the lowest error among them, wins.
  std::size_t best_inliers = 0;
  double best_error = std::numeric_limits<double>::infinity();
  Pose3 best_T = Pose3::Identity();
  std::vector<int> best_set;
  for (const auto& m : mapped) {
    for (const auto& cand : solveTagPoseCandidates(camera, observations[m.index].corners_px, m.tag->size_m)) {
      Pose3 T_camera_map = cand.T_camera_tag * m.tag->T_map_tag.inverse();
      if (!refine(camera, mapped, observations, all, true, options, &T_camera_map)) continue;
      std::vector<int> inliers;
      double error = 0.0;
      for (int j : all) {
        const double e = tagRms(camera, T_camera_map, mapped[j], observations[mapped[j].index].corners_px);
        if (e < options.max_tag_rms_px) {
          inliers.push_back(j);
          error += e * e;
        }
      }
      if (inliers.size() > best_inliers || (inliers.size() == best_inliers && error < best_error)) {
        best_inliers = inliers.size();
        best_error = error;
        best_T = T_camera_map;
        best_set = inliers;
      }
    }
  }
  if (best_set.empty()) return result;

  // The final solve over the agreeing tags only.
  Pose3 T_camera_map = best_T;
  if (!refine(camera, mapped, observations, best_set, false, options, &T_camera_map)) return result;
  double sum = 0.0;
  for (int j : best_set) {
    const double e = tagRms(camera, T_camera_map, mapped[j], observations[mapped[j].index].corners_px);
    sum += e * e;
    result.used.push_back(mapped[j].index);
  }
  result.rms_px = std::sqrt(sum / best_set.size());
  if (!std::isfinite(result.rms_px)) {
    result.used.clear();
    return result;
  }
  result.T_map_camera = T_camera_map.inverse();
  result.tags_used = static_cast<int>(result.used.size());
  result.valid = true;
  return result;
}

}  // namespace visualloc
