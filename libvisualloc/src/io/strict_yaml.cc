#include "io/strict_yaml.h"

#include <cmath>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

#include "io/text_format.h"
#include "visualloc/core/error.h"

namespace visualloc {
namespace io_internal {
namespace {

int lineOf(const YAML::Node& node, int fallback) {
  const int line0 = node.Mark().line;  // 0-based; -1 when yaml-cpp has none
  return line0 >= 0 ? line0 + 1 : fallback;
}

std::string joinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

namespace {

// Counts the documents yaml-cpp's parser reports and where each starts.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node parseYamlDocument(const std::string& text, const std::string& source_name) {
  // Not YAML::LoadAll: yaml-cpp 0.7 loops forever, allocating, on a stray
  // ',' (its issue #1040, fixed upstream in 2024). And it ends a document
  // silently at a stray '%', ',' or '...', dropping the rest of the file, so
  // a second pass checks that nothing follows the first document: two calls
  // of HandleNextDocument at most, which always terminate.
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentStarts starts;
    if (parser.HandleNextDocument(starts) && parser.HandleNextDocument(starts) &&
        starts.starts.size() >= 2) {
      const int line = starts.starts[1].line >= 0 ? starts.starts[1].line + 1 : 0;
      throw InputError(source_name, line, "",
                       "the YAML document ended at or just before this line (a '---', "
                       "'...', '%' or stray ','?): a file holds exactly one document");
    }
  } catch (const YAML::Exception& e) {
    // e.msg is the bare reason; e.mark.line is 0-based (-1 if unknown).
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw InputError(source_name, line, "", "malformed YAML: " + e.msg);
  }
  if (doc.IsNull()) throw InputError(source_name, 1, "", "empty YAML document, expected a mapping");
  if (!doc.IsMap())
    throw InputError(source_name, lineOf(doc, 1), "", "the document must be a mapping of keys");
  return doc;
}

YamlField::YamlField(std::string source, YAML::Node node, std::string key, int line)
    : source_(std::move(source)), node_(std::move(node)), key_(std::move(key)), line_(line) {}

void YamlField::fail(const std::string& message) const {
  throw InputError(source_, line_, key_, message);
}

std::string YamlField::describeType() const {
  switch (node_.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "'" + node_.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    default: return "an undefined value";
  }
}

double YamlField::asFiniteDouble() const {
  // Our own parser, not yaml-cpp's stream conversion: the same C-locale rules
  // as the CSV files. YAML's .nan/.inf are named so the error says "finite".
  double v = 0.0;
  if (!node_.IsScalar()) fail("must be a number, got " + describeType());
  const std::string& s = node_.Scalar();
  if (s == ".nan" || s == ".NaN" || s == ".NAN" || s == ".inf" || s == ".Inf" || s == ".INF" ||
      s == "-.inf" || s == "-.Inf" || s == "-.INF" || s == "+.inf")
    fail("must be a finite number, got " + s);
  if (!parseDouble(s, &v)) fail("must be a number, got '" + s + "'");
  if (!std::isfinite(v)) fail("must be a finite number, got " + s);
  return v;
}

double YamlField::asPositiveDouble() const {
  const double v = asFiniteDouble();
  if (!(v > 0.0)) fail("must be > 0, got " + node_.Scalar());
  return v;
}

int YamlField::asInt() const {
  int v = 0;
  if (!node_.IsScalar() || !parseInt(node_.Scalar(), &v))
    fail("must be an integer, got " + describeType());
  return v;
}

std::string YamlField::asString() const {
  if (!node_.IsScalar()) fail("must be a text, got " + describeType());
  return node_.Scalar();
}

std::string YamlField::asName() const {
  const std::string s = asString();
  if (!isValidName(s)) fail(std::string(validNameRule()) + ", got '" + s + "'");
  return s;
}

bool YamlField::asBool() const {
  const std::string s = node_.IsScalar() ? node_.Scalar() : "";
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  fail("must be true or false, got " + describeType());
}

std::size_t YamlField::sequenceSize() const {
  if (!node_.IsSequence()) fail("must be a list, got " + describeType());
  return node_.size();
}

YamlField YamlField::element(std::size_t index) const {
  const YAML::Node item = node_[index];
  return YamlField(source_, item, key_ + "[" + std::to_string(index) + "]", lineOf(item, line_));
}

std::vector<double> YamlField::asFiniteDoubleList(int expected_size) const {
  const std::size_t n = sequenceSize();
  if (expected_size >= 0 && n != static_cast<std::size_t>(expected_size))
    fail("must be a list of " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(n));
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = element(i).asFiniteDouble();
  return out;
}

std::vector<std::string> YamlField::asStringList() const {
  const std::size_t n = sequenceSize();
  std::vector<std::string> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = element(i).asString();
  return out;
}

std::string YamlField::childKey(const std::string& child) const {
  return key_.empty() ? child : key_ + "." + child;
}

YamlMapping::YamlMapping(const YamlField& field, const std::vector<std::string>& allowed)
    : self_(field) {
  if (!field.node().IsMap()) field.fail("must be a mapping of keys, got " +
                                        std::string(field.node().IsSequence() ? "a list"
                                                    : field.node().IsNull() ? "nothing (null)"
                                                                            : "a single value"));
  for (const auto& pair : field.node()) {  // a proxy by value: copy the nodes out
    const YAML::Node k = pair.first;
    const YAML::Node v = pair.second;
    const int key_line = lineOf(k, field.line());
    if (!k.IsScalar())
      throw InputError(field.source(), key_line, field.key(), "keys must be plain names");
    const std::string name = k.Scalar();
    const std::string path = field.childKey(name);
    bool known = false;
    for (const auto& a : allowed) known = known || a == name;
    if (!known)
      throw InputError(field.source(), key_line, path,
                       "unknown key (allowed here: " + joinKeys(allowed) + ")");
    for (const auto& e : entries_)
      if (e.first == name)
        throw InputError(field.source(), key_line, path,
                         "duplicate key (first at line " + std::to_string(e.second.line()) + ")");
    entries_.emplace_back(name, YamlField(field.source(), v, path, key_line));
  }
}

bool YamlMapping::has(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.first == key) return true;
  return false;
}

YamlField YamlMapping::required(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.first == key) return e.second;
  throw InputError(self_.source(), self_.line(), self_.childKey(key), "missing key");
}

}  // namespace io_internal
}  // namespace visualloc
