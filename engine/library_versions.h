// Versions of the libraries the engine was built with, for `vantage info` and benchmark records.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace vantage {

// (library name, version) pairs; run-time versions where the library reports one, else the headers'.
std::vector<std::pair<std::string, std::string>> library_versions();

}  // namespace vantage
