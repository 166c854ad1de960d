#include "planners/visibility_map/visibility_map.h"

#include "engine/error.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace vantage::planners::visibility_map {

std::array<int, 5> VisibilityGrid::coords(std::size_t index) const {
  std::array<int, 5> c{};
  const auto d = dims();
  for (int a = 4; a >= 0; --a) {
    c[std::size_t(a)] = int(index % std::size_t(d[std::size_t(a)]));
    index /= std::size_t(d[std::size_t(a)]);
  }
  return c;
}

double VisibilityGrid::pan(int ipan) const { return ipan * 2 * std::numbers::pi / n_pan; }

VisibilityGrid make_visibility_grid(const World& world, double xy_step, const std::vector<double>& heights,
                                    double orientation_step, double tilt_min, double tilt_max) {
  if (!(xy_step > 0)) throw InputError("visibility map", 0, "xy_step", quote_number(xy_step), "a positive step (m)");
  if (!(orientation_step > 0 && orientation_step <= std::numbers::pi))
    throw InputError("visibility map", 0, "orientation_step", quote_number(orientation_step), "a step in (0, π]");
  if (heights.empty()) throw InputError("visibility map", 0, "heights", "[]", "at least one camera height");
  VisibilityGrid grid;
  grid.origin = world.origin().head<2>();
  grid.xy_step = xy_step;
  const Eigen::Vector3d extent = world.bounds().sizes();
  grid.nx = int(std::ceil(extent.x() / xy_step - 1e-9));
  grid.ny = int(std::ceil(extent.y() / xy_step - 1e-9));
  grid.heights = heights;
  grid.n_pan = std::max(1, int(std::lround(2 * std::numbers::pi / orientation_step)));
  for (int k = int(std::ceil(tilt_min / orientation_step - 1e-9)); k * orientation_step <= tilt_max + 1e-9; ++k)
    grid.tilts.push_back(k * orientation_step);
  // Bins at the joint limits themselves when they are not multiples of the step (our addition): with 18° steps
  // and HRP-2's [−30°, 45°] the multiples stop at 36°, and the head never rated its steepest look at the floor
  // near its feet (45° + half the field of view reaches 61.5° down instead of 52.5°).
  if (!grid.tilts.empty()) {
    if (grid.tilts.front() - tilt_min > 1e-6) grid.tilts.insert(grid.tilts.begin(), tilt_min);
    if (tilt_max - grid.tilts.back() > 1e-6) grid.tilts.push_back(tilt_max);
  }
  if (grid.tilts.empty())
    throw InputError("visibility map", 0, "tilt limits", quote_number(tilt_min) + ".." + quote_number(tilt_max),
                     "a range holding a multiple of the orientation step");
  if (grid.n_pan > 255 || grid.tilts.size() > 255 || heights.size() > 255)
    throw InputError("visibility map", 0, "orientation_step", quote_number(orientation_step), "at most 255 bins");
  return grid;
}

namespace {

// A point at camera-frame offset c lies ahead of the camera and projects into the image rectangle.
bool projects_into_image(const Camera& camera, const Eigen::Vector3d& c) {
  if (c.z() <= 0) return false;
  const double u = camera.fx * c.x() / c.z() + camera.cx, v = camera.fy * c.y() / c.z() + camera.cy;
  return u >= -0.5 && u < camera.width - 0.5 && v >= -0.5 && v < camera.height - 0.5;
}

}  // namespace

