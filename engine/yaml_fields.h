// Reading YAML input files (scenes, cameras, robots, planner parameters): one way to open, parse and check them,
// every error an InputError naming the file, the 1-based line, the field path ("objects[2].box.size"), the value
// as written and what was expected.
//
//   const YamlValue document = load_yaml_file(path, "camera file");
//   const YamlMap camera = document.mapping({"image_width", "image_height", "vantage"});  // other keys: errors
//   const long long width = camera.required("image_width").integer(1, 16384);
//   if (const std::optional<YamlValue> block = camera.optional("vantage")) ...
//
// A mapping refuses keys outside the allowed list ("one of a | b | c") and keys given twice (yaml-cpp keeps both;
// the second would be silently ignored otherwise). Numbers are finite unless a reader asks for .inf explicitly.
// Checks a reader needs beyond these end in YamlValue::fail, so that they name the field the same way.
#pragma once

#include "engine/error.h"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vantage {

// The 1-based line of a node in its file, or 0 when yaml-cpp does not know it (a node made in code).
int yaml_line(const YAML::Node& node);

// A node as the user wrote it: a scalar's text, "null", or a collection in flow style ("[1, 2]", "{a: 1}") on one
// line.
std::string yaml_text(const YAML::Node& node);

class YamlMap;

// A node of a file, with its field path for errors ("" for the document itself, which errors call "document").
class YamlValue {
 public:
  YamlValue(YAML::Node node, std::string field, std::shared_ptr<const std::string> file);

  const YAML::Node& node() const { return node_; }
  const std::string& field() const { return field_; }
  const std::string& file() const { return *file_; }
  int line() const { return yaml_line(node_); }
  std::string text() const { return yaml_text(node_); }

  // InputError(file, line, field, value as written (or `value`), expected).
  [[noreturn]] void fail(const std::string& expected) const;
  [[noreturn]] void fail(const std::string& value, const std::string& expected) const;

  double number() const;              // a finite number
  double number_or_infinity() const;  // a number, .inf and -.inf included (never .nan)
  double positive() const;            // a finite number > 0
  // A whole number in [lo, hi], written in decimal; `expected` replaces "an integer from lo to hi" in errors.
  long long integer(long long lo, long long hi, const std::string& expected = "") const;
  std::string string() const;  // any scalar, as written
  bool boolean() const;        // true or false
  Eigen::Vector3d vector3() const;  // [x, y, z] of finite numbers
  // The elements of a list, named field[0], field[1], ...; `expected` says what the list should be.
  std::vector<YamlValue> list(const std::string& expected = "a list") const;
  // A mapping whose keys are all among `allowed`, each at most once.
  YamlMap mapping(std::initializer_list<std::string_view> allowed) const;
  YamlMap mapping(const std::vector<std::string_view>& allowed) const;  // keys known only at run time

 private:
  YAML::Node node_;
  std::string field_;
  std::shared_ptr<const std::string> file_;
};

// The entries of a checked mapping, named field.key.
class YamlMap {
 public:
  const YamlValue& value() const { return value_; }  // the mapping itself
  // (key, value) in the order written.
  const std::vector<std::pair<std::string, YamlValue>>& entries() const { return entries_; }
  std::optional<YamlValue> optional(std::string_view key) const;
  // A missing key is an InputError at the mapping's line, value "missing", expected `expected` (by default
  // "a value for 'key'").
  YamlValue required(std::string_view key, const std::string& expected = "") const;

 private:
  friend class YamlValue;
  explicit YamlMap(YamlValue value) : value_(std::move(value)) {}
  YamlValue value_;
  std::vector<std::pair<std::string, YamlValue>> entries_;
};

// Opens and parses `path`, `what` naming the file in errors ("camera file"). InputError (field "file", line 0)
// for a missing file, a directory or a file that cannot be opened; (field "document") with the parser's line for
// malformed YAML, and for an empty document.
YamlValue load_yaml_file(const std::string& path, const std::string& what);
// The same checks on a document held in memory; `path` names it in errors.
YamlValue load_yaml_text(const std::string& text, const std::string& path, const std::string& what);

}  // namespace vantage
