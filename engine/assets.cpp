#include "engine/assets.h"

#include "engine/error.h"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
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
  const std::filesystem::path folder = binary_holding_the_engine().parent_path();
  const std::vector<std::filesystem::path> places{folder / ".." / "share" / "vantage" / "assets", folder / "assets"};
  for (const auto& place : places)
    if (is_a_directory(place)) return place.lexically_normal();
  std::string tried;
  for (const auto& place : places) tried += (tried.empty() ? "" : ", ") + place.lexically_normal().string();
  throw std::runtime_error("Vantage's assets are not installed beside " + binary_holding_the_engine().string() +
                           " (tried " + tried + "); set VANTAGE_ASSETS to their directory");
}

std::filesystem::path asset_path(const std::filesystem::path& relative) { return assets_directory() / relative; }

}  // namespace vantage
