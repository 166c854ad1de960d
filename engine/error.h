// Errors for bad input (files, poses, calibrations, options).
//
// Every bad input becomes an InputError that says where (file, line, field), what was found (value) and what
// was expected, so that the CLI can print it on one line and exit with status 2.
#pragma once

#include <stdexcept>
#include <string>

namespace vantage {

class InputError : public std::runtime_error {
 public:
  // line = 0 when the input has no meaningful line (binary files, API arguments).
  InputError(std::string file, int line, std::string field, std::string value, std::string expected);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_, field_, value_, expected_;
  int line_;
};

// `error` restated as one about `file`, for errors raised where the file was not known (World's own checks and
// its memory budget inside a reader, a backend's pose check under a flag); an error that names a file already is
// returned unchanged.
InputError in_file(const InputError& error, const std::string& file);

// Formats a double the way error messages quote values (shortest round-trip form, "nan", "inf").
std::string quote_number(double value);

}  // namespace vantage
