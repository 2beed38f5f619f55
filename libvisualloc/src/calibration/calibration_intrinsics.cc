// --refine-intrinsics (calibration_intrinsics.h): coverage and the choice of
// what to estimate before solving (Calibrator::prepareIntrinsics), the
// figures after (Calibrator::fillIntrinsics).
//
// Why coverage: a focal length is seen in how the image of a known geometry
// scales across the image, the principal point in where the distortion is
// centred, each distortion term in how straight lines bend at the radius
// where it acts (k1 ~ r^3, k2 ~ r^5, k3 ~ r^7). A drive whose tags never
// reach the image's corners leaves k2 / k3 free to take any value there,
// and what they then do outside the seen part is wrong: those terms are held
// at the rig's values. A drive that sees tags in a fifth of the image only
// cannot separate the focal length from the distance to the tags: refused.
// So is one whose corners do not surround the principal point (the half of
// the image left or right of it, or above or below it, nearly empty): cx is
// seen in the symmetry of the radial distortion left and right of it, cy
// above and below, and with one side missing a shift of the centre trades
// off against the distortion terms (euroc-stereo-grid, whose tags stay in
// the image's left half: forced, cy moves 3 px at 16 of its sigma, and f
// by 5 px depending on whether k3 is free).
#include "calibration/calibration_intrinsics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "calibration/calibrator.h"
#include "visualloc/core/error.h"

