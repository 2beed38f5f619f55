#include "sim/scenario_yaml.h"

#include <cmath>
#include <cstdlib>

#include "visualloc/core/error.h"

namespace visualloc {
namespace sim_internal {
namespace {

int lineOf(const YAML::Node& n, int fallback) {
  const int l = n.Mark().line;  // 0-based, -1 when unknown
  return l >= 0 ? l + 1 : fallback;
}

bool parseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

void ScenarioNode::fail(const std::string& message) const { throw InputError(file_, line_, key_, message); }

std::string ScenarioNode::describe() const {
  switch (node_.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Scalar: return "'" + node_.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

double ScenarioNode::number() const {
  double v = 0.0;
  if (!node_.IsScalar() || !parseNumber(node_.Scalar(), &v)) fail("expected a number, got " + describe());
  if (!std::isfinite(v)) fail("expected a finite number, got " + describe());
  return v;
}

double ScenarioNode::positive() const {
  const double v = number();
  if (!(v > 0.0)) fail("must be > 0, got " + describe());
  return v;
}

double ScenarioNode::nonNegative() const {
  const double v = number();
  if (v < 0.0) fail("must be >= 0, got " + describe());
  return v;
}

double ScenarioNode::inRange(double lo, double hi) const {
  const double v = number();
  if (v < lo || v > hi)
    fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + describe());
  return v;
}

int ScenarioNode::integer() const {
  const double v = number();
  if (v != std::floor(v) || std::fabs(v) > 2e9) fail("expected an integer, got " + describe());
  return static_cast<int>(v);
}

bool ScenarioNode::boolean() const {
  if (node_.IsScalar()) {
    const std::string& s = node_.Scalar();
    if (s == "true") return true;
    if (s == "false") return false;
  }
  fail("expected true or false, got " + describe());
}

std::string ScenarioNode::string() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) fail("expected a text, got " + describe());
  return node_.Scalar();
}

std::vector<ScenarioNode> ScenarioNode::list() const {
  if (!node_.IsSequence()) fail("expected a list, got " + describe());
  std::vector<ScenarioNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.emplace_back(file_, node_[i], key_ + "[" + std::to_string(i) + "]", lineOf(node_[i], line_));
  return out;
}

std::vector<double> ScenarioNode::numbers(int expected_size) const {
  std::vector<double> out;
  for (const auto& e : list()) out.push_back(e.number());
  if (expected_size >= 0 && static_cast<int>(out.size()) != expected_size)
    fail("expected a list of " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(out.size()));
  return out;
}

Eigen::Vector2d ScenarioNode::vec2() const {
  const auto v = numbers(2);
  return Eigen::Vector2d(v[0], v[1]);
}

Eigen::Vector3d ScenarioNode::vec3() const {
  const auto v = numbers(3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::vector<std::string> ScenarioNode::strings() const {
  std::vector<std::string> out;
  for (const auto& e : list()) out.push_back(e.string());
  return out;
}

ScenarioMapping ScenarioNode::mapping(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) fail("expected a mapping, got " + describe());
  std::vector<std::pair<std::string, ScenarioNode>> entries;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const int line = lineOf(it->first, line_);
    if (!it->first.IsScalar()) throw InputError(file_, line, key_, "keys must be plain names");
    const std::string k = it->first.Scalar();
    const std::string path = key_.empty() ? k : key_ + "." + k;
    bool known = false;
    for (const auto& a : allowed) known = known || a == k;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(file_, line, path, "unknown key (allowed here: " + list + ")");
    }
    for (const auto& e : entries)
      if (e.first == k) throw InputError(file_, line, path, "key given twice");
    entries.emplace_back(k, ScenarioNode(file_, it->second, path, line));
  }
  return ScenarioMapping(*this, std::move(entries));
}

const ScenarioNode* ScenarioMapping::find(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.first == key) return &e.second;
  return nullptr;
}

const ScenarioNode& ScenarioMapping::required(const std::string& key) const {
  if (const ScenarioNode* n = find(key)) return *n;
  self_.fail("missing key '" + key + "'");
}

ScenarioNode parseScenarioDocument(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(file, 1, "", "a scenario file must be a mapping of keys");
  return ScenarioNode(file, root, "", 1);
}

}  // namespace sim_internal
}  // namespace visualloc
