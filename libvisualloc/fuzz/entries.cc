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

EntryFn findEntry(const std::string& name) {
  for (const Entry& e : entries())
    if (name == e.name) return e.fn;
  return nullptr;
}

Outcome runEntry(const std::string& name, const std::string& bytes) {
  const EntryFn fn = findEntry(name);
  if (!fn) throw std::invalid_argument("no fuzz entry '" + name + "'");
  return fn(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

void oracleFailed(const std::string& what) { throw std::logic_error("fuzz oracle: " + what); }

}  // namespace fuzz
}  // namespace visualloc
