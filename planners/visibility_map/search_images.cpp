#include "planners/visibility_map/search_images.h"

#include "engine/image_io.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vantage::planners::visibility_map {

namespace {

std::string upscale(int nx, int ny, const std::vector<Rgb>& cells, int scale) {
  const int w = nx * scale, h = ny * scale;
  std::vector<Rgb> pixels(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      pixels[std::size_t(y) * w + x] = cells[std::size_t(ny - 1 - y / scale) * nx + x / scale];  // north up
  return encode_rgb_png(w, h, pixels);
}

}  // namespace

std::string encode_top_down_png(const World& world, const ProbabilityMap& probability,
                                const std::vector<Eigen::Vector2d>& trajectory,
                                const std::vector<Eigen::Vector3i>& true_target_voxels, int scale) {
  const int nx = world.dims().x(), ny = world.dims().y();
  std::vector<Rgb> cells(std::size_t(nx) * ny);
  const std::vector<double> mass = probability.column_mass();
  const double top = std::max(1e-300, *std::max_element(mass.begin(), mass.end()));
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      int solid = 0, unknown = 0;
      for (int z = 2; z < world.dims().z(); ++z) {
        const Cell c = world.at({x, y, z});
        solid += c.is_solid();
        unknown += c.label == Label::unknown;
      }
      Rgb colour = solid > 0 ? Rgb{60, 60, 60} : (unknown * 2 > world.dims().z() ? Rgb{140, 140, 140} : Rgb{230, 230, 230});
      const double p = std::sqrt(mass[std::size_t(y) * nx + x] / top);
      colour.r = std::uint8_t(std::min(255.0, colour.r * (1 - p) + 255 * p));
      colour.g = std::uint8_t(colour.g * (1 - p));
      colour.b = std::uint8_t(colour.b * (1 - p));
      cells[std::size_t(y) * nx + x] = colour;
    }
  for (const Eigen::Vector3i& v : true_target_voxels) cells[std::size_t(v.y()) * nx + v.x()] = {0, 200, 0};
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    // A straight line between consecutive stops (the walked A* path bends round obstacles).
    const Eigen::Vector2d a = trajectory[k], b = trajectory[k + 1 < trajectory.size() ? k + 1 : k];
    const int steps = std::max(1, int((b - a).norm() / world.resolution() * 2));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (double(s) / steps);
      const int x = int((p.x() - world.origin().x()) / world.resolution());
      const int y = int((p.y() - world.origin().y()) / world.resolution());
      if (x >= 0 && y >= 0 && x < nx && y < ny) cells[std::size_t(y) * nx + x] = {0, 0, 255};
    }
  }
  return upscale(nx, ny, cells, scale);
}

std::string encode_visibility_slice_png(const VisibilityMap& map, int level, int scale) {
  const VisibilityGrid& g = map.grid();
  std::vector<double> sum(std::size_t(g.nx) * g.ny, 0.0);
  for (int x = 0; x < g.nx; ++x)
    for (int y = 0; y < g.ny; ++y)
      for (int p = 0; p < g.n_pan; ++p)
        for (int t = 0; t < int(g.tilts.size()); ++t) sum[std::size_t(y) * g.nx + x] += map.votes()[g.index(x, y, level, p, t)];
  const double top = std::max(1.0, *std::max_element(sum.begin(), sum.end()));
  std::vector<Rgb> cells(sum.size());
  for (std::size_t k = 0; k < sum.size(); ++k) {
    const double v = std::clamp(sum[k] / top, 0.0, 1.0) * 3;  // a colour scale, not a value
    cells[k] = {std::uint8_t(255 * std::min(1.0, v)), std::uint8_t(255 * std::clamp(v - 1, 0.0, 1.0)),
                std::uint8_t(255 * std::clamp(v - 2, 0.0, 1.0))};
  }
  return upscale(g.nx, g.ny, cells, scale);
}

}  // namespace vantage::planners::visibility_map
