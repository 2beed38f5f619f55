// The options of the Ceres problem that `visualloc calibrate` and
// `visualloc survey` share (both solve the calibration's problem,
// calibration/): robust loss, outliers, planar prior, odometry use, frames,
// iterations, threads, progress. One declaration and one parser for both.
#pragma once

#include <vector>

#include "cli_args.h"
#include "visualloc/calibration/extrinsic_calibration.h"

namespace visualloc::cli {

// --loss, --loss-scale, --outlier-px, --planar, --no-odometry,
// --frame-tolerance-ns, --max-iterations, --threads, --quiet.
std::vector<OptionSpec> solverOptionSpecs();

// `specs` followed by solverOptionSpecs().
std::vector<OptionSpec> withSolverOptions(std::vector<OptionSpec> specs);

// Reads those options into `opt` (defaults: opt's own); CliError on a bad
// value. --no-odometry is left to the caller (it decides what is read).
void applySolverOptions(const Args& args, CalibrationOptions* opt);

}  // namespace visualloc::cli
