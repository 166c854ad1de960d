#include "engine/library_versions.h"

#include <fstream>

#include <Eigen/Core>
#include <assimp/version.h>
#include <embree3/rtcore_config.h>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <oneapi/tbb/version.h>
#include <png.h>

namespace vantage {

std::vector<std::pair<std::string, std::string>> library_versions() {
  const auto dotted = [](auto major, auto minor, auto patch) {
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
  };
  return {
      {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"Embree", RTC_VERSION_STRING},
      {"oneTBB", TBB_runtime_version()},
      {"assimp", dotted(aiGetVersionMajor(), aiGetVersionMinor(), aiGetVersionRevision())},
      {"libpng", png_get_libpng_ver(nullptr)},
      {"GLM",
       dotted(GLM_VERSION_MAJOR, GLM_VERSION_MINOR, GLM_VERSION_PATCH) + "." + std::to_string(GLM_VERSION_REVISION)},
      {"nlohmann_json",
       dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH)},
      // liboctomap and yaml-cpp 0.7 export no version macro or function.
  };
}

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos && colon + 1 < line.size()) {
        const auto first = line.find_first_not_of(' ', colon + 1);
        if (first != std::string::npos) return line.substr(first);
      }
    }
  return "unknown CPU";
}

}  // namespace vantage
