#include "strict_params.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include <ros/param.h>

namespace visualloc_ros {
namespace {

// Edit distance, to suggest the key a misspelling meant.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

template <typename T>
void StrictParams::getTyped(const std::string& key, T* value, const char* type_name) {
  known_.insert(key);
  if (!nh_.hasParam(key)) return;
  T v;
  if (!nh_.getParam(key, v)) {
    errors_.push_back(fullName(key) + ": must be " + type_name);
    return;
  }
  *value = v;
}

void StrictParams::get(const std::string& key, bool* value) { getTyped(key, value, "a bool"); }
void StrictParams::get(const std::string& key, int* value) { getTyped(key, value, "an integer"); }
void StrictParams::get(const std::string& key, double* value) { getTyped(key, value, "a number"); }
void StrictParams::get(const std::string& key, std::string* value) { getTyped(key, value, "a string"); }
void StrictParams::get(const std::string& key, std::vector<std::string>* value) {
  getTyped(key, value, "a list of strings");
}
void StrictParams::get(const std::string& key, float* value) {
  double d = *value;
  get(key, &d);
  *value = static_cast<float>(d);
}

void StrictParams::require(const std::string& key, std::string* value) {
  get(key, value);
  if (value->empty()) errors_.push_back(fullName(key) + ": required (a non-empty string)");
}

void StrictParams::check(bool ok, const std::string& key, const std::string& what) {
  if (!ok) errors_.push_back(fullName(key) + ": " + what);
}

void StrictParams::finish() {
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = nh_.getNamespace() + "/";
  for (const std::string& full : names) {
    if (full.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = full.substr(prefix.size());
    if (known_.count(key)) continue;
    std::string best;
    std::size_t best_d = 4;  // suggest only close matches
    for (const std::string& k : known_) {
      const std::size_t d = editDistance(key, k);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    errors_.push_back(full + ": unknown parameter" + (best.empty() ? "" : " (did you mean '" + best + "'?)"));
  }
  if (errors_.empty()) return;
  std::ostringstream out;
  out << errors_.size() << " parameter problem(s):";
  for (const std::string& e : errors_) out << "\n  " << e;
  throw std::runtime_error(out.str());
}

}  // namespace visualloc_ros
