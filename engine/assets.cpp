#include "engine/assets.h"

#include "engine/error.h"

#include <dlfcn.h>

#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

namespace vantage {

namespace {

// The file of the shared object (or executable) this function was loaded from.
std::filesystem::path binary_holding_the_engine() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&binary_holding_the_engine), &info) == 0 || info.dli_fname == nullptr)
    return {};
  std::error_code error;
  const auto path = std::filesystem::canonical(info.dli_fname, error);
  return error ? std::filesystem::path(info.dli_fname) : path;
}

bool is_a_directory(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::is_directory(path, error);
}

}  // namespace

std::filesystem::path assets_directory() {
  if (const char* chosen = std::getenv("VANTAGE_ASSETS")) {
    if (!is_a_directory(chosen))
      throw InputError("environment", 0, "VANTAGE_ASSETS", chosen, "a directory holding Vantage's assets");
    return chosen;
  }
  const std::filesystem::path binary = binary_holding_the_engine(), folder = binary.parent_path();
  // The build tree's link first (a build folder inside an install prefix must not take the installed copy), then
  // the installed layout as seen from a library and from a program (a static engine lives in the program).
  const std::vector<std::filesystem::path> places{folder / "assets", folder / VANTAGE_LIB_TO_ASSETS,
                                                  folder / VANTAGE_BIN_TO_ASSETS};
  for (const auto& place : places)
    if (is_a_directory(place)) return place.lexically_normal();
  std::string tried;
  for (const auto& place : places) tried += (tried.empty() ? "" : ", ") + place.lexically_normal().string();
  throw InputError("environment", 0, "VANTAGE_ASSETS", "(not set)",
                   "Vantage's assets beside " + binary.string() + " (tried " + tried +
                       "), or VANTAGE_ASSETS naming their directory");
}

std::filesystem::path asset_path(const std::filesystem::path& relative) { return assets_directory() / relative; }

}  // namespace vantage
