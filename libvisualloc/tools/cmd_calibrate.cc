// visualloc calibrate DIR --out rig_refined.yaml [--fix CAMERA]... [--refine-map]
//   [--refine-intrinsics CAMERA[,CAMERA]]... [--loss huber|cauchy] [--report report.md] [--force] [options]
// Refines the camera extrinsics T_base_camera (and, with --refine-intrinsics,
// those cameras' intrinsics) from the dataset's sightings, map and odometry
// (calibration/extrinsic_calibration.h). Progress goes to
// stderr; the results to stdout, whose last line is one JSON object. The
// refined rig is written atomically; the dataset's own files never are.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "json_writer.h"
#include "output_guard.h"
#include "solver_args.h"
#include "visualloc/calibration/extrinsic_calibration.h"
#include "visualloc/calibration/split_half.h"
#include "visualloc/calibration/time_offset.h"
#include "visualloc/io/atomic_file.h"
#include "visualloc/io/csv_files.h"
#include "visualloc/io/dataset.h"
#include "visualloc/io/yaml_files.h"

namespace visualloc::cli {
namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string jsonArray(const double* v, int n, double scale) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.6g", v[i] * scale);
    s += (i ? "," : "") + std::string(std::isfinite(v[i]) ? buf : "null");
  }
  return s + "]";
}

void printResult(const CalibrationResult& r) {
  std::printf("\n%-10s %-10s %10s %10s %9s %9s %24s %27s %6s %6s\n", "camera", "status", "RMS before", "RMS after",
              "dpos[mm]", "drot[deg]", "std x/y/z [mm]", "std rot x/y/z [deg]", "used", "rej");
  for (const CameraCalibration& c : r.cameras) {
    const char* status = c.fixed ? "fixed" : (c.observable ? "estimated" : "WEAK");
    char stdpos[64] = "-", stdrot[64] = "-";
    if (c.has_stddev) {
      std::snprintf(stdpos, sizeof(stdpos), "%.2f/%.2f/%.2f", c.stddev[0] * 1e3, c.stddev[1] * 1e3, c.stddev[2] * 1e3);
      std::snprintf(stdrot, sizeof(stdrot), "%.4f/%.4f/%.4f", c.stddev[3] * kDeg, c.stddev[4] * kDeg,
                    c.stddev[5] * kDeg);
    }
    std::printf("%-10s %-10s %10.3f %10.3f %9.2f %9.3f %24s %27s %6d %6d\n", c.name.c_str(), status, c.rms_before_px,
                c.rms_after_px, c.dpos_m * 1e3, c.drot_rad * kDeg, stdpos, stdrot, c.sightings_used,
                c.sightings_rejected);
  }
  for (const CameraCalibration& c : r.cameras) {
    if (!c.has_stddev) continue;
    std::printf("%-10s std (honest, above) from: formal %.2f/%.2f/%.2f mm %.4f/%.4f/%.4f deg", c.name.c_str(),
                c.formal_stddev[0] * 1e3, c.formal_stddev[1] * 1e3, c.formal_stddev[2] * 1e3,
                c.formal_stddev[3] * kDeg, c.formal_stddev[4] * kDeg, c.formal_stddev[5] * kDeg);
    if (c.has_bootstrap)
      std::printf("; bootstrap %.2f/%.2f/%.2f mm %.4f/%.4f/%.4f deg", c.bootstrap_stddev[0] * 1e3,
                  c.bootstrap_stddev[1] * 1e3, c.bootstrap_stddev[2] * 1e3, c.bootstrap_stddev[3] * kDeg,
                  c.bootstrap_stddev[4] * kDeg, c.bootstrap_stddev[5] * kDeg);
    if (c.has_intrinsics)
      std::printf("; intrinsics %.2f/%.2f/%.2f mm %.4f/%.4f/%.4f deg", c.intrinsics_stddev[0] * 1e3,
                  c.intrinsics_stddev[1] * 1e3, c.intrinsics_stddev[2] * 1e3, c.intrinsics_stddev[3] * kDeg,
                  c.intrinsics_stddev[4] * kDeg, c.intrinsics_stddev[5] * kDeg);
    std::printf("\n");
  }
  bool any_stddev = false, any_intrinsics = false;
  for (const CameraCalibration& c : r.cameras) {
    any_stddev = any_stddev || c.has_stddev;
    any_intrinsics = any_intrinsics || c.has_intrinsics;
  }
  if (any_stddev && !any_intrinsics)
    std::printf("note: the standard deviations leave out the intrinsics' own error (rig.yaml gives no "
                "intrinsics_sigma); on real data it is often the largest part\n");
  std::printf("\nresidual RMS: %.3f px with the initial rig -> %.3f px (pixel noise estimate %.3f px)\n",
              r.rms_before_px, r.rms_after_px, r.pixel_sigma_px);
  std::printf("frames: %d in the log, %d used, %d dropped, %d constrain nothing\n", r.frames_total, r.frames_used,
              r.frames_dropped, r.frames_uninformative);
  std::printf("sightings: %d in the log, %d used, %d rejected, %d unused\n", r.sightings_total, r.sightings_used,
              r.sightings_rejected, r.sightings_unused);
  std::map<std::string, int> reasons;
  for (const RejectedSighting& s : r.rejected)
    ++reasons[s.reason.rfind("outlier", 0) == 0 ? "outlier (residual above the threshold)" : s.reason];
  for (const auto& [reason, n] : reasons) std::printf("  rejected %5d x %s\n", n, reason.c_str());
  if (r.odometry_links > 0)
    std::printf("odometry: %d increments; estimated scale %.4f, yaw drift %.5f rad/m, yaw scale %.4f\n",
                r.odometry_links, r.odometry_scale, r.odometry_yaw_drift_rad_per_m, r.odometry_yaw_scale);
  else
    std::printf("odometry: none used\n");
  if (r.odometry_links > 0) {
    const OdometryNoiseModel& n = r.odometry_noise;
    std::printf("odometry noise %s: distance %.4f m/sqrt(m) + %.4f m/sqrt(rad), heading %.5f rad/sqrt(rad) + "
                "%.5f rad/sqrt(m) (chi^2/dof of the noise as given: %.2f)\n",
                r.odometry_noise_estimated ? "estimate" : "(as given)", n.distance_m_per_sqrt_m,
                n.distance_m_per_sqrt_rad, n.heading_rad_per_sqrt_rad, n.heading_rad_per_sqrt_m,
                r.odometry_chi2_per_dof);
  }
  std::printf("planar prior: %s%s\n", r.planar_prior ? "on" : "off",
              r.map_anchor.empty() ? "" : ("; map refined, tag " + r.map_anchor + " held fixed").c_str());
  for (const std::string& w : r.warnings) std::printf("WARNING: %s\n", w.c_str());
  std::printf("solve time: %.2f s (%d Ceres iterations, %s)\n", r.solve_time_s, r.iterations,
              r.converged ? "converged" : "NOT converged");
}

