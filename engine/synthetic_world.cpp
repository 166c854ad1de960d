#include "engine/synthetic_world.h"

#include "engine/error.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace vantage {

World make_synthetic_map(const SyntheticMapSpec& spec) {
  auto check = [](double value, double minimum, const char* field) {
    if (!std::isfinite(value) || value < minimum)
      throw InputError("synthetic map", 0, field, std::to_string(value),
                       "a finite value of at least " + std::to_string(minimum));
  };
  check(spec.resolution, 1e-3, "resolution");
  check(spec.size_x, 4.0, "size_x");
  check(spec.size_y, 4.0, "size_y");
  check(spec.size_z, 1.0, "size_z");
  check(spec.wall_height, spec.resolution, "wall_height");

  World world = World::covering(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d(spec.size_x, spec.size_y, spec.size_z)),
                                spec.resolution, Cell::free());
  const Eigen::Vector3i dims = world.dims();
  const double res = spec.resolution;
  auto vox = [res](double metres) { return int(std::lround(metres / res)); };
  std::mt19937_64 rng(spec.seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };

  // Room boundaries along x and y: cuts 4–7 m apart, so rooms are office-sized and the count grows with the map.
  auto cuts = [&](int extent) {
    std::vector<int> result{0};
    while (true) {
      const int next = result.back() + vox(uniform(4.0, 7.0));
      if (next >= extent - vox(3.0)) break;
      result.push_back(next);
    }
    result.push_back(extent - 1);
    return result;
  };
  const std::vector<int> xs = cuts(dims.x()), ys = cuts(dims.y());
  const int wall_top = std::min(dims.z(), vox(spec.wall_height));
  const int thick = std::max(1, vox(0.1));
  const int door = vox(1.0);
  const Cell occupied = Cell::occupied(), unknown = Cell::unknown();

  // Rooms first (their unknown regions), so walls, floor and furniture written later stay known.
  for (std::size_t rx = 0; rx + 1 < xs.size(); ++rx)
    for (std::size_t ry = 0; ry + 1 < ys.size(); ++ry) {
      const Eigen::Vector3i lo(xs[rx], ys[ry], 0), hi(xs[rx + 1], ys[ry + 1], dims.z());
      const double draw = uniform(0.0, 1.0);
      if (draw < 0.15) {
        world.fill(lo, hi, unknown);  // never entered
        continue;
      }
      if (draw < 0.45) world.fill({lo.x(), lo.y(), wall_top}, hi, unknown);  // above the walls: not yet seen
      const int furniture = int(uniform(2.0, 7.0));
      for (int f = 0; f < furniture; ++f) {
        const int sx = vox(uniform(0.4, 1.6)), sy = vox(uniform(0.4, 1.6)), sz = vox(uniform(0.4, 1.8));
        const int w = hi.x() - lo.x() - 2 * thick - sx, d = hi.y() - lo.y() - 2 * thick - sy;
        if (w <= 0 || d <= 0) continue;
        const int x0 = lo.x() + thick + int(uniform(0.0, double(w))), y0 = lo.y() + thick + int(uniform(0.0, double(d)));
        const Eigen::Vector3i box_lo(x0, y0, 1), box_hi(x0 + sx, y0 + sy, 1 + sz);
        // The far side of some furniture was never observed: an unknown shell one box-depth behind it.
        if (uniform(0.0, 1.0) < 0.5) world.fill(box_lo + Eigen::Vector3i(sx, 0, 0), box_hi + Eigen::Vector3i(sx, 0, 0), unknown);
        world.fill(box_lo, box_hi, occupied);
      }
    }
  world.fill({0, 0, 0}, {dims.x(), dims.y(), 1}, occupied);  // floor
  // Walls on every cut, each wall segment between two cuts with a door gap at a random place.
  for (int x : xs)
    for (std::size_t ry = 0; ry + 1 < ys.size(); ++ry) {
      const int x0 = std::min(x, dims.x() - thick);
      world.fill({x0, ys[ry], 0}, {x0 + thick, ys[ry + 1] + thick, wall_top}, occupied);
      if (x == 0 || x == dims.x() - 1) continue;
      const int gap = ys[ry] + thick + int(uniform(0.0, double(ys[ry + 1] - ys[ry] - door - 2 * thick)));
      world.fill({x0, gap, 1}, {x0 + thick, gap + door, std::min(wall_top, vox(2.0))}, Cell::free());
    }
  for (int y : ys)
    for (std::size_t rx = 0; rx + 1 < xs.size(); ++rx) {
      const int y0 = std::min(y, dims.y() - thick);
      world.fill({xs[rx], y0, 0}, {xs[rx + 1] + thick, y0 + thick, wall_top}, occupied);
      if (y == 0 || y == dims.y() - 1) continue;
      const int gap = xs[rx] + thick + int(uniform(0.0, double(xs[rx + 1] - xs[rx] - door - 2 * thick)));
      world.fill({gap, y0, 1}, {gap + door, y0 + thick, std::min(wall_top, vox(2.0))}, Cell::free());
    }
  return world;
}

}  // namespace vantage
