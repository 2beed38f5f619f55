#include "strict_params.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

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

namespace {

using XmlRpc::XmlRpcValue;

// Exact type conversions (roscpp's getParam would round 1.5 to an int and
// take "true" for nothing: the node must not guess).
bool convert(XmlRpcValue& v, bool* out) {
  if (v.getType() != XmlRpcValue::TypeBoolean) return false;
  *out = static_cast<bool>(v);
  return true;
}
bool convert(XmlRpcValue& v, int* out) {
  if (v.getType() != XmlRpcValue::TypeInt) return false;
  *out = static_cast<int>(v);
  return true;
}
bool convert(XmlRpcValue& v, double* out) {
  if (v.getType() == XmlRpcValue::TypeInt) {
    *out = static_cast<int>(v);
    return true;
  }
  if (v.getType() != XmlRpcValue::TypeDouble) return false;
  *out = static_cast<double>(v);
  return std::isfinite(*out);
}
bool convert(XmlRpcValue& v, std::string* out) {
  if (v.getType() != XmlRpcValue::TypeString) return false;
  *out = static_cast<std::string>(v);
  return true;
}
bool convert(XmlRpcValue& v, std::vector<std::string>* out) {
  if (v.getType() != XmlRpcValue::TypeArray) return false;
  std::vector<std::string> items;
  for (int i = 0; i < v.size(); ++i) {
    if (v[i].getType() != XmlRpcValue::TypeString) return false;
    items.push_back(static_cast<std::string>(v[i]));
  }
  *out = items;
  return true;
}

}  // namespace

template <typename T>
void StrictParams::getTyped(const std::string& key, T* value, const char* type_name) {
  known_.insert(key);
  XmlRpcValue v;
  if (!nh_.getParam(key, v)) return;  // absent: the default stays
  T converted;
  if (!convert(v, &converted)) {
    errors_.push_back(fullName(key) + ": must be " + type_name);
    return;
  }
  *value = converted;
}

void StrictParams::get(const std::string& key, bool* value) { getTyped(key, value, "a bool (true or false)"); }
void StrictParams::get(const std::string& key, int* value) { getTyped(key, value, "an integer"); }
void StrictParams::get(const std::string& key, double* value) { getTyped(key, value, "a finite number"); }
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