void printIntrinsics(const CalibrationResult& r) {
  for (const IntrinsicsCalibration& ic : r.intrinsics) {
    std::printf("\nintrinsics %s: %s; %d sightings, corners in %.0f %% of the image cells, out to %.0f %% of the "
                "half-diagonal\n",
                ic.camera.c_str(), ic.refined ? "refined" : "REFUSED (held at rig.yaml's)", ic.sightings,
                ic.cell_fraction * 100.0, ic.radius_fraction * 100.0);
    if (!ic.refined) continue;
    std::printf("  %-4s %14s %14s %12s %12s\n", "", "rig.yaml", "refined", "change", "std");
    for (std::size_t i = 0; i < ic.names.size(); ++i) {
      char sd[32] = "n/a";
      if (ic.held[i]) std::snprintf(sd, sizeof(sd), "held");
      else if (ic.has_stddev) std::snprintf(sd, sizeof(sd), "%.4g", ic.stddev[i]);
      std::printf("  %-4s %14.6g %14.6g %12.4g %12s\n", ic.names[i].c_str(), ic.initial[i], ic.value[i],
                  ic.value[i] - ic.initial[i], sd);
    }
    if (ic.has_stddev)
      std::printf("  correlation of fx / fy with the position along the optical axis: %.3f / %.3f\n",
                  ic.fx_depth_correlation, ic.fy_depth_correlation);
  }
}

