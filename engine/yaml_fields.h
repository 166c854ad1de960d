// Small helpers for quoting YAML input in InputError messages, shared by every YAML reader (cameras, robots).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace vantage {

// The 1-based line of a node in its file, or 0 when yaml-cpp does not know it (a node made in code).
inline int yaml_line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

// A node as the user wrote it: a scalar's text, or a collection in flow style.
inline std::string yaml_text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter emitter;
  emitter << YAML::Flow << node;
  return emitter.c_str();
}

}  // namespace vantage
