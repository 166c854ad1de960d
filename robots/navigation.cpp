#include "robots/navigation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

namespace vantage::robots {

NavigationGrid footprint_map(const World& world, const RobotDescription& robot, double step) {
  return project_world(world, step, world.origin().z() + 2 * world.resolution(),
                       std::min(robot.body_height, world.bounds().max().z()), robot.body_radius);
}

std::optional<Eigen::Vector2i> NavigationGrid::cell_of(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2i c = ((xy - origin) / step).array().floor().cast<int>();
  if (!contains(c)) return std::nullopt;
  return c;
}

NavigationGrid project_world(const World& world, double step, double slice_min_z, double slice_max_z,
                             double body_radius, double max_unknown_fraction) {
  NavigationGrid grid;
  grid.origin = world.origin().head<2>();
  grid.step = step;
  const Eigen::Vector3d extent = world.bounds().sizes();
  grid.nx = int(std::ceil(extent.x() / step - 1e-9));
  grid.ny = int(std::ceil(extent.y() / step - 1e-9));
  std::vector<int> solid(std::size_t(grid.nx) * grid.ny, 0), unknown(solid.size(), 0), total(solid.size(), 0);
  const double res = world.resolution();
  const int z0 = std::max(0, int(std::floor((slice_min_z - world.origin().z()) / res)));
  const int z1 = std::min(world.dims().z(), int(std::ceil((slice_max_z - world.origin().z()) / res)));
  for (int y = 0; y < world.dims().y(); ++y)
    for (int x = 0; x < world.dims().x(); ++x) {
      const Eigen::Vector3d c = world.centre({x, y, 0});
      const auto cell = grid.cell_of(c.head<2>());
      if (!cell) continue;
      const std::size_t k = std::size_t(cell->y()) * grid.nx + cell->x();
      for (int z = z0; z < z1; ++z) {
        const Cell v = world.at({x, y, z});
        ++total[k];
        if (v.is_solid()) ++solid[k];
        else if (v.label == Label::unknown) ++unknown[k];
      }
    }
  grid.cells.assign(solid.size(), NavCell::free);
  const int r = int(std::ceil(body_radius / step));
  for (int y = 0; y < grid.ny; ++y)
    for (int x = 0; x < grid.nx; ++x) {
      const std::size_t k = std::size_t(y) * grid.nx + x;
      if (total[k] > 0 && unknown[k] > max_unknown_fraction * total[k]) grid.cells[k] = NavCell::unknown;
      const Eigen::Vector2d centre = grid.centre({x, y});
      // The footprint must stay inside the map.
      const Eigen::Vector2d lo = centre - grid.origin, hi = grid.origin + extent.head<2>() - centre;
      if (lo.minCoeff() < body_radius || hi.minCoeff() < body_radius) grid.cells[k] = NavCell::blocked;
    }
  for (int y = 0; y < grid.ny; ++y)
    for (int x = 0; x < grid.nx; ++x) {
      if (solid[std::size_t(y) * grid.nx + x] == 0) continue;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const Eigen::Vector2i n(x + dx, y + dy);
          if (!grid.contains(n) || std::hypot(dx, dy) * step > body_radius + 1e-9) continue;
          grid.cells[std::size_t(n.y()) * grid.nx + n.x()] = NavCell::blocked;
        }
    }
  return grid;
}

namespace {

constexpr int kMoves[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

bool passable(const NavigationGrid& grid, const Eigen::Vector2i& c, bool allow_unknown) {
  const NavCell cell = grid.at(c);
  return cell == NavCell::free || (allow_unknown && cell == NavCell::unknown);
}

double octile(const Eigen::Vector2i& a, const Eigen::Vector2i& b, double step) {
  const double dx = std::abs(a.x() - b.x()), dy = std::abs(a.y() - b.y());
  return step * (std::max(dx, dy) + (std::numbers::sqrt2 - 1) * std::min(dx, dy));
}

// Dijkstra when goal is empty, A* towards goal otherwise; fills dist and parent.
void search(const NavigationGrid& grid, const Eigen::Vector2i& start, const std::optional<Eigen::Vector2i>& goal,
            bool allow_unknown, std::vector<double>& dist, std::vector<int>& parent) {
  const double inf = std::numeric_limits<double>::infinity();
  dist.assign(grid.cells.size(), inf);
  parent.assign(grid.cells.size(), -1);
  if (!grid.contains(start)) return;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const auto index = [&](const Eigen::Vector2i& c) { return c.y() * grid.nx + c.x(); };
  const auto h = [&](const Eigen::Vector2i& c) { return goal ? octile(c, *goal, grid.step) : 0.0; };
  dist[std::size_t(index(start))] = 0;
  open.push({h(start), index(start)});
  while (!open.empty()) {
    const auto [f, k] = open.top();
    open.pop();
    const Eigen::Vector2i c(k % grid.nx, k / grid.nx);
    if (f > dist[std::size_t(k)] + h(c) + 1e-12) continue;
    if (goal && c == *goal) return;
    for (const auto& m : kMoves) {
      const Eigen::Vector2i n(c.x() + m[0], c.y() + m[1]);
      if (!grid.contains(n) || !passable(grid, n, allow_unknown)) continue;
      // A diagonal step may not cut the corner of a cell the robot could not stand on.
      if (m[0] != 0 && m[1] != 0 &&
          (!passable(grid, {c.x() + m[0], c.y()}, allow_unknown) || !passable(grid, {c.x(), c.y() + m[1]}, allow_unknown)))
        continue;
      const double nd = dist[std::size_t(k)] + grid.step * ((m[0] != 0 && m[1] != 0) ? std::numbers::sqrt2 : 1.0);
      const int nk = index(n);
      if (nd < dist[std::size_t(nk)] - 1e-12) {
        dist[std::size_t(nk)] = nd;
        parent[std::size_t(nk)] = k;
        open.push({nd + h(n), nk});
      }
    }
  }
}

}  // namespace

std::vector<double> navigation_function(const NavigationGrid& grid, const Eigen::Vector2i& start, bool allow_unknown) {
  std::vector<double> dist;
  std::vector<int> parent;
  search(grid, start, std::nullopt, allow_unknown, dist, parent);
  return dist;
}

std::optional<Path> a_star(const NavigationGrid& grid, const Eigen::Vector2i& start, const Eigen::Vector2i& goal,
                           bool allow_unknown) {
  if (!grid.contains(start) || !grid.contains(goal)) return std::nullopt;
  if (goal != start && !passable(grid, goal, allow_unknown)) return std::nullopt;
  std::vector<double> dist;
  std::vector<int> parent;
  search(grid, start, goal, allow_unknown, dist, parent);
  const int g = goal.y() * grid.nx + goal.x();
  if (!std::isfinite(dist[std::size_t(g)])) return std::nullopt;
  Path path;
  path.length = dist[std::size_t(g)];
  for (int k = g; k != -1; k = parent[std::size_t(k)]) path.cells.push_back({k % grid.nx, k / grid.nx});
  std::reverse(path.cells.begin(), path.cells.end());
  return path;
}

}  // namespace vantage::robots
