#include "engine/yaml_fields.h"

#include "engine/input_file.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace vantage {

namespace {

std::string member(const std::string& field, std::string_view key) {
  return field.empty() ? std::string(key) : field + "." + std::string(key);
}

std::string joined(const std::vector<std::string_view>& keys) {
  std::string text;
  for (std::string_view key : keys) text.append(text.empty() ? "" : " | ").append(key);
  return text;
}

}  // namespace

int yaml_line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

// Written out here rather than by YAML::Emitter, which keeps a block collection in block style (several lines).
std::string yaml_text(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: return node.Scalar();
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Sequence: {
      std::string text = "[";
      for (std::size_t i = 0; i < node.size(); ++i) text.append(i ? ", " : "").append(yaml_text(node[i]));
      return text.append("]");
    }
    case YAML::NodeType::Map: {
      std::string text = "{";
      for (const auto& entry : node)
        text.append(text.size() > 1 ? ", " : "")
            .append(yaml_text(entry.first))
            .append(": ")
            .append(yaml_text(entry.second));
      return text.append("}");
    }
    case YAML::NodeType::Undefined: break;
  }
  return "";
}

YamlValue::YamlValue(YAML::Node node, std::string field, std::shared_ptr<const std::string> file)
    : node_(std::move(node)), field_(std::move(field)), file_(std::move(file)) {}

void YamlValue::fail(const std::string& expected) const { fail(text(), expected); }

void YamlValue::fail(const std::string& value, const std::string& expected) const {
  throw InputError(*file_, line(), field_.empty() ? "document" : field_, value, expected);
}

double YamlValue::number_or_infinity() const {
  double value = 0;
  if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, value) || std::isnan(value))
    fail("a number (.inf and -.inf allowed)");
  return value;
}

double YamlValue::number() const {
  double value = 0;
  if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, value)) fail("a number");
  if (!std::isfinite(value)) fail("a finite number");
  return value;
}

double YamlValue::positive() const {
  const double value = number();
  if (!(value > 0)) fail("a number > 0");
  return value;
}

long long YamlValue::integer(long long lo, long long hi, const std::string& expected) const {
  const std::string rule =
      expected.empty() ? "an integer from " + std::to_string(lo) + " to " + std::to_string(hi) : expected;
  if (!node_.IsScalar()) fail(rule);
  const std::string& text = node_.Scalar();
  long long value = 0;
  const auto [end, status] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || status != std::errc() || end != text.data() + text.size() || value < lo || value > hi)
    fail(rule);
  return value;
}

std::string YamlValue::string() const {
  if (!node_.IsScalar()) fail("a string");
  return node_.Scalar();
}

bool YamlValue::boolean() const {
  bool value = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value)) fail("true or false");
  return value;
}

Eigen::Vector3d YamlValue::vector3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("a list of 3 numbers");
  const std::vector<YamlValue> xyz = list();
  return {xyz[0].number(), xyz[1].number(), xyz[2].number()};
}

std::vector<YamlValue> YamlValue::list(const std::string& expected) const {
  if (!node_.IsSequence()) fail(expected);
  std::vector<YamlValue> elements;
  elements.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i)
    elements.emplace_back(node_[i], field_ + "[" + std::to_string(i) + "]", file_);
  return elements;
}

YamlMap YamlValue::mapping(std::initializer_list<std::string_view> allowed) const {
  return mapping(std::vector<std::string_view>(allowed));
}

