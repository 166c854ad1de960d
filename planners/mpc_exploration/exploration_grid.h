// The 2-D maps of paper 003 (Section 2.2): the robot's 3-D map projected onto cells of r (0.2 m): an obstacle map,
// its distance map G_dist (eq. 18), and the 0/1 exploration map G (eq. 17), whose cells are swept by the
// exploring sensor (range d, opening α) along the trajectory.
#pragma once

#include "engine/world.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace vantage::planners::mpc_exploration {

struct PlanarPose {
  double x = 0, y = 0, heading = 0;  // m, m, rad
};

// Cells of `cell` over the (x, y) extent of a world, row-major, x fastest.
struct PlanarGrid {
  Eigen::Vector2d origin{0, 0};
  double cell = 0.2;
  int nx = 0, ny = 0;
  static PlanarGrid covering(const World& world, double cell);
  std::size_t size() const { return std::size_t(nx) * std::size_t(ny); }
  std::optional<std::size_t> index(double x, double y) const;
  Eigen::Vector2d centre(std::size_t index) const;
};

// 1 where the column above a cell holds a solid voxel between min_z and max_z (the robot's body slice).
std::vector<std::uint8_t> obstacle_cells(const World& world, const PlanarGrid& grid, double min_z, double max_z);

// Distance (m) from each cell's centre to the nearest obstacle cell's centre (exact Euclidean transform; a map
// without obstacles is infinitely far from one).
std::vector<float> obstacle_distance(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles);

// Calls visit(index) for every cell whose centre lies within `range` of the sensor at `pose` and within half the
// `opening` of its heading, and that the sensor sees: no obstacle cell lies strictly between (a 2-D walk of the
// cells the line of sight crosses); the first obstacle cell on a line is seen.
template <typename Visit>
void for_each_swept_cell(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles, const PlanarPose& pose,
                         double range, double opening, Visit&& visit);

// The path length (m, 8-connected moves) from each cell to the nearest cell in `targets` over cells `passable`;
// +inf where none can be reached.
std::vector<float> distance_to_targets(const PlanarGrid& grid, const std::vector<std::uint8_t>& targets,
                                       const std::vector<std::uint8_t>& passable);

// True when no obstacle cell other than the end cells lies on the segment between two cell centres.
bool line_of_sight(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles, std::size_t from, std::size_t to);

// --- implementation of the template ---
template <typename Visit>
void for_each_swept_cell(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles, const PlanarPose& pose,
                         double range, double opening, Visit&& visit) {
  const auto from = grid.index(pose.x, pose.y);
  if (!from) return;
  const double half = opening / 2, cos_half = std::cos(half);
  const Eigen::Vector2d axis(std::cos(pose.heading), std::sin(pose.heading));
  // The sector's bounding box: the apex, the two edge ends and, where the arc crosses an axis direction, its extreme.
  Eigen::Vector2d lo(pose.x, pose.y), hi = lo;
  const auto extend = [&](double angle) {
    const Eigen::Vector2d p(pose.x + range * std::cos(angle), pose.y + range * std::sin(angle));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  extend(pose.heading - half);
  extend(pose.heading + half);
  for (int k = -4; k <= 4; ++k) {
    const double angle = k * 1.5707963267948966;
    double off = std::remainder(angle - pose.heading, 6.283185307179586);
    if (std::abs(off) <= half) extend(angle);
  }
  const int i0 = std::max(0, int(std::floor((lo.x() - grid.origin.x()) / grid.cell)));
  const int j0 = std::max(0, int(std::floor((lo.y() - grid.origin.y()) / grid.cell)));
  const int i1 = std::min(grid.nx - 1, int(std::floor((hi.x() - grid.origin.x()) / grid.cell)));
  const int j1 = std::min(grid.ny - 1, int(std::floor((hi.y() - grid.origin.y()) / grid.cell)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::size_t index = std::size_t(j) * std::size_t(grid.nx) + std::size_t(i);
      const Eigen::Vector2d d = grid.centre(index) - Eigen::Vector2d(pose.x, pose.y);
      const double distance = d.norm();
      if (distance > range) continue;
      if (distance > 1e-9 && d.dot(axis) < cos_half * distance) continue;  // the sensor's own cell is in
      if (line_of_sight(grid, obstacles, *from, index)) visit(index);
    }
}

}  // namespace vantage::planners::mpc_exploration