namespace visualloc::calib {

std::vector<std::string> intrinsicNames(DistortionModel model) {
  std::vector<std::string> n = {"fx", "fy", "cx", "cy"};
  if (model == DistortionModel::kPlumbBob) n.insert(n.end(), {"k1", "k2", "p1", "p2", "k3"});
  if (model == DistortionModel::kEquidistant) n.insert(n.end(), {"k1", "k2", "k3", "k4"});
  return n;
}

const char* halfName(int h) {
  static const char* kNames[4] = {"left", "right", "top", "bottom"};
  return kNames[h];
}

IntrinsicsCoverage measureCoverage(const Rig& rig, const TagMap& map, const State& state,
                                   const std::vector<Observation>& obs, const std::vector<int>& active, int c) {
  IntrinsicsCoverage cov;
  const CameraModel& model = rig.cameras[c].model;
  const CameraIntrinsics& k = model.intrinsics();
  const double half_diag = 0.5 * std::hypot(k.width_px, k.height_px);
  std::vector<bool> cell(kCoverageCellsX * kCoverageCellsY, false);
  cov.depth_min_m = std::numeric_limits<double>::infinity();
  for (int oi : active) {
    const Observation& o = obs[oi];
    if (o.camera != c) continue;
    ++cov.sightings;
    for (const Eigen::Vector2d& p : o.corners_px) {
      const int cx = std::clamp(static_cast<int>(p.x() / k.width_px * kCoverageCellsX), 0, kCoverageCellsX - 1);
      const int cy = std::clamp(static_cast<int>(p.y() / k.height_px * kCoverageCellsY), 0, kCoverageCellsY - 1);
      cell[cy * kCoverageCellsX + cx] = true;
      cov.half[p.x() > k.cx ? 1 : 0] += 1.0;
      cov.half[p.y() > k.cy ? 3 : 2] += 1.0;
      cov.radius_fraction = std::max(cov.radius_fraction, std::hypot(p.x() - k.cx, p.y() - k.cy) / half_diag);
    }
    // Depth and viewing angle of the tag at the start (frame pose, extrinsics).
    const Pose3 T_camera_map =
        (fromFramePose(state.frames[o.frame].pose) * fromQuatPose(state.cameras[c])).inverse();
    const Pose3 T_camera_tag = T_camera_map * fromQuatPose(state.tags[o.tag]);
    const Eigen::Vector3d centre = T_camera_tag.translation();
    cov.depth_min_m = std::min(cov.depth_min_m, centre.z());
    cov.depth_max_m = std::max(cov.depth_max_m, centre.z());
    const double cosine = std::clamp(-centre.normalized().dot(T_camera_tag.linear().col(2)), -1.0, 1.0);
    cov.max_view_angle_rad = std::max(cov.max_view_angle_rad, std::acos(cosine));
  }
  if (cov.sightings == 0) cov.depth_min_m = 0.0;
  for (double& h : cov.half) h /= std::max(1, 4 * cov.sightings);
  cov.cell_fraction = static_cast<double>(std::count(cell.begin(), cell.end(), true)) / cell.size();
  (void)map;
  return cov;
}

std::vector<int> heldDistortionTerms(DistortionModel model, const IntrinsicsCoverage& coverage,
                                     const CalibrationOptions& o) {
  std::vector<int> held;
  const double r = coverage.radius_fraction;
  if (model == DistortionModel::kPlumbBob) {  // 4 k1, 5 k2, 6 p1, 7 p2, 8 k3
    if (r < o.intrinsics_radius_k1) held.push_back(4);
    if (r < o.intrinsics_radius_k2) held.push_back(5);
    if (coverage.cell_fraction < o.intrinsics_warn_cells) held.insert(held.end(), {6, 7});
    if (r < o.intrinsics_radius_k3) held.push_back(8);
  } else if (model == DistortionModel::kEquidistant) {  // 4 k1, 5 k2, 6 k3, 7 k4
    if (r < o.intrinsics_radius_k1) held.push_back(4);
    if (r < o.intrinsics_radius_k2) held.push_back(5);
    if (r < o.intrinsics_radius_k3) held.insert(held.end(), {6, 7});
  }
  return held;
}

double pixelEffect(DistortionModel model, int i, double delta, double focal_px, double r_n) {
  if (i == 0 || i == 1) return std::abs(delta) * r_n;  // u = fx * xd + cx
  if (i == 2 || i == 3) return std::abs(delta);
  const double th = model == DistortionModel::kEquidistant ? std::atan(r_n) : r_n;
  if (model == DistortionModel::kPlumbBob) {
    if (i == 6 || i == 7) return std::abs(delta) * focal_px * 3.0 * r_n * r_n;  // tangential, ~3 p r^2 at most
    const int power = i == 4 ? 3 : i == 5 ? 5 : 7;                               // k1 r^3, k2 r^5, k3 r^7
    return std::abs(delta) * focal_px * std::pow(r_n, power);
  }
  return std::abs(delta) * focal_px * std::pow(th, 2 * (i - 4) + 3);  // theta_d: k_j theta^(2j+1)
}

IntrinsicsCovariance computeIntrinsicsCovariance(CalibrationProblem* problem, State* state, int num_threads) {
  IntrinsicsCovariance out;
  const std::size_t n = state->cameras.size();
  out.intrinsics.assign(n, Eigen::MatrixXd());
  out.with_translation.assign(n, Eigen::MatrixXd());
  out.translation.assign(n, Eigen::Matrix3d::Zero());
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t c = 0; c < n; ++c) {
    if (!problem->intrinsicsEstimated(static_cast<int>(c))) continue;
    const double* x = state->intrinsics[c].data();
    blocks.emplace_back(x, x);
    if (problem->cameraEstimated(static_cast<int>(c))) {
      blocks.emplace_back(x, state->cameras[c].t);
      blocks.emplace_back(state->cameras[c].t, state->cameras[c].t);
    }
  }
  if (blocks.empty()) return out;
  ceres::Covariance::Options options;
  options.num_threads = std::max(1, num_threads);
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  if (!covariance.Compute(blocks, &problem->problem())) return out;
  for (std::size_t c = 0; c < n; ++c) {
    if (!problem->intrinsicsEstimated(static_cast<int>(c))) continue;
    const double* x = state->intrinsics[c].data();
    Eigen::Matrix<double, kIntrinsicsBlock, kIntrinsicsBlock, Eigen::RowMajor> xx;
    covariance.GetCovarianceBlock(x, x, xx.data());  // ambient: held values 0
    out.intrinsics[c] = xx;
    if (problem->cameraEstimated(static_cast<int>(c))) {
      Eigen::Matrix<double, kIntrinsicsBlock, 3, Eigen::RowMajor> xt;
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> tt;
      covariance.GetCovarianceBlock(x, state->cameras[c].t, xt.data());
      covariance.GetCovarianceBlock(state->cameras[c].t, state->cameras[c].t, tt.data());
      out.with_translation[c] = xt;
      out.translation[c] = tt;
    }
  }
  out.computed = true;
  return out;
}