std::string intrinsicsJson(const CalibrationResult& r) {
  JsonObject j;
  for (const IntrinsicsCalibration& ic : r.intrinsics) {
    JsonObject cj;
    cj.add("refined", ic.refined)
        .add("sightings", ic.sightings)
        .add("cell_fraction", ic.cell_fraction)
        .add("radius_fraction", ic.radius_fraction);
    for (std::size_t i = 0; i < ic.names.size(); ++i) {
      cj.add(ic.names[i], ic.value[i]).add(ic.names[i] + "_initial", ic.initial[i]);
      if (ic.held[i]) cj.add(ic.names[i] + "_held", true);
      else if (ic.has_stddev) cj.add("std_" + ic.names[i], ic.stddev[i]).add("formal_std_" + ic.names[i], ic.formal_stddev[i]);
    }
    if (ic.has_stddev)
      cj.add("fx_depth_correlation", ic.fx_depth_correlation).add("fy_depth_correlation", ic.fy_depth_correlation);
    j.raw(ic.camera, cj.str());
  }
  return j.str();
}

void printSplitHalf(const SplitHalfCheck& h) {
  if (!h.available) {
    std::printf("split-half check: not available (%s)\n", h.message.c_str());
    return;
  }
  std::printf("split-half check (%d / %d frames): %s\n", h.frames_first, h.frames_second,
              h.passed ? "passed, the halves agree within 3 combined sigma" : "FAILED: the halves disagree");
  for (const SplitHalfCamera& c : h.cameras)
    std::printf("  %-10s second - first half: %.2f/%.2f/%.2f mm, %.4f/%.4f/%.4f deg; max %.2f sigma%s\n",
                c.name.c_str(), c.difference[0] * 1e3, c.difference[1] * 1e3, c.difference[2] * 1e3,
                c.difference[3] * kDeg, c.difference[4] * kDeg, c.difference[5] * kDeg, c.max_ratio,
                c.within ? "" : "  <-- outside");
}

std::string splitHalfJson(const SplitHalfCheck& h) {
  JsonObject j;
  j.add("available", h.available).add("passed", h.passed);
  if (!h.available) return j.add("message", h.message).str();
  JsonObject cams;
  for (const SplitHalfCamera& c : h.cameras) {
    JsonObject cj;
    cj.raw("diff_pos_mm", jsonArray(c.difference.data(), 3, 1e3))
        .raw("diff_rot_deg", jsonArray(c.difference.data() + 3, 3, kDeg))
        .raw("sigma_pos_mm", jsonArray(c.sigma.data(), 3, 1e3))
        .raw("sigma_rot_deg", jsonArray(c.sigma.data() + 3, 3, kDeg))
        .add("max_sigma_ratio", c.max_ratio)
        .add("within", c.within);
    cams.raw(c.name, cj.str());
  }
  return j.raw("cameras", cams.str()).str();
}

std::string offsetsJson(const Rig& rig, const TimeOffsetEstimate& e) {
  JsonObject j;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    JsonObject cj;
    cj.add("offset_s", e.offset_s[c]).add("estimated", static_cast<bool>(e.estimated[c]));
    if (std::isfinite(e.sigma_s[c])) cj.add("sigma_s", e.sigma_s[c]);
    j.raw(rig.cameras[c].name, cj.str());
  }
  return j.str();
}

