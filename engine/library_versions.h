// Versions of the libraries the engine was built with and the processor it runs on, for `vantage info`,
// benchmark records and run records.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace vantage {

// (library name, version) pairs; run-time versions where the library reports one, else the headers'.
std::vector<std::pair<std::string, std::string>> library_versions();

// The processor's model name (from /proc/cpuinfo), or "unknown CPU".
std::string cpu_model();

}  // namespace vantage
