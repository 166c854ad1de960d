#include "engine/error.h"

#include <charconv>
#include <cmath>

namespace vantage {

namespace {
// Every part of a message can come from binary or hostile files (a value, but also a key taken as a field name,
// or text quoted in what was expected): show control and non-ASCII bytes as \xNN so that a message stays one
// printable line, and cut very long values and fields.
std::string printable(const std::string& value, std::size_t max_shown) {
  static const char* kHex = "0123456789abcdef";
  std::string shown;
  for (std::size_t i = 0; i < value.size() && i < max_shown; ++i) {
    const auto byte = static_cast<unsigned char>(value[i]);
    if (byte >= 0x20 && byte < 0x7f) {
      shown += char(byte);
    } else {
      shown += "\\x";
      shown += kHex[byte >> 4];
      shown += kHex[byte & 15];
    }
  }
  if (value.size() > max_shown) shown += "...";
  return shown;
}

std::string format_message(const std::string& file, int line, const std::string& field,
                           const std::string& value, const std::string& expected) {
  // Built by append rather than operator+ chains, which trip a false -Wrestrict in GCC 12's libstdc++.
  constexpr std::size_t kMaxShown = 80, kWhole = std::string::npos;
  std::string message = file.empty() ? std::string("<input>") : printable(file, kWhole);
  if (line > 0) message.append(":").append(std::to_string(line));
  message.append(": ");
  if (!field.empty()) message.append("field '").append(printable(field, kMaxShown)).append("' ");
  message.append("value '").append(printable(value, kMaxShown)).append("': expected ").append(printable(expected, kWhole));
  return message;
}
}  // namespace

InputError::InputError(std::string file, int line, std::string field, std::string value, std::string expected)
    : std::runtime_error(format_message(file, line, field, value, expected)),
      file_(std::move(file)),
      field_(std::move(field)),
      value_(std::move(value)),
      expected_(std::move(expected)),
      line_(line) {}

InputError in_file(const InputError& error, const std::string& file) {
  if (!error.file().empty()) return error;
  return InputError(file, error.line(), error.field(), error.value(), error.expected());
}

std::string quote_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

}  // namespace vantage
