#include "planners/mpc_exploration/exploration_grid.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <queue>

namespace vantage::planners::mpc_exploration {

PlanarGrid PlanarGrid::covering(const World& world, double cell) {
  PlanarGrid grid;
  const Eigen::AlignedBox3d box = world.bounds();
  grid.origin = box.min().head<2>();
  grid.cell = cell;
  grid.nx = int(std::ceil(box.sizes().x() / cell - 1e-9));
  grid.ny = int(std::ceil(box.sizes().y() / cell - 1e-9));
  return grid;
}

std::optional<std::size_t> PlanarGrid::index(double x, double y) const {
  const double fi = std::floor((x - origin.x()) / cell), fj = std::floor((y - origin.y()) / cell);
  if (!(fi >= 0 && fj >= 0 && fi < nx && fj < ny)) return std::nullopt;
  return std::size_t(fj) * std::size_t(nx) + std::size_t(fi);
}

Eigen::Vector2d PlanarGrid::centre(std::size_t index) const {
  const double i = double(index % std::size_t(nx)), j = double(index / std::size_t(nx));
  return origin + Eigen::Vector2d(i + 0.5, j + 0.5) * cell;
}

std::vector<std::uint8_t> obstacle_cells(const World& world, const PlanarGrid& grid, double min_z, double max_z) {
  std::vector<std::uint8_t> obstacles(grid.size(), 0);
  const double res = world.resolution();
  const Eigen::Vector3d& origin = world.origin();
  const int k0 = std::max(0, int(std::floor((min_z - origin.z()) / res)));
  const int k1 = std::min(world.dims().z() - 1, int(std::floor((max_z - origin.z()) / res)));
  for (int k = k0; k <= k1; ++k)
    for (int j = 0; j < world.dims().y(); ++j)
      for (int i = 0; i < world.dims().x(); ++i) {
        const Eigen::Vector3i v(i, j, k);
        if (!world.at(v).is_solid()) continue;
        const Eigen::Vector3d c = world.centre(v);
        if (const auto cell = grid.index(c.x(), c.y())) obstacles[*cell] = 1;
      }
  return obstacles;
}

std::vector<float> obstacle_distance(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles) {
  std::vector<float> distance(grid.size(), std::numeric_limits<float>::infinity());
  bool any = false;
  cv::Mat free_cells(grid.ny, grid.nx, CV_8UC1);
  for (std::size_t n = 0; n < grid.size(); ++n) {
    free_cells.data[n] = obstacles[n] ? 0 : 255;
    any = any || obstacles[n];
  }
  if (!any) return distance;
  cv::Mat cells;
  cv::distanceTransform(free_cells, cells, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (std::size_t n = 0; n < grid.size(); ++n) distance[n] = cells.at<float>(int(n / grid.nx), int(n % grid.nx)) * float(grid.cell);
  return distance;
}

std::vector<float> distance_to_targets(const PlanarGrid& grid, const std::vector<std::uint8_t>& targets,
                                       const std::vector<std::uint8_t>& passable) {
  std::vector<float> distance(grid.size(), std::numeric_limits<float>::infinity());
  using Entry = std::pair<float, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (std::size_t c = 0; c < grid.size(); ++c)
    if (targets[c]) {
      distance[c] = 0;
      open.push({0.0f, c});
    }
  const float straight = float(grid.cell), diagonal = float(grid.cell * std::sqrt(2.0));
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > distance[c]) continue;
    const int i = int(c % std::size_t(grid.nx)), j = int(c / std::size_t(grid.nx));
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= grid.nx || nj >= grid.ny) continue;
        const std::size_t n = std::size_t(nj) * std::size_t(grid.nx) + std::size_t(ni);
        if (!passable[n]) continue;
        const float next = d + (di != 0 && dj != 0 ? diagonal : straight);
        if (next < distance[n]) {
          distance[n] = next;
          open.push({next, n});
        }
      }
  }
  return distance;
}

bool line_of_sight(const PlanarGrid& grid, const std::vector<std::uint8_t>& obstacles, std::size_t from, std::size_t to) {
  // Amanatides–Woo over the cells between the two centres.
  int i = int(from % std::size_t(grid.nx)), j = int(from / std::size_t(grid.nx));
  const int ti = int(to % std::size_t(grid.nx)), tj = int(to / std::size_t(grid.nx));
  const int di = ti - i, dj = tj - j;
  const int si = di > 0 ? 1 : -1, sj = dj > 0 ? 1 : -1;
  // From a cell centre, the next x boundary is half a cell away, then one cell; in units of the segment's parameter.
  const double inf = std::numeric_limits<double>::infinity();
  const double step_i = di != 0 ? 1.0 / std::abs(di) : inf, step_j = dj != 0 ? 1.0 / std::abs(dj) : inf;
  double next_i = 0.5 * step_i, next_j = 0.5 * step_j;
  while (i != ti || j != tj) {
    if (next_i < next_j) {
      i += si;
      next_i += step_i;
    } else if (next_j < next_i) {
      j += sj;
      next_j += step_j;
    } else {  // through a corner: both neighbours are crossed at once; either blocks the line
      if (obstacles[std::size_t(j) * std::size_t(grid.nx) + std::size_t(i + si)] ||
          obstacles[std::size_t(j + sj) * std::size_t(grid.nx) + std::size_t(i)])
        return false;
      i += si;
      j += sj;
      next_i += step_i;
      next_j += step_j;
    }
    if ((i != ti || j != tj) && obstacles[std::size_t(j) * std::size_t(grid.nx) + std::size_t(i)]) return false;
  }
  return true;
}

}  // namespace vantage::planners::mpc_exploration
