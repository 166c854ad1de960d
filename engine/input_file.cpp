#include "engine/input_file.h"

#include "engine/error.h"

#include <filesystem>
#include <fstream>
#include <iterator>

namespace vantage {

bool is_regular_input_file(const std::string& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error) && !error;
}

bool input_path_exists(const std::string& path) {
  std::error_code error;
  return std::filesystem::exists(path, error) && !error;
}

void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
  const std::string expected = "an existing, readable " + what;
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);  // follows links
  if (!std::filesystem::exists(status)) throw InputError(path, 0, "file", path, expected + " (there is no such file)");
  if (std::filesystem::is_directory(status)) throw InputError(path, 0, "file", path, expected + " (this is a directory)");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path, 0, "file", path, expected + " (this is a device, pipe or socket, not a regular file)");
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) throw InputError(path, 0, "file", path, expected + " (its size cannot be read)");
  if (size > max_bytes)
    throw InputError(path, 0, "file", path + " (" + std::to_string(size) + " bytes)",
                     "a " + what + " of at most " + std::to_string(max_bytes) + " bytes");
}

std::string read_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
  check_input_file(path, what, max_bytes);
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path, 0, "file", path, "an existing, readable " + what + " (it cannot be opened)");
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw InputError(path, 0, "file", path, "a readable " + what + " (reading it failed)");
  return bytes;
}

}  // namespace vantage
