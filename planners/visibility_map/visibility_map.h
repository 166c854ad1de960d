// The visibility map of paper 000: a 5-D accumulator over sensor configurations (x, y, z, pan, tilt) of the
// votes of every surface point for the configurations that see it well (its visibility sphere).
//
// Discretisation (configurable, documented here because it differs from the paper's 5 cm): x, y on a grid of
// `xy_step` (default 0.1 m) covering the world's footprint; z on the robot's camera heights; pan (the absolute
// camera yaw, waist + head pan) in bins of `orientation_step` (default 18°, centres k·step) over the full
// circle; tilt in bins of the same step, centres at the multiples of the step within the tilt limits, plus the
// limits themselves when they are not multiples (so the head can rate its steepest views).
//
// A surface point is an unknown or solid voxel with a free 6-neighbour. Its votes go to every configuration
// whose position lies at a distance in [R_min, R_max] from it and whose camera (the rating camera's field of
// view) images it: the hollow sphere of the paper with the orientations that face it. The look-up table is
// built once per voxel height; a point's x, y are taken at the centre of its x, y cell (error ≤ xy_step/√2),
// which makes the table's offsets integers and lets every surface point of a cell share one table pass.
#pragma once

#include "engine/camera.h"
#include "engine/world.h"

#include <array>
#include <cstdint>
#include <vector>

namespace vantage::planners::visibility_map {

struct VisibilityGrid {
  Eigen::Vector2d origin{0, 0};  // minimum corner of x, y cell (0, 0)
  double xy_step = 0.1;
  int nx = 0, ny = 0;
  std::vector<double> heights;  // z of each level
  int n_pan = 20;               // pan bin k has centre k·2π/n_pan
  std::vector<double> tilts;    // tilt bin centres
  std::array<int, 5> dims() const { return {nx, ny, int(heights.size()), n_pan, int(tilts.size())}; }
  std::size_t size() const { return std::size_t(nx) * ny * configurations_per_cell(); }
  // Heights × pans × tilts: the cells of one x, y cell, consecutive in index order.
  std::size_t configurations_per_cell() const { return heights.size() * std::size_t(n_pan) * tilts.size(); }
  std::size_t index(int ix, int iy, int iz, int ipan, int itilt) const {
    return (((std::size_t(ix) * ny + iy) * heights.size() + iz) * n_pan + ipan) * tilts.size() + itilt;
  }
  std::array<int, 5> coords(std::size_t index) const;
  double pan(int ipan) const;
  Eigen::Vector3d position(int ix, int iy, int iz) const {
    return {origin.x() + (ix + 0.5) * xy_step, origin.y() + (iy + 0.5) * xy_step, heights[std::size_t(iz)]};
  }
};

// Throws InputError (file "visibility map") for a non-positive step, no heights or no tilt bin in the limits.
VisibilityGrid make_visibility_grid(const World& world, double xy_step, const std::vector<double>& heights,
                                    double orientation_step, double tilt_min, double tilt_max);

struct LutEntry {
  std::int16_t dx, dy;
  std::uint8_t iz, ipan, itilt;
  float range;  // from the configuration's position to the point
};

// table[vz] = the configurations (as offsets from the point's x, y cell) that see a point at the centre of a
// cell at the height of voxel layer vz.
std::vector<std::vector<LutEntry>> build_visibility_lut(const VisibilityGrid& grid, const World& world,
                                                        const Camera& camera, double min_range, double max_range);

// The entries of one table row that share an x, y offset (the table lists them consecutively), with each entry's
// place among the configurations of an x, y cell: (iz·n_pan + ipan)·n_tilt + itilt, so that the grid index of
// entry k for the point in cell (cx, cy) is ((cx + dx)·ny + cy + dy)·(configurations per cell) + slots[k]. A point's
// pass over the table then checks the grid's edges once per offset, not once per entry (the passes are most of
// the visibility map's update and of the probable candidates' votes).
struct LutRuns {
  struct Run {
    std::int16_t dx, dy;
    std::uint32_t begin, end;  // entries [begin, end)
  };
  std::vector<Run> runs;
  std::vector<std::uint32_t> slots;  // per entry
};
LutRuns make_lut_runs(const VisibilityGrid& grid, const std::vector<LutEntry>& entries);

bool is_surface_voxel(const World& world, const Eigen::Vector3i& voxel);

class VisibilityMap {
 public:
  VisibilityMap(const World& world, VisibilityGrid grid, const Camera& camera, double min_range, double max_range);

  // Brings the votes in line with `world`: the first call counts every voxel; later calls look only at the
  // bricks written since the previous call (and their one-voxel rim), adding the votes of new surface points
  // and removing those of vanished ones.
  void update(const World& world);
  // Forgets everything and counts from scratch (for checking update()).
  void recompute(const World& world);

  const VisibilityGrid& grid() const { return grid_; }
  const std::vector<std::int32_t>& votes() const { return votes_; }
  std::int64_t surface_points() const { return surface_points_; }
  const std::vector<std::vector<LutEntry>>& lut() const { return lut_; }
  const LutRuns& lut_runs(int vz) const { return lut_runs_[std::size_t(vz)]; }
  // Adds `delta` times the table of one point (at voxel layer vz, in x, y cell cx, cy).
  void add_point_votes(int cx, int cy, int vz, std::int32_t delta);

 private:
  VisibilityGrid grid_;
  std::vector<std::vector<LutEntry>> lut_;
  std::vector<LutRuns> lut_runs_;  // per voxel layer, of lut_
  Eigen::Vector3i world_dims_;
  std::vector<std::uint8_t> surface_;  // per voxel of the world
  std::vector<std::int32_t> votes_;
  std::int64_t surface_points_ = 0;
  std::uint64_t version_ = 0;
  bool counted_ = false;
  Eigen::Vector3d world_origin_;
  double world_resolution_;
};

// Local maxima of the votes: cells with votes > 0 equal to the maximum over a window of `rotation_window`
// bins in pan (wrapping) and tilt and `translation_window` cells in x, y and z levels (odd sizes). Of a
// plateau, the lowest index is kept and the equal cells within its window dropped. Ascending indices.
std::vector<std::size_t> local_maxima(const VisibilityGrid& grid, const std::vector<std::int32_t>& votes,
                                      int rotation_window, int translation_window);

struct Candidate {
  std::size_t cell;
  Eigen::Vector3d position;
  double pan, tilt;  // absolute camera yaw and tilt
  std::int32_t votes;
};

struct CandidateSet {
  std::vector<Candidate> candidates;  // most votes first, at most max_candidates
  std::size_t nonzero_cells = 0, local_maxima = 0;
  std::size_t clusters = 0;  // distinct x, y among the local maxima (the paper's clusters)
};

CandidateSet extract_candidates(const VisibilityGrid& grid, const std::vector<std::int32_t>& votes,
                                int rotation_window, int translation_window, std::size_t max_candidates);

}  // namespace vantage::planners::visibility_map