std::string resultJson(const CalibrationResult& r, const std::string& out_path, const SplitHalfCheck* split,
                       const TimeOffsetEstimate* offsets = nullptr) {
  JsonObject cams;
  for (const CameraCalibration& c : r.cameras) {
    JsonObject j;
    j.add("fixed", c.fixed)
        .add("observable", c.observable)
        .add("dpos_mm", c.dpos_m * 1e3)
        .add("drot_deg", c.drot_rad * kDeg)
        .add("rms_before_px", c.rms_before_px)
        .add("rms_after_px", c.rms_after_px)
        .add("sightings_used", c.sightings_used)
        .add("sightings_rejected", c.sightings_rejected);
    if (c.has_stddev) {  // the honest figure, and the solver's alone
      j.raw("std_pos_mm", jsonArray(c.stddev.data(), 3, 1e3));
      j.raw("std_rot_deg", jsonArray(c.stddev.data() + 3, 3, kDeg));
      j.raw("formal_std_pos_mm", jsonArray(c.formal_stddev.data(), 3, 1e3));
      j.raw("formal_std_rot_deg", jsonArray(c.formal_stddev.data() + 3, 3, kDeg));
    }
    const Eigen::Vector3d t = c.T_base_camera.translation();
    const Eigen::Quaterniond q(c.T_base_camera.linear());
    const double pos[3] = {t.x(), t.y(), t.z()}, quat[4] = {q.x(), q.y(), q.z(), q.w()};
    j.raw("position", jsonArray(pos, 3, 1.0)).raw("orientation", jsonArray(quat, 4, 1.0));
    cams.raw(c.name, j.str());
  }
  JsonObject json;
  json.add("rms_before_px", r.rms_before_px)
      .add("rms_after_px", r.rms_after_px)
      .add("pixel_sigma_px", r.pixel_sigma_px)
      .raw("cameras", cams.str())
      .add("frames_total", r.frames_total)
      .add("frames_used", r.frames_used)
      .add("frames_dropped", r.frames_dropped)
      .add("frames_uninformative", r.frames_uninformative)
      .add("sightings_total", r.sightings_total)
      .add("sightings_used", r.sightings_used)
      .add("sightings_rejected", r.sightings_rejected)
      .add("sightings_unused", r.sightings_unused)
      .add("odometry_links", r.odometry_links);
  if (r.odometry_links > 0) {
    JsonObject noise;
    noise.add("distance_m_per_sqrt_m", r.odometry_noise.distance_m_per_sqrt_m)
        .add("distance_m_per_sqrt_rad", r.odometry_noise.distance_m_per_sqrt_rad)
        .add("heading_rad_per_sqrt_rad", r.odometry_noise.heading_rad_per_sqrt_rad)
        .add("heading_rad_per_sqrt_m", r.odometry_noise.heading_rad_per_sqrt_m)
        .add("estimated", r.odometry_noise_estimated)
        .add("chi2_per_dof_as_given", r.odometry_chi2_per_dof);
    json.raw("odometry_noise", noise.str());
  }
  json.add("bootstrap_replicates", r.bootstrap_replicates_used)
      .add("intrinsics_propagated", r.intrinsics_perturbed);
  if (!r.intrinsics.empty()) json.raw("intrinsics", intrinsicsJson(r));
  if (split != nullptr) json.raw("split_half", splitHalfJson(*split));
  if (offsets != nullptr) json.raw("time_offsets", offsetsJson(r.rig, *offsets));
  json.add("errors", static_cast<int>(r.errors.size()))
      .add("warnings", static_cast<int>(r.warnings.size()))
      .add("iterations", r.iterations)
      .add("converged", r.converged)
      .add("solve_time_s", r.solve_time_s)
      .add("out", out_path);
  return json.str();
}

}  // namespace

