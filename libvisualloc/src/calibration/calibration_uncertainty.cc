// The honest uncertainty of the extrinsics (CalibrationOptions,
// bootstrap_replicates; rig.yaml intrinsics_sigma): a frame-block bootstrap
// and the propagation of the intrinsics' uncertainty, both by re-solving the
// calibration problem from its solution (calibrator.h).
//
// Why frames as blocks: the residuals of one frame share its blur, lighting,
// rolling-shutter skew and the error of the frame's pose, so they are not
// independent, and the solver's (J^T J)^-1 counts a frame's 40 corners as 40
// independent measurements. Frames, on the other hand, are nearly
// independent of each other; drawing whole frames keeps the correlation in
// each draw, and the spread of the re-solved extrinsics shows it.
//
// Offsets are (t - t0 [m], Log(R R0^T) [rad]) of T_base_camera against the
// solution: the translation in the base frame, the rotation about the base
// axes, as every covariance of the calibration (core/covariance.h).
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "calibration/calibrator.h"

namespace visualloc::calib {

namespace {

constexpr double kReplicateTolerance = 1e-6;  // Ceres function_tolerance of a re-solve from the solution
constexpr int kReplicateMaxIterations = 30;   // a re-solve starts near its optimum

Eigen::Matrix<double, 6, 1> offsetOf(const Pose3& T, const Pose3& T0) {
  Eigen::Matrix<double, 6, 1> d;
  d.head<3>() = T.translation() - T0.translation();
  const Eigen::AngleAxisd aa(T.linear() * T0.linear().transpose());
  d.tail<3>() = aa.angle() * aa.axis();
  return d;
}

}  // namespace

bool Calibrator::resolveOffsets(const ProblemConfig& config, const std::vector<int>& active,
                                std::vector<Eigen::Matrix<double, 6, 1>>* offsets,
                                std::vector<Eigen::VectorXd>* intrinsics_offsets) {
  const State saved = state_;
  bool ok = false;
  {
    CalibrationProblem problem(config, obs_, active, &state_);
    const SolveReport report = problem.solve();
    ok = report.usable;
    offsets->assign(rig_.cameras.size(), Eigen::Matrix<double, 6, 1>::Zero());
    for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
      if (!problem.cameraEstimated(static_cast<int>(c))) continue;
      (*offsets)[c] = offsetOf(fromQuatPose(state_.cameras[c]), fromQuatPose(saved.cameras[c]));
      ok = ok && (*offsets)[c].allFinite();
    }
    if (intrinsics_offsets != nullptr) {
      intrinsics_offsets->assign(rig_.cameras.size(), Eigen::VectorXd());
      for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
        if (!problem.intrinsicsEstimated(static_cast<int>(c))) continue;
        const Eigen::Map<const Eigen::VectorXd> now(state_.intrinsics[c].data(), kIntrinsicsBlock);
        const Eigen::Map<const Eigen::VectorXd> was(saved.intrinsics[c].data(), kIntrinsicsBlock);
        (*intrinsics_offsets)[c] = now - was;
        ok = ok && (*intrinsics_offsets)[c].allFinite();
      }
    }
  }
  state_ = saved;
  return ok;
}