YamlMap YamlValue::mapping(const std::vector<std::string_view>& allowed) const {
  if (!node_.IsMap()) fail("a mapping with keys among " + joined(allowed));
  YamlMap map(*this);
  for (const auto& entry : node_) {
    const std::string key = yaml_text(entry.first);
    const YamlValue key_value(entry.first, member(field_, key), file_);
    if (!entry.first.IsScalar() || std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      key_value.fail(key, "one of " + joined(allowed));
    for (const auto& [seen, ignored] : map.entries_)
      if (seen == key) key_value.fail(key, "each key at most once");
    map.entries_.emplace_back(key, YamlValue(entry.second, member(field_, key), file_));
  }
  return map;
}

std::optional<YamlValue> YamlMap::optional(std::string_view key) const {
  for (const auto& [name, value] : entries_)
    if (name == key) return value;
  return std::nullopt;
}

YamlValue YamlMap::required(std::string_view key, const std::string& expected) const {
  if (std::optional<YamlValue> found = optional(key)) return *found;
  throw InputError(value_.file(), value_.line(), member(value_.field(), key), "missing",
                   expected.empty() ? "a value for '" + std::string(key) + "'" : expected);
}

namespace {

// The size and depth of a document with its aliases expanded, from yaml-cpp's parse events: yaml-cpp shares an
// aliased node, but everything that walks the tree (the readers, the error messages that quote a value) sees every
// copy, so 9 levels of 8 aliases each (546 bytes) are 8⁹ = 134 million nodes. Each anchored node's expanded shape
// is worked out once, when it ends, and an alias adds it: the count costs the length of the text, however far the
// aliases expand (walking the expanded tree, even up to a budget, made every alias bomb cost milliseconds). An
// alias to a node that has not ended is one inside itself, a cycle (fuzzing found those overflowing a recursive
// walk).
class DocumentShape : public YAML::EventHandler {
 public:
  struct Shape {
    std::uint64_t nodes = 0, depth = 0;  // depth: levels, the node itself being one
  };
  Shape document;
  int cycle_line = 0;  // the line (from 1) of the first alias inside the node it names; 0: no cycle

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t anchor) override { leaf(anchor); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto named = ended_anchors_.find(anchor);
    if (named == ended_anchors_.end()) {
      if (cycle_line == 0) cycle_line = mark.line >= 0 ? mark.line + 1 : 1;
      add({1, 1});
    } else {
      add(named->second);
    }
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open_.push_back({anchor, {1, 1}});
  }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open_.push_back({anchor, {1, 1}});
  }
  void OnSequenceEnd() override { close(); }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    Shape shape;
  };
  std::vector<Open> open_;  // the collections begun and not yet ended, outermost first
  std::unordered_map<YAML::anchor_t, Shape> ended_anchors_;

  void leaf(YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) ended_anchors_[anchor] = {1, 1};
    add({1, 1});
  }
  void add(const Shape& child) {
    // Saturating: 21 levels of 8 aliases of a 9-node list pass 2⁶⁴.
    constexpr std::uint64_t kMost = std::uint64_t(1) << 62;
    Shape& parent = open_.empty() ? document : open_.back().shape;
    parent.nodes = std::min(kMost, parent.nodes + std::min(kMost, child.nodes));
    parent.depth = std::max(parent.depth, std::min(kMost, child.depth + (open_.empty() ? 0 : 1)));
  }
  void close() {
    const Open ended = open_.back();
    open_.pop_back();
    if (ended.anchor != YAML::NullAnchor) ended_anchors_[ended.anchor] = ended.shape;
    add(ended.shape);
  }
};

// No Vantage file comes near these: the largest shipped scene has a few hundred nodes, nested 5 deep. (A budget
// of a million nodes took seconds to count through yaml-cpp's shared nodes; found by fuzzing.)
constexpr std::size_t kMaxExpandedNodes = 100'000;
constexpr std::size_t kMaxDepth = 64;

}  // namespace

YamlValue load_yaml_file(const std::string& path, const std::string& what) {
  return load_yaml_text(read_input_file(path, what, kMaxYamlInputBytes), path, what);
}

YamlValue load_yaml_text(const std::string& text, const std::string& path, const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "document", e.msg, "well-formed YAML");
  }
  if (!root || root.IsNull())
    throw InputError(path, 0, "document", "", "a " + what + " with content (this one is empty)");
  DocumentShape events;
  {
    std::istringstream stream(text);
    YAML::Parser(stream).HandleNextDocument(events);  // the document YAML::Load read, so no parse error here
  }
  if (events.cycle_line != 0)
    throw InputError(path, events.cycle_line, "document", "an alias inside the node it names",
                     "a " + what + " without cycles (each alias naming a node that has already ended)");
  const DocumentShape::Shape shape = events.document;
  if (shape.nodes > kMaxExpandedNodes)
    throw InputError(path, 0, "document", "aliases expanding beyond " + std::to_string(kMaxExpandedNodes) + " nodes",
                     "a " + what + " of at most " + std::to_string(kMaxExpandedNodes) +
                         " nodes with its aliases expanded");
  if (shape.depth > kMaxDepth)
    throw InputError(path, 0, "document", "nested " + std::to_string(shape.depth) + " levels deep",
                     "a " + what + " nested at most " + std::to_string(kMaxDepth) + " levels deep, aliases expanded");
  return YamlValue(root, "", std::make_shared<const std::string>(path));
}

}  // namespace vantage
