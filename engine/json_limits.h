// A bound on the nesting of JSON text, checked before nlohmann::json parses it: its dump() and comparisons recurse,
// so a document nested 100,000 deep (a few hundred kilobytes of brackets) overflowed the stack on the error path
// that quotes it. No file Vantage reads nests deeper than a few levels.
#pragma once

#include <cstddef>
#include <string_view>

namespace vantage {

inline constexpr std::size_t kMaxJsonNesting = 64;

// The deepest nesting of arrays and objects in `text` (brackets inside strings not counted), and the byte where
// it first exceeds `limit` (npos when it never does).
struct JsonNesting {
  std::size_t depth = 0;
  std::size_t first_too_deep = std::string_view::npos;
};

inline JsonNesting json_nesting(std::string_view text, std::size_t limit = kMaxJsonNesting) {
  JsonNesting nesting;
  std::size_t depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > nesting.depth) nesting.depth = depth;
      if (depth > limit && nesting.first_too_deep == std::string_view::npos) nesting.first_too_deep = k;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return nesting;
}

}  // namespace vantage
