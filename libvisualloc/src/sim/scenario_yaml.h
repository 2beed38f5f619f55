// Strict YAML access for scenario files (internal to the sim module).
//
// A ScenarioNode carries the file, the 1-based line and the dotted key path
// of its value, so that every failure throws InputError naming them. A
// mapping is opened with the keys it may hold: unknown or duplicate keys are
// errors. Numbers must be finite.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace visualloc {
namespace sim_internal {

class ScenarioMapping;

class ScenarioNode {
 public:
  ScenarioNode(std::string file, YAML::Node node, std::string key, int line)
      : file_(std::move(file)), node_(std::move(node)), key_(std::move(key)), line_(line) {}

  [[noreturn]] void fail(const std::string& message) const;

  const std::string& key() const { return key_; }
  int line() const { return line_; }

  double number() const;                 // finite
  double positive() const;               // finite, > 0
  double nonNegative() const;            // finite, >= 0
  double inRange(double lo, double hi) const;
  int integer() const;
  bool boolean() const;
  std::string string() const;            // a non-empty scalar
  std::vector<double> numbers(int expected_size = -1) const;
  Eigen::Vector2d vec2() const;
  Eigen::Vector3d vec3() const;
  std::vector<std::string> strings() const;
  std::vector<ScenarioNode> list() const;  // a (possibly empty) list
  ScenarioMapping mapping(const std::vector<std::string>& allowed) const;

 private:
  std::string describe() const;
  std::string file_;
  YAML::Node node_;
  std::string key_;
  int line_ = 0;
};

class ScenarioMapping {
 public:
  ScenarioMapping(const ScenarioNode& self, std::vector<std::pair<std::string, ScenarioNode>> entries)
      : self_(self), entries_(std::move(entries)) {}
  const ScenarioNode* find(const std::string& key) const;
  const ScenarioNode& required(const std::string& key) const;
  const ScenarioNode& self() const { return self_; }
  // Calls f(node) when `key` is present.
  template <typename F>
  void on(const std::string& key, F f) const {
    if (const ScenarioNode* n = find(key)) f(*n);
  }

 private:
  ScenarioNode self_;
  std::vector<std::pair<std::string, ScenarioNode>> entries_;
};

// Parses one YAML document whose root is a mapping; errors name `file`.
ScenarioNode parseScenarioDocument(const std::string& text, const std::string& file);

}  // namespace sim_internal
}  // namespace visualloc
