// Helpers shared by `vantage bench` (cli/bench_command.cpp) and the peer baselines (bench/peers/), so that both
// name worlds, size cameras and describe the machine the same way and their results can be joined.
#pragma once

#include "engine/camera.h"
#include "engine/error.h"
#include "engine/synthetic_world.h"
#include "engine/world_io.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace vantage::bench {


// Peak resident memory of this process so far (MiB); ru_maxrss only grows, so it bounds what a step needed.
inline double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

// "WxH" → a camera of that size with the field of view of `base` (focal lengths scale with the width).
inline Camera camera_of_size(const Camera& base, const std::string& size, const std::string& source = "--sizes") {
  int width = 0, height = 0;
  char x = 0, rest = 0;
  std::istringstream in(size);
  if (!(in >> width >> x >> height) || x != 'x' || in >> rest || width <= 0 || height <= 0)
    throw InputError(source, 0, "sizes", size, "image sizes written WIDTHxHEIGHT, e.g. 160x120");
  Camera camera = base;
  const double scale = double(width) / base.width;
  camera.width = width;
  camera.height = height;
  camera.fx = base.fx * scale;
  camera.fy = base.fy * scale;
  if (base.distorted()) {
    // The lens acts on normalised coordinates: the same field of view needs the principal point scaled too.
    camera.cx = (base.cx + 0.5) * scale - 0.5;
    camera.cy = (base.cy + 0.5) * scale - 0.5;
  } else {
    camera.cx = (width - 1) / 2.0;
    camera.cy = (height - 1) / 2.0;
  }
  camera.validate(source);
  return camera;
}

inline double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Nearest-rank percentile (q in [0, 1]).
inline double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t rank = std::size_t(std::ceil(q * double(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// A world named on the command line: a file (OctoMap or scene), or "generated" / "generated:SEED" for the
// synthetic 40 × 30 × 3 m map at 5 cm (engine/synthetic_world.h).
inline bool is_generated_world(const std::string& spec) { return spec.rfind("generated", 0) == 0; }

inline World load_bench_world(const std::string& spec, const std::string& bounds_text, const std::string& source) {
  if (!is_generated_world(spec)) {
    std::optional<Eigen::AlignedBox3d> bounds;
    if (!bounds_text.empty()) bounds = parse_bounds(bounds_text, "--bounds");
    return load_world(spec, bounds);
  }
  SyntheticMapSpec map;
  if (spec != "generated") {
    const std::string seed = spec.size() > 10 && spec[9] == ':' ? spec.substr(10) : "";
    if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos || seed.size() > 18)
      throw InputError(source, 0, "world", spec, "a file, \"generated\" or \"generated:SEED\" (SEED a decimal integer)");
    map.seed = std::stoull(seed);
  }
  if (!bounds_text.empty())
    throw InputError(source, 0, "bounds", bounds_text, "no --bounds with a generated world (it sets its own)");
  return make_synthetic_map(map);
}

// A short name for tables: the file's stem, or the spec of a generated world.
inline std::string world_label(const std::string& spec) {
  if (is_generated_world(spec)) return spec;
  const auto slash = spec.find_last_of('/');
  std::string stem = slash == std::string::npos ? spec : spec.substr(slash + 1);
  const auto dot = stem.find_last_of('.');
  return dot == std::string::npos ? stem : stem.substr(0, dot);
}

}  // namespace vantage::bench