std::vector<std::vector<LutEntry>> build_visibility_lut(const VisibilityGrid& grid, const World& world,
                                                        const Camera& camera, double min_range, double max_range) {
  std::vector<std::vector<LutEntry>> table(std::size_t(world.dims().z()));
  const int reach = int(std::ceil(max_range / grid.xy_step));
  const auto d = grid.dims();
  // The rotation of each pan, tilt bin once, not once per position and point (the table has ~10^8 tests).
  std::vector<Eigen::Matrix3d> camera_R_world;
  for (int ipan = 0; ipan < d[3]; ++ipan)
    for (int itilt = 0; itilt < d[4]; ++itilt)
      camera_R_world.push_back(
          pose_from_pan_tilt(Eigen::Vector3d::Zero(), grid.pan(ipan), grid.tilts[std::size_t(itilt)]).linear().transpose());
  for (int vz = 0; vz < world.dims().z(); ++vz) {
    // The point at the centre of cell (reach, reach): offsets are then cell differences.
    const Eigen::Vector3d point(grid.origin.x() + (reach + 0.5) * grid.xy_step,
                                grid.origin.y() + (reach + 0.5) * grid.xy_step,
                                world.origin().z() + (vz + 0.5) * world.resolution());
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int iz = 0; iz < d[2]; ++iz) {
          const Eigen::Vector3d position(point.x() + dx * grid.xy_step, point.y() + dy * grid.xy_step,
                                         grid.heights[std::size_t(iz)]);
          const double range = (point - position).norm();
          if (range < min_range || range > max_range) continue;
          for (int ipan = 0; ipan < d[3]; ++ipan)
            for (int itilt = 0; itilt < d[4]; ++itilt)
              if (projects_into_image(camera, camera_R_world[std::size_t(ipan * d[4] + itilt)] * (point - position)))
                table[std::size_t(vz)].push_back({std::int16_t(dx), std::int16_t(dy), std::uint8_t(iz),
                                                  std::uint8_t(ipan), std::uint8_t(itilt), float(range)});
        }
  }
  return table;
}

LutRuns make_lut_runs(const VisibilityGrid& grid, const std::vector<LutEntry>& entries) {
  LutRuns table;
  table.slots.reserve(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const LutEntry& e = entries[k];
    if (table.runs.empty() || table.runs.back().dx != e.dx || table.runs.back().dy != e.dy)
      table.runs.push_back({e.dx, e.dy, std::uint32_t(k), std::uint32_t(k)});
    ++table.runs.back().end;
    table.slots.push_back(std::uint32_t(grid.index(0, 0, e.iz, e.ipan, e.itilt)));
  }
  return table;
}

bool is_surface_voxel(const World& world, const Eigen::Vector3i& voxel) {
  if (world.at(voxel).is_free()) return false;
  static const Eigen::Vector3i kNeighbours[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Eigen::Vector3i& n : kNeighbours) {
    const Eigen::Vector3i neighbour = voxel + n;
    if (world.contains(neighbour) && world.at(neighbour).is_free()) return true;
  }
  return false;
}

VisibilityMap::VisibilityMap(const World& world, VisibilityGrid grid, const Camera& camera, double min_range,
                             double max_range)
    : grid_(std::move(grid)),
      lut_(build_visibility_lut(grid_, world, camera, min_range, max_range)),
      world_dims_(world.dims()),
      surface_(std::size_t(world.voxel_count()), 0),
      votes_(grid_.size(), 0),
      world_origin_(world.origin()),
      world_resolution_(world.resolution()) {
  for (const std::vector<LutEntry>& entries : lut_) lut_runs_.push_back(make_lut_runs(grid_, entries));
}

void VisibilityMap::add_point_votes(int cx, int cy, int vz, std::int32_t delta) {
  const LutRuns& table = lut_runs_[std::size_t(vz)];
  const std::size_t per_xy = grid_.configurations_per_cell();
  for (const LutRuns::Run& run : table.runs) {
    const int ix = cx + run.dx, iy = cy + run.dy;
    if (ix < 0 || iy < 0 || ix >= grid_.nx || iy >= grid_.ny) continue;
    std::int32_t* cell_votes = votes_.data() + (std::size_t(ix) * grid_.ny + std::size_t(iy)) * per_xy;
    for (std::uint32_t k = run.begin; k < run.end; ++k) cell_votes[table.slots[k]] += delta;
  }
}

void VisibilityMap::recompute(const World& world) {
  std::fill(surface_.begin(), surface_.end(), 0);
  std::fill(votes_.begin(), votes_.end(), 0);
  surface_points_ = 0;
  counted_ = false;
  update(world);
}