void Calibrator::prepareIntrinsics(const FrameSelection& sel) {
  state_.intrinsics.assign(rig_.cameras.size(), {});
  intrinsics_held_.assign(rig_.cameras.size(), {});
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    if (!refine_intrinsics_[c]) continue;
    const RigCamera& cam = rig_.cameras[c];
    const CameraIntrinsics& k = cam.model.intrinsics();
    const IntrinsicsCoverage cov = measureCoverage(rig_, map_, state_, obs_, sel.active, static_cast<int>(c));
    IntrinsicsCalibration ic;
    ic.camera = cam.name;
    ic.sightings = cov.sightings;
    ic.cell_fraction = cov.cell_fraction;
    ic.radius_fraction = cov.radius_fraction;
    ic.depth_min_m = cov.depth_min_m;
    ic.depth_max_m = cov.depth_max_m;
    ic.max_view_angle_deg = cov.max_view_angle_rad * 180.0 / M_PI;
    ic.min_half_fraction = *std::min_element(cov.half, cov.half + 4);
    ic.names = intrinsicNames(k.model);
    ic.initial.assign(ic.names.size(), 0.0);
    CameraModel::packIntrinsics(k, ic.initial.data());
    ic.value = ic.initial;
    ic.held.assign(ic.names.size(), false);
    std::ostringstream what;
    what.precision(2);
    what << std::fixed << cov.sightings << " sightings, corners in " << cov.cell_fraction * 100.0 << " % of the "
         << kCoverageCellsX << "x" << kCoverageCellsY << " image cells, out to " << cov.radius_fraction * 100.0
         << " % of the half-diagonal, tags " << cov.depth_min_m << " .. " << cov.depth_max_m << " m deep, seen up to "
         << ic.max_view_angle_deg << " deg off their normal";
    const std::string record =
        "record the tags passing through every part of the image (drive past them so that they cross the whole "
        "field of view, near the corners too) from near and far, and at an angle";
    const int emptiest = static_cast<int>(std::min_element(cov.half, cov.half + 4) - cov.half);
    const bool too_little =
        cov.sightings < options_.intrinsics_min_sightings || cov.cell_fraction < options_.intrinsics_min_cells;
    if (too_little || cov.half[emptiest] < options_.intrinsics_min_half) {
      std::ostringstream msg;
      msg.precision(2);
      msg << std::fixed << "camera " << cam.name << ": --refine-intrinsics REFUSED, ";
      if (too_little)
        msg << "the drive shows too little of the image (" << what.str() << "; the floor is "
            << options_.intrinsics_min_sightings << " sightings and " << options_.intrinsics_min_cells * 100.0
            << " % of the cells)";
      else
        msg << "the corners do not surround the principal point: the " << halfName(emptiest)
            << " half of the image about (cx, cy) holds " << cov.half[emptiest] * 100.0 << " % of them (floor "
            << options_.intrinsics_min_half * 100.0 << " %), so the centre trades off against the distortion ("
            << what.str() << ")";
      msg << ": its intrinsics are held at rig.yaml's; " << record;
      ic.refused_reason = msg.str();
      result_.warnings.push_back(msg.str());
      refine_intrinsics_[c] = false;
      result_.intrinsics.push_back(ic);
      continue;
    }
    ic.refined = true;
    say("camera " + cam.name + " intrinsics: " + what.str());
    if (cov.cell_fraction < options_.intrinsics_warn_cells)
      result_.warnings.push_back("camera " + cam.name + ": --refine-intrinsics with little of the image seen (" +
                                 what.str() + "): the intrinsics may be poorly determined; " + record);
    if (cov.depth_max_m < 1.5 * cov.depth_min_m && cov.max_view_angle_rad < 20.0 * M_PI / 180.0)
      result_.warnings.push_back("camera " + cam.name +
                                 ": the tags are seen at one distance and face-on only: the focal length trades "
                                 "off against the distance to them; record them from nearer and farther and at an "
                                 "angle");
    intrinsics_held_[c] = heldDistortionTerms(k.model, cov, options_);
    std::string held_names;
    for (int i : intrinsics_held_[c]) {
      ic.held[i] = true;
      held_names += (held_names.empty() ? "" : ", ") + ic.names[i];
    }
    if (!held_names.empty())
      result_.warnings.push_back("camera " + cam.name + ": distortion " + held_names +
                                 " held at rig.yaml's values (the corners reach " +
                                 std::to_string(static_cast<int>(cov.radius_fraction * 100.0)) +
                                 " % of the half-diagonal, too little of the image to determine them)");
    state_.intrinsics[c].assign(kIntrinsicsBlock, 0.0);
    CameraModel::packIntrinsics(k, state_.intrinsics[c].data());
    result_.intrinsics.push_back(ic);
  }
}

