// Strict access to a yaml-cpp document (internal to the io module).
//
// Every value is reached through a YamlField that carries the source name,
// the 1-based line and the key path ("tags[3].orientation[2]"), so that every
// error can name them: all failures throw visualloc::InputError. A mapping
// is opened with the list of keys it may hold: unknown keys, duplicate keys
// and non-scalar keys are errors. yaml-cpp marks are 0-based; lines here are
// 1-based. A value's line is the line of its key in its mapping (the clearest
// place for a reader; a null value has no position of its own), or for a list
// element the line of the element.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace visualloc {
namespace io_internal {

// Parses `text` as exactly one YAML document whose root is a mapping.
// Malformed YAML, an empty text, several documents or a non-mapping root
// throw InputError naming source_name and the line.
YAML::Node parseYamlDocument(const std::string& text, const std::string& source_name);

class YamlField {
 public:
  YamlField(std::string source, YAML::Node node, std::string key, int line);

  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void fail(const std::string& message) const;

  // Scalars. Each fails (naming this field) on a wrong type.
  double asFiniteDouble() const;     // NaN and infinities are errors
  double asPositiveDouble() const;   // finite and > 0
  int asInt() const;                 // an integer in int range ("5.0" is not one)
  std::string asString() const;      // a scalar (not null); may be empty ("")
  std::string asName() const;        // io_internal::isValidName
  bool asBool() const;               // true / false (also True, TRUE, False, FALSE)

  // Lists.
  std::size_t sequenceSize() const;  // fails unless a list
  YamlField element(std::size_t index) const;
  // A list of finite numbers; expected_size < 0 accepts any length.
  std::vector<double> asFiniteDoubleList(int expected_size = -1) const;
  // A list of texts (each a scalar).
  std::vector<std::string> asStringList() const;

  // A child path of this one: "tags" -> "tags[3]", "tags[3]" -> "tags[3].id".
  std::string childKey(const std::string& child) const;

 private:
  std::string describeType() const;
  std::string source_;
  YAML::Node node_;
  std::string key_;
  int line_ = 0;
};

class YamlMapping {
 public:
  // Fails unless `field` is a mapping whose keys are scalars, each present at
  // most once and each one of `allowed` (the error lists them).
  YamlMapping(const YamlField& field, const std::vector<std::string>& allowed);

  bool has(const std::string& key) const;
  // The value of `key`; fails naming the mapping's line and the missing key.
  YamlField required(const std::string& key) const;
  // The value of `key`; `key` must be present (check has() first).
  YamlField get(const std::string& key) const { return required(key); }
  const YamlField& self() const { return self_; }

 private:
  YamlField self_;
  std::vector<std::pair<std::string, YamlField>> entries_;
};

}  // namespace io_internal
}  // namespace visualloc
