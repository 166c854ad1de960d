// Random camera poses in the free space of a world, for benchmarks and randomised tests.
#pragma once

#include "engine/camera.h"
#include "engine/world.h"

#include <cstdint>
#include <random>
#include <vector>

namespace vantage {

struct PoseSampling {
  // Optical centres are drawn uniformly in the world's bounds shrunk by `margin`, restricted to z in
  // [min_height, max_height] when those are finite, and kept only when they fall in a free voxel.
  double margin = 0.0;
  double min_height = -std::numeric_limits<double>::infinity();
  double max_height = std::numeric_limits<double>::infinity();
  // Pan uniform in [−π, π); tilt uniform in [−max_tilt, max_tilt] (radians); no roll.
  double max_tilt = 0.5;
};

// A rotation drawn uniformly (Shoemake's method) from `rng`, so that seeded tests and benchmarks repeat
// exactly; Eigen's Quaternion::UnitRandom draws from the process-wide std::rand state instead.
Eigen::Quaterniond uniform_random_rotation(std::mt19937_64& rng);

// `count` poses with the optical centre uniform in the world's bounds (kept when in a free voxel) and a uniform
// random orientation (roll included), for randomised tests. Throws InputError when the world has no room.
std::vector<Pose> random_free_poses(const World& world, int count, std::mt19937_64& rng);

// Throws InputError when fewer than `count` free positions turn up in 1000·count draws (a world with no room).
std::vector<Pose> sample_free_poses(const World& world, int count, std::uint64_t seed, const PoseSampling& sampling = {});

}  // namespace vantage
