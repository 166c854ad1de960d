// A large, OctoMap-like map generated in code for benchmarks: a storey of randomly sized rooms (walls with door
// gaps, floor, furniture boxes) with regions a robot has not observed yet (whole rooms, the space over some rooms
// and shadows behind furniture are unknown). Deterministic by seed, so every tool benchmarks the same map without
// shipping a large file.
#pragma once

#include "engine/world.h"

#include <cstdint>

namespace vantage {

struct SyntheticMapSpec {
  double size_x = 40.0, size_y = 30.0, size_z = 3.0;  // metres
  double resolution = 0.05;                           // metres
  double wall_height = 2.6;                           // metres, the storey's walls
  std::uint64_t seed = 1;
};

// Throws InputError for a non-positive or non-finite size or resolution, or a map smaller than one 4 m room.
World make_synthetic_map(const SyntheticMapSpec& spec);

}  // namespace vantage