void VisibilityMap::update(const World& world) {
  if (world.dims() != world_dims_ || world.origin() != world_origin_ || world.resolution() != world_resolution_)
    throw std::invalid_argument("VisibilityMap::update: the world's grid differs from the one the map was built for");
  // Per x, y cell and voxel layer, the change in the number of surface points: one table pass each.
  std::unordered_map<std::int64_t, std::int32_t> deltas;
  const auto visit = [&](const Eigen::Vector3i& v) {
    const std::size_t k = (std::size_t(v.z()) * world_dims_.y() + v.y()) * world_dims_.x() + v.x();
    const std::uint8_t now = is_surface_voxel(world, v) ? 1 : 0;
    if (now == surface_[k]) return;
    surface_[k] = now;
    const Eigen::Vector3d c = world.centre(v);
    const int cx = int(std::floor((c.x() - grid_.origin.x()) / grid_.xy_step));
    const int cy = int(std::floor((c.y() - grid_.origin.y()) / grid_.xy_step));
    surface_points_ += now ? 1 : -1;
    deltas[(std::int64_t(v.z()) * grid_.ny + cy) * grid_.nx + cx] += now ? 1 : -1;
  };
  if (!counted_) {
    for (int z = 0; z < world_dims_.z(); ++z)
      for (int y = 0; y < world_dims_.y(); ++y)
        for (int x = 0; x < world_dims_.x(); ++x) visit({x, y, z});
    counted_ = true;
  } else {
    for (const std::int64_t brick : world.changed_bricks_since(version_)) {
      const Eigen::Vector3i lo = (world.brick_coords(brick) * kBrickEdge - Eigen::Vector3i::Ones()).cwiseMax(0);
      const Eigen::Vector3i hi =
          (world.brick_coords(brick) * kBrickEdge + Eigen::Vector3i::Constant(kBrickEdge + 1)).cwiseMin(world_dims_);
      for (int z = lo.z(); z < hi.z(); ++z)
        for (int y = lo.y(); y < hi.y(); ++y)
          for (int x = lo.x(); x < hi.x(); ++x) visit({x, y, z});
    }
  }
  version_ = world.version();
  for (const auto& [key, delta] : deltas) {
    if (delta == 0) continue;
    const int cx = int(key % grid_.nx), cy = int((key / grid_.nx) % grid_.ny), vz = int(key / (std::int64_t(grid_.nx) * grid_.ny));
    add_point_votes(cx, cy, vz, delta);
  }
}

namespace {

// Running maximum along one axis, window of half-width h, wrapping or clipped at the ends.
void max_filter_axis(std::vector<std::int32_t>& data, const std::array<int, 5>& dims, int axis, int h, bool wrap) {
  if (h <= 0 || dims[std::size_t(axis)] <= 1) return;
  std::size_t stride = 1;
  for (int a = 4; a > axis; --a) stride *= std::size_t(dims[std::size_t(a)]);
  const int n = dims[std::size_t(axis)];
  const std::size_t block = stride * std::size_t(n), outer = data.size() / block;
  // Runs of up to `chunk` consecutive cells of each row at a time (contiguous, so the compiler vectorises the
  // maximum) rather than one strided line per cell: the strided gathers were most of the local maxima's time. The
  // copy the window reads from is n × chunk cells, not the whole grid.
  const std::size_t chunk = std::min<std::size_t>(stride, 4096);
  std::vector<std::int32_t> source(std::size_t(n) * chunk);
  for (std::size_t o = 0; o < outer; ++o)
    for (std::size_t c0 = 0; c0 < stride; c0 += chunk) {
      const std::size_t width = std::min(chunk, stride - c0);
      std::int32_t* const first = data.data() + o * block + c0;
      for (int i = 0; i < n; ++i)
        std::copy_n(first + std::size_t(i) * stride, width, source.begin() + std::ptrdiff_t(std::size_t(i) * chunk));
      for (int i = 0; i < n; ++i) {
        std::int32_t* const out = first + std::size_t(i) * stride;
        for (int k = -h; k <= h; ++k) {
          if (k == 0) continue;  // out starts as row i itself
          int j = i + k;
          if (wrap) j = ((j % n) + n) % n;
          else if (j < 0 || j >= n) continue;
          const std::int32_t* const in = source.data() + std::size_t(j) * chunk;
          for (std::size_t c = 0; c < width; ++c) out[c] = std::max(out[c], in[c]);
        }
      }
    }
}

}  // namespace

