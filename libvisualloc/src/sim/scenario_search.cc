// Where built-in scenarios are found: the source tree (compiled in), next to
// the installed executable, and the install prefix.
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <fstream>
#include <set>

#include <dirent.h>

#include "visualloc/core/error.h"
#include "visualloc/sim/scenario.h"

#ifndef VISUALLOC_SCENARIO_DIR
#define VISUALLOC_SCENARIO_DIR ""
#endif
#ifndef VISUALLOC_INSTALL_SCENARIO_DIR
#define VISUALLOC_INSTALL_SCENARIO_DIR ""
#endif

namespace visualloc {
namespace {

bool isDir(const std::string& path) {
  DIR* d = opendir(path.c_str());
  if (!d) return false;
  closedir(d);
  return true;
}

// <prefix>/share/visualloc/scenarios for an executable in <prefix>/bin.
std::string besideExecutable() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  std::string exe(buf, static_cast<std::size_t>(n));
  const auto bin = exe.rfind('/');
  if (bin == std::string::npos) return "";
  const std::string bin_dir = exe.substr(0, bin);
  const auto prefix = bin_dir.rfind('/');
  if (prefix == std::string::npos) return "";
  return bin_dir.substr(0, prefix) + "/share/visualloc/scenarios";
}

}  // namespace

std::vector<std::string> builtinScenarioDirs() {
  std::vector<std::string> out;
  for (const std::string& d : {std::string(VISUALLOC_SCENARIO_DIR), besideExecutable(),
                               std::string(VISUALLOC_INSTALL_SCENARIO_DIR)})
    if (!d.empty() && isDir(d) && std::find(out.begin(), out.end(), d) == out.end()) out.push_back(d);
  return out;
}

std::vector<std::string> builtinScenarioNames() {
  std::set<std::string> names;
  for (const auto& dir : builtinScenarioDirs()) {
    DIR* d = opendir(dir.c_str());
    if (!d) continue;
    while (const dirent* e = readdir(d)) {
      const std::string f = e->d_name;
      if (f.size() > 5 && f.compare(f.size() - 5, 5, ".yaml") == 0) names.insert(f.substr(0, f.size() - 5));
    }
    closedir(d);
  }
  return {names.begin(), names.end()};
}

std::string resolveScenarioPath(const std::string& name_or_path) {
  if (name_or_path.empty()) throw InputError("", 0, "--scenario", "empty scenario name");
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 &&
                        name_or_path.compare(name_or_path.size() - 5, 5, ".yaml") == 0);
  if (is_path && std::ifstream(name_or_path).good()) return name_or_path;
  if (name_or_path.find('/') != std::string::npos) throw InputError(name_or_path, 0, "", "no such scenario file");
  // A name, or NAME.yaml of a built-in one.
  std::string name = name_or_path;
  if (is_path) name.resize(name.size() - 5);
  for (const auto& dir : builtinScenarioDirs()) {
    const std::string p = dir + "/" + name + ".yaml";
    if (std::ifstream(p).good()) return p;
  }
  std::string known;
  for (const auto& n : builtinScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  std::string dirs;
  for (const auto& d : builtinScenarioDirs()) dirs += (dirs.empty() ? "" : ", ") + d;
  throw InputError("unknown scenario '" + name_or_path + "' (built-in: " + (known.empty() ? "none found" : known) +
                   "; searched: " + (dirs.empty() ? "no scenario folder found" : dirs) + ")");
}

}  // namespace visualloc
