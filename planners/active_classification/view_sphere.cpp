#include "planners/active_classification/view_sphere.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vantage::planners::active_classification {
namespace {

// The Fibonacci lattice between heights z_low and z_high (z = sin elevation): point i sits at the middle of its
// equal-area band, turned by the golden angle from the one before.
std::vector<Eigen::Vector3d> lattice(int n, double z_low, double z_high) {
  if (n <= 0) throw std::invalid_argument("a view sphere needs at least one direction");
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> directions;
  directions.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double z = z_high - (z_high - z_low) * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double azimuth = golden_angle * i;
    directions.emplace_back(r * std::cos(azimuth), r * std::sin(azimuth), z);
  }
  return directions;
}

}  // namespace

std::vector<Eigen::Vector3d> sphere_directions(int n) { return lattice(n, -1.0, 1.0); }

std::vector<Eigen::Vector3d> hemisphere_directions(int n, double min_elevation) {
  if (!(min_elevation >= 0.0 && min_elevation < std::numbers::pi / 2))
    throw std::invalid_argument("the lowest elevation of the planning hemisphere must lie in [0, 90) deg");
  return lattice(n, std::sin(min_elevation), 1.0);
}

double great_circle_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
  // atan2 of |a×b| and a·b keeps its precision for nearly equal and nearly opposite directions (acos does not).
  return radius * std::atan2(a.cross(b).norm(), a.dot(b));
}

int nearest_direction(const std::vector<Eigen::Vector3d>& directions, const Eigen::Vector3d& direction) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(directions.size()); ++i)
    if (directions[i].dot(direction) > directions[best].dot(direction)) best = i;
  return best;
}

Eigen::Vector3d turned_about_z(const Eigen::Vector3d& direction, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * direction.x() - s * direction.y(), s * direction.x() + c * direction.y(), direction.z()};
}

}  // namespace vantage::planners::active_classification
