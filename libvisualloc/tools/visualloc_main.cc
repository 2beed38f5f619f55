// visualloc: the command-line tool. Dispatches to one sub-command; turns
// every error into a message on stderr and a non-zero exit, never a crash.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "visualloc/core/error.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"simulate", visualloc::cli::runSimulate, "write a simulated warehouse dataset"},
    {"detect", visualloc::cli::runDetect, "detect AprilTags in images"},
    {"localize", visualloc::cli::runLocalize, "run the localizer over a dataset folder"},
    {"evaluate", visualloc::cli::runEvaluate, "compare estimates with ground truth"},
    {"calibrate", visualloc::cli::runCalibrate, "refine camera extrinsics from sightings (Ceres)"},
    {"survey", visualloc::cli::runSurvey, "build the tag map from a drive's sightings (Ceres)"},
    {"bench", visualloc::cli::runBench, "per-stage timing (detect, localize)"},
};

void printUsage(std::FILE* out) {
  std::fprintf(out, "usage: visualloc <command> [options]   (visualloc <command> --help)\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    printUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printUsage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const visualloc::cli::CliError& e) {
      std::fprintf(stderr, "visualloc %s: %s\n", c.name, e.what());
      return 2;
    } catch (const visualloc::InputError& e) {
      std::fprintf(stderr, "visualloc %s: error: %s\n", c.name, e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "visualloc %s: error: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "visualloc: unknown command '%s'\n", name.c_str());
  printUsage(stderr);
  return 2;
}
