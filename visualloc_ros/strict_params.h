// A strict reader of a node's private parameters: every key read is
// remembered, a value of the wrong type or out of range is recorded as an
// error, and finish() reports the keys nobody read (misspellings). Errors are
// collected so that the user sees all of them at once.
#pragma once

#include <functional>
#include <set>
#include <string>
#include <vector>

#include <ros/node_handle.h>

namespace visualloc_ros {

class StrictParams {
 public:
  explicit StrictParams(const ros::NodeHandle& nh) : nh_(nh) {}

  // Optional keys: *value keeps its default when the key is absent. Integers
  // are accepted where a double is expected.
  void get(const std::string& key, bool* value);
  void get(const std::string& key, int* value);
  void get(const std::string& key, double* value);
  void get(const std::string& key, float* value);
  void get(const std::string& key, std::string* value);
  void get(const std::string& key, std::vector<std::string>* value);
  // A required string key (absent or empty is an error).
  void require(const std::string& key, std::string* value);

  // Range checks on values already read (record an error naming the key).
  void check(bool ok, const std::string& key, const std::string& what);
  void positive(const std::string& key, double value) { check(value > 0.0, key, "must be > 0"); }
  void nonNegative(const std::string& key, double value) { check(value >= 0.0, key, "must be >= 0"); }

  // Marks a key as known without reading it (read by a library, e.g.
  // diagnostic_updater's diagnostic_period).
  void allow(const std::string& key) { known_.insert(key); }
  void error(const std::string& message) { errors_.push_back(message); }

  // Throws std::runtime_error listing every error and every unknown key.
  void finish();

  std::string fullName(const std::string& key) const { return nh_.resolveName(key); }

 private:
  template <typename T>
  void getTyped(const std::string& key, T* value, const char* type_name);

  ros::NodeHandle nh_;
  std::set<std::string> known_;
  std::vector<std::string> errors_;
};

}  // namespace visualloc_ros