bool Calibrator::bootstrapCovariance(const FrameSelection& sel, std::vector<Cov6>* out) {
  const int n_rep = options_.bootstrap_replicates;
  if (n_rep <= 0) return false;
  std::vector<int> frames;  // used frames, the blocks drawn
  for (std::size_t f = 0; f < state_.frames.size(); ++f)
    if (sel.frame_used[f]) frames.push_back(static_cast<int>(f));
  if (frames.size() < 2) return false;
  std::vector<bool> linked(state_.frames.size(), false);
  for (const OdometryLink& l : sel.links) linked[l.frame_i] = linked[l.frame_j] = true;

  ProblemConfig config = problemConfig("bootstrap", true, sel.links, planar_, kReplicateTolerance, 0.0);
  config.progress = nullptr;  // the replicates report as a whole, below
  config.max_iterations = std::min(config.max_iterations, kReplicateMaxIterations);
  const std::size_t n_cameras = rig_.cameras.size();
  std::vector<std::vector<Eigen::Matrix<double, 6, 1>>> samples;
  std::vector<std::vector<Eigen::VectorXd>> intrinsics_samples;  // --refine-intrinsics
  for (int b = 0; b < n_rep; ++b) {
    std::mt19937_64 rng(options_.bootstrap_seed + static_cast<unsigned long long>(b));
    // rng() % n, not std::uniform_int_distribution: the same draws with any
    // standard library (the modulo bias is < n / 2^64)
    std::vector<int> count(state_.frames.size(), 0);
    for (std::size_t k = 0; k < frames.size(); ++k) ++count[frames[rng() % frames.size()]];
    config.observation_count.assign(obs_.size(), 0);
    config.extra_frames.clear();
    std::vector<int> active;
    for (int oi : sel.active) {
      const int n = count[obs_[oi].frame];
      config.observation_count[oi] = n;
      if (n > 0) active.push_back(oi);
    }
    for (int f : frames)
      if (count[f] == 0 && linked[f]) config.extra_frames.push_back(f);
    std::vector<Eigen::Matrix<double, 6, 1>> offsets;
    std::vector<Eigen::VectorXd> intrinsics_offsets;
    if (resolveOffsets(config, active, &offsets, &intrinsics_offsets)) {
      samples.push_back(offsets);
      intrinsics_samples.push_back(intrinsics_offsets);
    } else {
      ++result_.bootstrap_replicates_failed;
    }
  }
  result_.bootstrap_replicates_used = static_cast<int>(samples.size());
  {
    std::ostringstream msg;
    msg << "bootstrap: " << samples.size() << " of " << n_rep << " replicates (frames drawn with replacement) re-solved";
    say(msg.str());
  }
  if (2 * static_cast<int>(samples.size()) < n_rep || samples.size() < 3) {
    result_.warnings.push_back("bootstrap: only " + std::to_string(samples.size()) + " of " + std::to_string(n_rep) +
                               " replicates could be re-solved: the standard deviations are the solver's alone");
    return false;
  }
  out->assign(n_cameras, Cov6::Zero());
  for (std::size_t c = 0; c < n_cameras; ++c) {
    Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
    for (const auto& s : samples) mean += s[c];
    mean /= static_cast<double>(samples.size());
    Cov6& C = (*out)[c];
    for (const auto& s : samples) C += (s[c] - mean) * (s[c] - mean).transpose();
    C /= static_cast<double>(samples.size() - 1);
  }
  // The same spread for the refined intrinsics blocks.
  bootstrap_intrinsics_cov_.assign(n_cameras, Eigen::MatrixXd());
  for (std::size_t c = 0; c < n_cameras; ++c) {
    if (intrinsics_samples.front()[c].size() == 0) continue;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(kIntrinsicsBlock);
    for (const auto& s : intrinsics_samples) mean += s[c];
    mean /= static_cast<double>(intrinsics_samples.size());
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(kIntrinsicsBlock, kIntrinsicsBlock);
    for (const auto& s : intrinsics_samples) C += (s[c] - mean) * (s[c] - mean).transpose();
    bootstrap_intrinsics_cov_[c] = C / static_cast<double>(intrinsics_samples.size() - 1);
  }
  return true;
}

bool Calibrator::intrinsicsCovariance(const FrameSelection& sel, std::vector<Cov6>* out) {
  bool any = false;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c)
    for (double s : rig_.cameras[c].intrinsics_sigma)
      any = any || (s > 0.0 && !(c < refine_intrinsics_.size() && refine_intrinsics_[c]));
  if (!any) return false;
  out->assign(rig_.cameras.size(), Cov6::Zero());
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    // Intrinsics estimated (--refine-intrinsics): their uncertainty is in the
    // solve's covariance and the bootstrap; moving the rig's start does nothing.
    if (c < refine_intrinsics_.size() && refine_intrinsics_[c]) continue;
    const std::vector<double>& sigma = rig_.cameras[c].intrinsics_sigma;
    for (std::size_t k = 0; k < sigma.size(); ++k) {
      if (!(sigma[k] > 0.0)) continue;
      // Linear propagation with independent intrinsics errors: the offset of
      // the solution when intrinsic k moves by its sigma is one column of
      // the Jacobian times sigma; the covariance is the sum of their squares.
      Rig moved = rig_;
      moved.cameras[c].model = perturbIntrinsic(rig_.cameras[c].model, static_cast<int>(k), sigma[k]);
      ProblemConfig config = problemConfig("intrinsics", true, sel.links, planar_, kReplicateTolerance, 0.0);
      config.rig = &moved;
      config.progress = nullptr;
      config.max_iterations = std::min(config.max_iterations, kReplicateMaxIterations);
      std::vector<Eigen::Matrix<double, 6, 1>> offsets;
      if (!resolveOffsets(config, sel.active, &offsets)) {
        result_.warnings.push_back("camera " + rig_.cameras[c].name + ": the re-solve with intrinsic " +
                                   std::to_string(k) + " moved by its sigma failed: its uncertainty is left out");
        continue;
      }
      ++result_.intrinsics_perturbed;
      for (std::size_t e = 0; e < rig_.cameras.size(); ++e) (*out)[e] += offsets[e] * offsets[e].transpose();
    }
  }
  say("intrinsics: " + std::to_string(result_.intrinsics_perturbed) +
      " intrinsic parameters' sigma propagated into the extrinsics");
  return true;
}

}  // namespace visualloc::calib
