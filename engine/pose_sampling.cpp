#include "engine/pose_sampling.h"

#include "engine/error.h"

#include <cmath>
#include <numbers>
#include <random>

namespace vantage {

Eigen::Quaterniond uniform_random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double u1 = unit(rng), u2 = 2.0 * std::numbers::pi * unit(rng), u3 = 2.0 * std::numbers::pi * unit(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3));
}

std::vector<Pose> random_free_poses(const World& world, int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Pose> poses;
  const Eigen::AlignedBox3d bounds = world.bounds();
  for (std::int64_t draw = 0; int(poses.size()) < count; ++draw) {
    if (draw >= 1000 * std::int64_t(count))
      throw InputError("", 0, "free space", std::to_string(poses.size()) + " of " + std::to_string(count),
                       "enough free voxels to sample camera positions from");
    Pose pose = Pose::Identity();
    pose.translation() = bounds.min() + bounds.sizes().cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    pose.linear() = uniform_random_rotation(rng).toRotationMatrix();
    const auto voxel = world.voxel_at(pose.translation());
    if (voxel && world.at(*voxel).is_free()) poses.push_back(pose);
  }
  return poses;
}

std::vector<Pose> sample_free_poses(const World& world, int count, std::uint64_t seed, const PoseSampling& sampling) {
  if (count < 0) throw InputError("", 0, "count", std::to_string(count), "a pose count >= 0");
  Eigen::Vector3d lo = world.bounds().min() + Eigen::Vector3d::Constant(sampling.margin);
  Eigen::Vector3d hi = world.bounds().max() - Eigen::Vector3d::Constant(sampling.margin);
  lo.z() = std::max(lo.z(), sampling.min_height);
  hi.z() = std::min(hi.z(), sampling.max_height);
  if ((lo.array() >= hi.array()).any())
    throw InputError("", 0, "sampling region", "empty", "a region of the world left after margin and heights");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Pose> poses;
  poses.reserve(std::size_t(count));
  const std::int64_t max_draws = 1000 * std::int64_t(count);
  for (std::int64_t draw = 0; int(poses.size()) < count; ++draw) {
    if (draw >= max_draws)
      throw InputError("", 0, "free space", std::to_string(poses.size()) + " of " + std::to_string(count),
                       "enough free voxels to sample camera positions from");
    const Eigen::Vector3d position = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
    const double pan = (2.0 * unit(rng) - 1.0) * std::numbers::pi;
    const double tilt = (2.0 * unit(rng) - 1.0) * sampling.max_tilt;
    const auto voxel = world.voxel_at(position);
    if (!voxel || !world.at(*voxel).is_free()) continue;
    poses.push_back(pose_from_pan_tilt(position, pan, tilt));
  }
  return poses;
}

}  // namespace vantage
