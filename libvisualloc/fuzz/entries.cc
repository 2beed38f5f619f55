// The table of fuzz entries and the oracle's failure.
#include <stdexcept>

#include "fuzz_entries.h"

namespace visualloc {
namespace fuzz {

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {"map_yaml", mapYaml}, {"rig_yaml", rigYaml}, {"scenario_yaml", scenarioYaml},
      {"csv", csvFile},      {"detector", detectorImage},
  };
  return table;
}

void oracleFailed(const std::string& what) { throw std::logic_error("fuzz oracle: " + what); }

}  // namespace fuzz
}  // namespace visualloc
