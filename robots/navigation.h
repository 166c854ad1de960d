// Navigation on the 2-D projection of the belief map: the navigation function NF (the path length from the
// robot to every cell, Dijkstra over 8-connected cells) used by the movement cost, and A* for the path that is
// walked.
//
// A cell is blocked when a solid voxel lies in the robot's body slice above it, or within the body radius of
// such a cell or of the map's edge; it is unknown when more than `max_unknown_fraction` of its body slice is
// unknown; free otherwise. NF lets the robot plan through unknown cells (optimistic, to rate far views); A*
// walks only through free cells, so a candidate whose cell cannot be reached through known space is skipped.
#pragma once

#include "engine/world.h"
#include "robots/robot_description.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace vantage::robots {

enum class NavCell : std::uint8_t { free = 0, unknown = 1, blocked = 2 };

struct NavigationGrid {
  Eigen::Vector2d origin{0, 0};  // minimum corner of cell (0, 0)
  double step = 0.1;
  int nx = 0, ny = 0;
  std::vector<NavCell> cells;  // row-major, x fastest
  bool contains(const Eigen::Vector2i& c) const { return c.x() >= 0 && c.y() >= 0 && c.x() < nx && c.y() < ny; }
  NavCell at(const Eigen::Vector2i& c) const { return cells[std::size_t(c.y()) * nx + c.x()]; }
  std::optional<Eigen::Vector2i> cell_of(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d centre(const Eigen::Vector2i& c) const {
    return origin + (c.cast<double>() + Eigen::Vector2d::Constant(0.5)) * step;
  }
};

NavigationGrid project_world(const World& world, double step, double slice_min_z, double slice_max_z,
                             double body_radius, double max_unknown_fraction = 0.5);

// Path length (m) from `start` to every cell over cells that are not blocked (and not unknown unless
// allow_unknown); +inf where unreachable. The start cell counts as passable whatever it holds.
std::vector<double> navigation_function(const NavigationGrid& grid, const Eigen::Vector2i& start, bool allow_unknown);

struct Path {
  std::vector<Eigen::Vector2i> cells;  // start first, goal last
  double length = 0;                   // m
};

// The 2-D navigation map of a world for the robot's body: the slice from above the floor layer to the body's
// height, inflated by its radius. A planner's map (of its belief) and a simulated walk's safety stop (of the
// truth) use the same one, so that their cells line up.
NavigationGrid footprint_map(const World& world, const RobotDescription& robot, double step);

// A* with the octile heuristic over the same moves and costs as navigation_function; nothing when unreachable.
std::optional<Path> a_star(const NavigationGrid& grid, const Eigen::Vector2i& start, const Eigen::Vector2i& goal,
                           bool allow_unknown);

}  // namespace vantage::robots