void Calibrator::fillIntrinsics(const IntrinsicsCovariance& cov, bool has_bootstrap,
                                const std::vector<Eigen::MatrixXd>& bootstrap_cov) {
  for (IntrinsicsCalibration& ic : result_.intrinsics) {
    if (!ic.refined) continue;
    const int c = rig_.indexOf(ic.camera);
    const std::size_t n = ic.names.size();
    const CameraIntrinsics& k0 = rig_.cameras[c].model.intrinsics();
    ic.value.assign(state_.intrinsics[c].begin(), state_.intrinsics[c].begin() + n);
    CameraIntrinsics k = k0;
    k.fx = ic.value[0];
    k.fy = ic.value[1];
    k.cx = ic.value[2];
    k.cy = ic.value[3];
    for (std::size_t i = 4; i < n; ++i) k.coefficients[i - 4] = ic.value[i];
    try {
      result_.rig.cameras[c].model = CameraModel(k);
    } catch (const InputError& e) {
      result_.errors.push_back("camera " + ic.camera + ": the refined intrinsics are not a usable camera (" +
                               e.what() + "): the solve diverged; check rig.yaml's intrinsics and model");
      continue;
    }
    if (!options_.compute_covariance) continue;
    if (!cov.computed || cov.intrinsics[c].size() == 0) {
      result_.warnings.push_back("camera " + ic.camera +
                                 ": the covariance of the refined intrinsics could not be computed (rank-deficient: "
                                 "the data do not determine them all); do not trust them");
      continue;
    }
    ic.has_stddev = true;
    ic.has_bootstrap = has_bootstrap && static_cast<std::size_t>(c) < bootstrap_cov.size() &&
                       bootstrap_cov[c].size() > 0;
    ic.stddev.assign(n, 0.0);
    ic.formal_stddev.assign(n, 0.0);
    ic.bootstrap_stddev.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      double var = std::max(0.0, cov.intrinsics[c](i, i));
      ic.formal_stddev[i] = std::sqrt(var);
      if (ic.has_bootstrap) {
        ic.bootstrap_stddev[i] = std::sqrt(std::max(0.0, bootstrap_cov[c](i, i)));
        var = std::max(var, bootstrap_cov[c](i, i));
      }
      ic.stddev[i] = ic.held[i] ? 0.0 : std::sqrt(var);
    }
    // Focal length against the camera's position along its optical axis.
    if (cov.with_translation[c].size() > 0) {
      const Eigen::Vector3d axis = fromQuatPose(state_.cameras[c]).linear().col(2);
      const double var_axis = axis.dot(cov.translation[c] * axis);
      for (int i = 0; i < 2; ++i) {
        const double denom = std::sqrt(std::max(0.0, cov.intrinsics[c](i, i)) * std::max(0.0, var_axis));
        const double corr = denom > 0.0 ? cov.with_translation[c].row(i).dot(axis) / denom : 0.0;
        (i == 0 ? ic.fx_depth_correlation : ic.fy_depth_correlation) = corr;
      }
      const double worst = std::max(std::abs(ic.fx_depth_correlation), std::abs(ic.fy_depth_correlation));
      if (worst > options_.intrinsics_warn_correlation) {
        std::ostringstream msg;
        msg.precision(3);
        msg << "camera " << ic.camera << ": focal length and the camera's position along its optical axis are "
            << "correlated " << worst << ": the data barely separate them (a focal length error moves the camera "
            << "along its axis); record the tags from nearer and farther and at an angle";
        result_.warnings.push_back(msg.str());
      }
    }
    // Parameters the data do not determine: their std moves a pixel at the
    // largest radius seen by more than the bound.
    const double f = 0.5 * (k.fx + k.fy);
    const double r_n = ic.radius_fraction * 0.5 * std::hypot(k.width_px, k.height_px) / f;
    std::string weak;
    for (std::size_t i = 0; i < n; ++i) {
      if (ic.held[i]) continue;
      const double effect = pixelEffect(k.model, static_cast<int>(i), ic.stddev[i], f, r_n);
      if (effect > options_.intrinsics_undetermined_px) {
        std::ostringstream w;
        w.precision(2);
        w << ic.names[i] << " (std moves a pixel " << effect << " px)";
        weak += (weak.empty() ? "" : ", ") + w.str();
      }
    }
    if (!weak.empty())
      result_.warnings.push_back("camera " + ic.camera + ": intrinsics not determined by these data: " + weak +
                                 "; record the tags across the whole image, near and far, or drop "
                                 "--refine-intrinsics for this camera");
    // The output rig carries the honest std (what a later calibration
    // propagates); a held value keeps rig.yaml's sigma, if it gave one.
    const std::vector<double>& given = rig_.cameras[c].intrinsics_sigma;
    std::vector<double> sigma = ic.stddev;
    for (std::size_t i = 0; i < n; ++i)
      if (ic.held[i]) sigma[i] = i < given.size() ? given[i] : 0.0;
    result_.rig.cameras[c].intrinsics_sigma = sigma;
  }
}

}  // namespace visualloc::calib