std::vector<std::size_t> local_maxima(const VisibilityGrid& grid, const std::vector<std::int32_t>& votes,
                                      int rotation_window, int translation_window) {
  if (votes.size() != grid.size()) throw std::invalid_argument("local_maxima: votes do not match the grid");
  if (rotation_window < 1 || rotation_window % 2 == 0)
    throw InputError("visibility map", 0, "rotation_window", std::to_string(rotation_window), "an odd size >= 1");
  if (translation_window < 1 || translation_window % 2 == 0)
    throw InputError("visibility map", 0, "translation_window", std::to_string(translation_window), "an odd size >= 1");
  const int hr = rotation_window / 2, ht = translation_window / 2;
  const auto dims = grid.dims();
  std::vector<std::int32_t> maxima = votes;
  max_filter_axis(maxima, dims, 0, ht, false);
  max_filter_axis(maxima, dims, 1, ht, false);
  max_filter_axis(maxima, dims, 2, ht, false);
  // A full circle of pan bins wraps; a window as wide as the circle would count a bin twice, which is harmless.
  max_filter_axis(maxima, dims, 3, hr, true);
  max_filter_axis(maxima, dims, 4, hr, false);
  std::vector<std::size_t> peaks;
  std::vector<std::uint8_t> kept(votes.size(), 0);
  for (std::size_t i = 0; i < votes.size(); ++i) {
    if (votes[i] <= 0 || votes[i] != maxima[i]) continue;
    // Plateau suppression: drop this cell when an equal, already kept cell lies within its window.
    const auto c = grid.coords(i);
    bool suppressed = false;
    for (int dx = -ht; dx <= ht && !suppressed; ++dx)
      for (int dy = -ht; dy <= ht && !suppressed; ++dy)
        for (int dz = -ht; dz <= ht && !suppressed; ++dz)
          for (int dp = -hr; dp <= hr && !suppressed; ++dp)
            for (int dt = -hr; dt <= hr && !suppressed; ++dt) {
              const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz, t = c[4] + dt;
              const int p = ((c[3] + dp) % dims[3] + dims[3]) % dims[3];
              if (x < 0 || y < 0 || z < 0 || t < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2] || t >= dims[4])
                continue;
              const std::size_t j = grid.index(x, y, z, p, t);
              if (j < i && kept[j] && votes[j] == votes[i]) suppressed = true;
            }
    if (suppressed) continue;
    kept[i] = 1;
    peaks.push_back(i);
  }
  return peaks;
}

CandidateSet extract_candidates(const VisibilityGrid& grid, const std::vector<std::int32_t>& votes,
                                int rotation_window, int translation_window, std::size_t max_candidates) {
  CandidateSet set;
  set.nonzero_cells = std::size_t(std::count_if(votes.begin(), votes.end(), [](std::int32_t v) { return v > 0; }));
  const std::vector<std::size_t> peaks = local_maxima(grid, votes, rotation_window, translation_window);
  set.local_maxima = peaks.size();
  // Clusters: the x, y cells holding peaks. x, y lead the cell index and the peaks ascend, so equal x, y cells
  // are adjacent.
  const std::size_t per_xy = grid.configurations_per_cell();
  for (std::size_t k = 0; k < peaks.size(); ++k)
    if (k == 0 || peaks[k] / per_xy != peaks[k - 1] / per_xy) ++set.clusters;
  // The cap by votes, ties to the lower cell: only the kept peaks become candidates (with windows of 1 every
  // voted cell is a peak, ~10^5 of them).
  std::vector<std::size_t> kept = peaks;
  const auto by_votes = [&](std::size_t a, std::size_t b) { return votes[a] > votes[b] || (votes[a] == votes[b] && a < b); };
  const std::size_t count = std::min(max_candidates, kept.size());
  std::partial_sort(kept.begin(), kept.begin() + std::ptrdiff_t(count), kept.end(), by_votes);
  kept.resize(count);
  for (const std::size_t cell : kept) {
    const auto c = grid.coords(cell);
    set.candidates.push_back({cell, grid.position(c[0], c[1], c[2]), grid.pan(c[3]), grid.tilts[std::size_t(c[4])],
                              votes[cell]});
  }
  return set;
}

}  // namespace vantage::planners::visibility_map
