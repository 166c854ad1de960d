#include "planners/visibility_map/search_images.h"

#include "engine/figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vantage::planners::visibility_map {

namespace {

namespace colour = figure::colour;
using Mark = figure::LegendItem::Mark;

// Belief classes of a column, drawn pale so that the probability and the marks stand out on them.
const cv::Scalar kSolid(90, 90, 90), kUnknown(160, 215, 245), kFree(255, 255, 255);
constexpr double kShownShare = 0.01;  // columns with at least this share of the top column's mass are coloured

int pixels_per_cell(int nx, int ny, int scale) {
  // Wide enough for the axes and the legend to fit.
  return std::max(scale, figure::readable_scale(std::max(nx, ny)));
}

}  // namespace

std::string encode_top_down_png(const World& world, const ProbabilityMap& probability,
                                const std::vector<Eigen::Vector2d>& trajectory, const std::vector<Eigen::Vector2d>& views,
                                const std::vector<Eigen::Vector3i>& true_target_voxels, int scale) {
  const int nx = world.dims().x(), ny = world.dims().y();
  const double res = world.resolution();
  figure::MapFigure figure("Object search: belief and target probability, top down",
                           world.origin().head<2>(), res, nx, ny, pixels_per_cell(nx, ny, scale));
  const std::vector<double> mass = probability.column_mass();
  const double top = *std::max_element(mass.begin(), mass.end());
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      // The column above the floor (z from 2 voxels up): solid if anything in it is, unknown if most of it is.
      int solid = 0, unknown = 0;
      for (int z = 2; z < world.dims().z(); ++z) {
        const Cell c = world.at({x, y, z});
        solid += c.is_solid();
        unknown += c.label == Label::unknown;
      }
      const double m = mass[std::size_t(y) * nx + x];
      if (top > 0 && m >= kShownShare * top)
        figure.fill_cell(x, y, cv::Scalar(figure::viridis(m / top)));
      else
        figure.fill_cell(x, y, solid > 0 ? kSolid : (unknown * 2 > world.dims().z() ? kUnknown : kFree));
    }
  cv::Mat& plot = figure.plot();
  const int px = figure.pixels_per_cell();
  for (const Eigen::Vector3i& v : true_target_voxels) cv::rectangle(plot, figure.cell(v.x(), v.y()), colour::vermillion, 2);
  // The base's path: a straight line between consecutive stops (the walked A* path bends round obstacles).
  std::vector<cv::Point> path;
  for (const Eigen::Vector2d& stop : trajectory) path.push_back(figure.pixel(stop));
  if (path.size() > 1) cv::polylines(plot, path, false, colour::blue, 2, cv::LINE_AA);
  // Every stop first (grey: a walk the safety stop cut short), then the views over them (black).
  for (std::size_t k = 1; k < path.size(); ++k) cv::circle(plot, path[k], std::max(2, px / 3), colour::grey, cv::FILLED, cv::LINE_AA);
  for (std::size_t k = 1; k < views.size(); ++k)
    cv::circle(plot, figure.pixel(views[k]), std::max(3, px / 2), colour::black, cv::FILLED, cv::LINE_AA);
  if (!path.empty()) {
    cv::circle(plot, path.front(), std::max(5, px), colour::yellow, cv::FILLED, cv::LINE_AA);
    cv::circle(plot, path.front(), std::max(5, px), colour::black, 1, cv::LINE_AA);
  }
  if (const auto best = probability.most_probable()) {
    const cv::Rect cell = figure.cell(best->x(), best->y());
    const cv::Point centre(cell.x + cell.width / 2, cell.y + cell.height / 2);
    cv::drawMarker(plot, centre, colour::reddish_purple, cv::MARKER_TILTED_CROSS, std::max(10, 3 * px), 2, cv::LINE_AA);
  }

  char subtitle[128];
  std::snprintf(subtitle, sizeof subtitle, "%zu views; most probable column holds p = %.3g", views.size(), top);
  figure.set_subtitle(subtitle);
  figure.set_colour_bar(0, top, "p(target in column)");
  figure.add_legend({Mark::swatch, kSolid, "occupied (belief)"});
  figure.add_legend({Mark::swatch, kUnknown, "unknown (belief)"});
  figure.add_legend({Mark::swatch, kFree, "free (belief)"});
  figure.add_legend({Mark::swatch, cv::Scalar(figure::viridis(0.6)), "p >= 1 % of the top column (colour bar)"});
  figure.add_legend({Mark::outline, colour::vermillion, "true target (ground truth)"});
  figure.add_legend({Mark::dot, colour::yellow, "start"});
  figure.add_legend({Mark::dot, colour::black, "view"});
  figure.add_legend({Mark::dot, colour::grey, "safety stop"});
  figure.add_legend({Mark::line, colour::blue, "path between views"});
  figure.add_legend({Mark::line, colour::reddish_purple, "x: most probable column (belief)"});
  return figure.encode_png();
}

std::string encode_visibility_slice_png(const VisibilityMap& map, int level, int scale) {
  const VisibilityGrid& g = map.grid();
  std::vector<double> sum(std::size_t(g.nx) * g.ny, 0.0);
  for (int x = 0; x < g.nx; ++x)
    for (int y = 0; y < g.ny; ++y)
      for (int p = 0; p < g.n_pan; ++p)
        for (int t = 0; t < int(g.tilts.size()); ++t) sum[std::size_t(y) * g.nx + x] += map.votes()[g.index(x, y, level, p, t)];
  const double top = *std::max_element(sum.begin(), sum.end());
  figure::MapFigure figure("Visibility map: votes of the camera positions at one height", g.origin, g.xy_step, g.nx,
                           g.ny, pixels_per_cell(g.nx, g.ny, scale));
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const double v = sum[std::size_t(y) * g.nx + x];
      figure.fill_cell(x, y, v > 0 ? cv::Scalar(figure::viridis(v / std::max(top, 1e-300))) : colour::light_grey);
    }
  char subtitle[160];
  std::snprintf(subtitle, sizeof subtitle, "level %d: camera at z = %.2f m; votes summed over %d pans and %zu tilts",
                level, g.heights[std::size_t(level)], g.n_pan, g.tilts.size());
  figure.set_subtitle(subtitle);
  figure.set_colour_bar(0, top, "votes");
  figure.add_legend({Mark::swatch, colour::light_grey, "no vote (no target voxel seen from here)"});
  return figure.encode_png();
}

}  // namespace vantage::planners::visibility_map