int runCalibrate(int argc, char** argv) {
  const Args args(
      "visualloc calibrate DIR --out rig_refined.yaml [--fix CAMERA]... [--refine-map] "
      "[--refine-intrinsics CAMERA[,CAMERA]]... [--loss huber|cauchy] [--report report.md] [--force] [options]",
      withSolverOptions({
          {"out", true, false, "the refined rig.yaml to write (never DIR/rig.yaml)", "FILE"},
          {"fix", true, true, "hold this camera at its rig.yaml extrinsics", "CAMERA"},
          {"refine-map", false, false, "also refine the tag poses (priors: the surveyed map)"},
          {"refine-intrinsics", true, true,
           "also estimate this camera's intrinsics (fx, fy, cx, cy, distortion; repeatable or a comma list)",
           "CAMERA"},
          {"map-out", true, false, "with --refine-map: the refined map.yaml to write", "FILE"},
          {"odom-sigma-per-sqrt-m", true, false,
           "odometry noise a1: distance, m per sqrt(m travelled) (default 0.01)", "X"},
          {"odom-sigma-m-per-sqrt-rad", true, false,
           "odometry noise a2: distance, m per sqrt(rad turned) (default 0.002)", "X"},
          {"odom-sigma-rad-per-sqrt-rad", true, false,
           "odometry noise a3: heading, rad per sqrt(rad turned) (default 0.0055)", "X"},
          {"odom-sigma-rad-per-sqrt-m", true, false,
           "odometry noise a4: heading, rad per sqrt(m travelled) (default 0.0009)", "X"},
          {"fixed-odom-noise", false, false, "weight the odometry with the four terms as given (no estimate)"},
          {"max-move-m", true, false, "a camera moved farther than this from rig.yaml is an error (default 0.5)", "M"},
          {"max-move-deg", true, false, "a camera turned more than this from rig.yaml is an error (default 30)",
           "DEG"},
          {"max-pixel-noise", true, false, "a corner noise estimate above this is an error, px (default 3)", "PX"},
          {"force-result", false, false, "write the result even when the solution failed a check (diverged)"},
          {"bootstrap", true, false,
           "frame-block bootstrap replicates for the honest standard deviations (default 30; 0: the solver's "
           "covariance alone)", "N"},
          {"bootstrap-seed", true, false, "seed of the bootstrap's draws (default 1)", "S"},
          {"no-split-half", false, false, "skip the split-half consistency check (two more calibrations)"},
          {"estimate-time-offset", false, false,
           "estimate each camera's time offset against the odometry (rig.yaml time_offset_s: true capture time = "
           "stamp + time_offset_s); needs odometry"},
          {"report", true, false, "write a markdown report", "FILE"},
          {"force", false, false, "replace existing output files"},
      }),
      argc, argv);
  if (args.help()) {
    std::printf("%s", args.helpText().c_str());
    std::printf(
        "Reads DIR/map.yaml, DIR/rig.yaml (the initial extrinsics), DIR/sightings.csv and, when present,\n"
        "DIR/odometry.csv. Without odometry, hold at least one camera fixed (--fix). With odometry and no\n"
        "camera fixed, turn on the spot in view of tags: that is what places base_link among the cameras\n"
        "sideways (README, \"Calibrating the camera extrinsics\"). Prints the residual\n"
        "RMS per camera before and after, the change and standard deviation of every extrinsic, the\n"
        "frames and sightings used and rejected, and warnings for degrees of freedom the data do not\n"
        "observe. The last line is one JSON object.\n"
        "\n"
        "Odometry noise: a random walk with four terms (core/odometry_noise.h, the model of the EKF and the\n"
        "simulator): an increment that drives d m and turns a rad has var(distance) = a1^2 d + a2^2 a and\n"
        "var(heading) = a3^2 a + a4^2 d (a4: heading error while driving straight, wheel slip and floor\n"
        "joints). The --odom-sigma-* values are a start: the calibration scales each term to what its\n"
        "odometry residuals over spans of 1 m and 4 m show, solves again and prints the estimate (use it for\n"
        "ekf/a_* in config/visualloc.yaml); --fixed-odom-noise trusts them instead.\n"
        "\n"
        "A solution that diverged is an error (exit 1, nothing written): residual RMS worse than with the\n"
        "initial rig, a corner noise estimate above --max-pixel-noise, or a camera moved beyond --max-move-m /\n"
        "--max-move-deg. The message says what to check; --force-result writes the result anyway.\n"
        "\n"
        "Standard deviations: the solver's covariance (the 'formal' figure) counts every corner as independent\n"
        "noise and is several times too small on real data, whose detector errors are correlated within a tag\n"
        "and a frame. The figure printed, warned on and written as std_pos_mm / std_rot_deg is the honest one:\n"
        "per DOF the larger of the formal and the frame-block bootstrap variance (--bootstrap N replicates,\n"
        "frames drawn with replacement, each re-solved), plus the intrinsics' uncertainty propagated when\n"
        "rig.yaml gives intrinsics_sigma (doc/formats.md); formal_std_* keep the solver's alone. The\n"
        "split-half check calibrates each half of the drive alone and says whether the two agree within\n"
        "3 combined sigma (--no-split-half skips it).\n"
        "\n"
        "Intrinsics (--refine-intrinsics CAMERA): that camera's fx, fy, cx, cy and distortion coefficients are\n"
        "estimated with the extrinsics, through the same pixel costs, so that a poor factory calibration shows\n"
        "instead of leaking into the extrinsics. Before solving, what the drive shows of the image is measured\n"
        "(corners in the cells of an 8x6 grid, how far out from the centre, on which sides of it, the tags'\n"
        "depths and angles). The camera's intrinsics are REFUSED (held, a warning says what to record) with\n"
        "under 30 sightings, corners in under 20 %% of the cells, or under 3 %% of the corners left, right,\n"
        "above or below (cx, cy) (the centre then trades off against the distortion); under 50 %% of the cells\n"
        "warns. Distortion terms the radius reached cannot determine are held at rig.yaml's values (k1 below\n"
        "40 %% of the half-diagonal, k2 60 %%, k3 (fisheye k3, k4) 85 %%; p1 p2 under 50 %% of the cells), and\n"
        "the report says so. After solving: each intrinsic's change and honest std (max of the solver's\n"
        "covariance and the bootstrap), the correlation of the focal length with the camera's position along\n"
        "its optical axis, and warnings for values the data do not determine. The refined intrinsics and their\n"
        "std (intrinsics_sigma) go into --out; a focal length changed by more than 20 %% (or a centre moved by\n"
        "20 %% of the width) is an error. Default: intrinsics constant, as rig.yaml gives them.\n");
    return 0;
  }
  if (args.positional().size() != 1) throw CliError("expects one dataset folder (see --help)");
  const std::string dir = args.positional()[0];
  if (!directoryExists(dir)) throw CliError("dataset folder " + dir + " does not exist");
  const std::string map_path = dir + "/map.yaml", rig_path = dir + "/rig.yaml";
  const std::string sightings_path = dir + "/sightings.csv", odometry_path = dir + "/odometry.csv";
  if (!fileExists(sightings_path))
    throw CliError(dir + " has no sightings.csv" +
                   std::string(fileExists(dir + "/frames.csv")
                                   ? " (it has images: write one with 'visualloc localize DIR --sightings-out FILE')"
                                   : ""));

  // Never an input (not even with --force), never each other, an existing
  // one only with --force; checked before the solve.
  OutputGuard outputs({map_path, rig_path, sightings_path, odometry_path}, args.has("force"));
  const std::string out_path = args.required("out");
  outputs.check("--out", out_path);
  if (args.has("report")) outputs.check("--report", args.get("report"));
  if (args.has("map-out") && !args.has("refine-map")) throw CliError("--map-out needs --refine-map");
  if (args.has("map-out")) outputs.check("--map-out", args.get("map-out"));

  CalibrationOptions opt;
  opt.fixed_cameras = args.all("fix");
  for (const std::string& list : args.all("refine-intrinsics")) {
    std::size_t begin = 0;
    while (begin <= list.size()) {
      const std::size_t end = std::min(list.find(',', begin), list.size());
      const std::string name = list.substr(begin, end - begin);
      if (name.empty()) throw CliError("--refine-intrinsics: empty camera name in '" + list + "'");
      opt.refine_intrinsics.push_back(name);
      begin = end + 1;
    }
  }
  opt.refine_map = args.has("refine-map");
  applySolverOptions(args, &opt);
  opt.odom_sigma_per_sqrt_m = args.getDouble("odom-sigma-per-sqrt-m", opt.odom_sigma_per_sqrt_m);
  opt.odom_sigma_m_per_sqrt_rad = args.getDouble("odom-sigma-m-per-sqrt-rad", opt.odom_sigma_m_per_sqrt_rad);
  opt.odom_sigma_rad_per_sqrt_rad = args.getDouble("odom-sigma-rad-per-sqrt-rad", opt.odom_sigma_rad_per_sqrt_rad);
  opt.odom_sigma_rad_per_sqrt_m = args.getDouble("odom-sigma-rad-per-sqrt-m", opt.odom_sigma_rad_per_sqrt_m);
  opt.estimate_odometry_noise = !args.has("fixed-odom-noise");
  opt.max_camera_move_m = args.getDouble("max-move-m", opt.max_camera_move_m);
  opt.max_camera_move_rad = args.getDouble("max-move-deg", opt.max_camera_move_rad * kDeg) / kDeg;
  opt.max_pixel_sigma_px = args.getDouble("max-pixel-noise", opt.max_pixel_sigma_px);
  opt.bootstrap_replicates = static_cast<int>(args.getInt("bootstrap", 30));
  if (opt.bootstrap_replicates < 0) throw CliError("--bootstrap must be >= 0");
  const long long seed = args.getInt("bootstrap-seed", 1);
  if (seed < 0) throw CliError("--bootstrap-seed must be >= 0");
  opt.bootstrap_seed = static_cast<unsigned long long>(seed);

  const TagMap map = loadTagMap(map_path);
  const Rig rig = loadRig(rig_path);
  for (const std::string& name : opt.refine_intrinsics) {
    if (rig.indexOf(name) >= 0) continue;
    std::string names;
    for (const auto& cam : rig.cameras) names += (names.empty() ? "" : ", ") + cam.name;
    throw CliError("--refine-intrinsics: camera '" + name + "' is not in " + rig_path + " (cameras: " + names + ")");
  }
  const std::vector<Sighting> sightings = readSightingsCsv(sightings_path);
  std::vector<StampedPose> odometry;
  if (!args.has("no-odometry") && fileExists(odometry_path)) {
    odometry = readPosesCsv(odometry_path);
    checkOdometryContinuity(odometry_path, odometry);
  }
  std::printf("visualloc calibrate %s: %zu tags, %zu cameras, %zu sightings, %s\n", dir.c_str(), map.size(),
              rig.cameras.size(), sightings.size(),
              odometry.empty() ? "no odometry" : (std::to_string(odometry.size()) + " odometry samples").c_str());
  std::fflush(stdout);

  Rig start = rig;
  TimeOffsetEstimate offsets;
  const bool with_offsets = args.has("estimate-time-offset");
  if (with_offsets) {
    if (odometry.empty()) throw CliError("--estimate-time-offset needs odometry (DIR/odometry.csv)");
    offsets = estimateTimeOffsets(map, rig, sightings, odometry, opt);
    std::printf("time offsets (true capture time = stamp + offset; %d calibrations):\n", offsets.evaluations);
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      start.cameras[c].time_offset_s = offsets.offset_s[c];
      std::printf("  %-10s %+8.2f ms  (sigma %.2f ms)%s\n", rig.cameras[c].name.c_str(), offsets.offset_s[c] * 1e3,
                  offsets.sigma_s[c] * 1e3, offsets.estimated[c] ? "" : "  NOT estimated");
    }
    for (const std::string& w : offsets.warnings) std::printf("WARNING: %s\n", w.c_str());
  }
  const CalibrationResult r = calibrateExtrinsics(map, start, sightings, odometry, opt);
  printResult(r);
  printIntrinsics(r);
  SplitHalfCheck split;
  const bool with_split = !args.has("no-split-half") && r.errors.empty();
  if (with_split) {
    split = splitHalfCheck(map, start, sightings, odometry, opt);
    printSplitHalf(split);
  }
  const SplitHalfCheck* split_ptr = with_split ? &split : nullptr;
  for (const std::string& e : r.errors) std::fprintf(stderr, "error: %s\n", e.c_str());
  if (!r.errors.empty() && !args.has("force-result")) {
    std::fprintf(stderr, "error: the calibration failed %zu check%s: nothing written (--force-result writes it)\n",
                 r.errors.size(), r.errors.size() == 1 ? "" : "s");
    std::printf("%s\n", resultJson(r, "", split_ptr, with_offsets ? &offsets : nullptr).c_str());
    return 1;
  }

  char header[256];
  std::snprintf(header, sizeof(header), "# refined by visualloc calibrate from %s: residual RMS %.3f -> %.3f px\n",
                dir.c_str(), r.rms_before_px, r.rms_after_px);
  std::string failed;
  for (const std::string& e : r.errors) failed += "# FAILED CHECK (written with --force-result): " + e + "\n";
  writeFileAtomically(out_path, header + failed + rigToYaml(r.rig));
  std::printf("wrote %s\n", out_path.c_str());
  if (opt.refine_map) {
    if (args.has("map-out")) {
      writeFileAtomically(args.get("map-out"), tagMapToYaml(r.map));
      std::printf("wrote %s\n", args.get("map-out").c_str());
    } else {
      std::printf("(refined map not written: give --map-out FILE)\n");
    }
  }
  if (args.has("report")) {
    writeFileAtomically(args.get("report"), calibrationReportMarkdown(r, "visualloc calibrate " + dir) +
                                                (with_split ? "\n" + splitHalfMarkdown(split) : std::string()));
    std::printf("wrote %s\n", args.get("report").c_str());
  }
  std::printf("%s\n", resultJson(r, out_path, split_ptr, with_offsets ? &offsets : nullptr).c_str());
  return 0;
}

}  // namespace visualloc::cli
