// The visualloc sub-commands (README.md, "The command-line tool"). Each takes
// argv with argv[0] = its own name, prints a clear error and returns non-zero
// on bad input, and prints its help on --help.
#pragma once

namespace visualloc::cli {

int runSimulate(int argc, char** argv);   // cmd_simulate.cc
int runDetect(int argc, char** argv);     // cmd_detect.cc
int runLocalize(int argc, char** argv);   // cmd_localize.cc
int runEvaluate(int argc, char** argv);   // cmd_evaluate.cc
int runCalibrate(int argc, char** argv);  // cmd_calibrate.cc
int runSurvey(int argc, char** argv);     // cmd_survey.cc
int runBench(int argc, char** argv);      // cmd_bench.cc
int runBenchLocalize(int argc, char** argv);  // bench_localize.cc (`bench localize`, from runBench)
int runBenchSweep(int argc, char** argv);     // bench_sweep.cc (`bench sweep`, from runBench)
int runBenchSurvey(int argc, char** argv);    // bench_survey.cc (`bench survey`, from runBench)
int runBenchCalibration(int argc, char** argv);  // bench_calibration.cc (`bench calibration`, from runBench)

}  // namespace visualloc::cli
