#include "engine/output_file.h"

#include "engine/error.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

namespace vantage {

namespace {

std::string folder_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_name_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

[[noreturn]] void fail(const std::string& path, int error_number) {
  throw InputError(path, 0, "output file", std::strerror(error_number), "a file that can be written");
}

// Returns the temporary's name; throws (leaving nothing behind) when it cannot be written completely.
std::string write_temporary(const std::string& path, std::string_view contents) {
  if (path.empty() || path.back() == '/') throw InputError(path, 0, "output file", path, "a file name");
  // A dot prefix keeps the temporary out of globs such as *.png while it is being written.
  std::string name = folder_of(path) + "/." + base_name_of(path) + ".tmp.XXXXXX";
  const int descriptor = ::mkstemp(name.data());
  if (descriptor < 0) fail(path, errno);
  const char* bytes = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = ::write(descriptor, bytes, left);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) {
      const int error_number = written < 0 ? errno : EIO;
      ::close(descriptor);
      ::unlink(name.c_str());
      fail(path, error_number);
    }
    bytes += written;
    left -= std::size_t(written);
  }
  // mkstemp creates 0600; outputs should be readable like any file the user's umask allows.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(descriptor, 0666 & ~mask);
  if (::close(descriptor) != 0) {
    const int error_number = errno;
    ::unlink(name.c_str());
    fail(path, error_number);
  }
  return name;
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view contents) {
  write_files_atomically({{path, std::string(contents)}});
}

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& path_and_contents) {
  std::vector<std::string> temporaries;
  try {
    for (const auto& [path, contents] : path_and_contents) temporaries.push_back(write_temporary(path, contents));
  } catch (...) {
    for (const auto& name : temporaries) ::unlink(name.c_str());
    throw;
  }
  for (std::size_t k = 0; k < temporaries.size(); ++k) {
    if (std::rename(temporaries[k].c_str(), path_and_contents[k].first.c_str()) != 0) {
      const int error_number = errno;
      for (std::size_t rest = k; rest < temporaries.size(); ++rest) ::unlink(temporaries[rest].c_str());
      fail(path_and_contents[k].first, error_number);
    }
  }
}

}  // namespace vantage
