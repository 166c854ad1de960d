// The robot's map and its one update path from stereo frames: points → occupancy evidence (OctoMap's log-odds
// sensor model, or the hard rule) → the labels of the engine world that planners rate views in. The engine's
// evaluators pick the changed bricks up incrementally, so a planner's next rating sees the new map.
#pragma once

#include "robots/stereo.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace vantage::robots {

struct MapUpdate {
  std::int64_t newly_free = 0, newly_occupied = 0;
  std::vector<Eigen::Vector3i> hit_voxels;  // distinct voxels that received a hit
  std::vector<double> hit_ranges;           // their range from the left optical centre
};

// Occupancy evidence per voxel of a belief world, with OctoMap's sensor model and its default parameters (hit
// 0.7, miss 0.4, clamping 0.1192 … 0.971, occupied above 0.5) in log-odds. Without it a single noisy stereo point
// in free air made a voxel occupied for good (we counted ~300 such voxels per 5 cm layer of the search room
// after 10 views, each blocking a body-radius disc of the navigation map); with it later rays through the
// voxel clear it again, as in OctoMap. Dense over the world's voxels (the planners' worlds are a few million).
class OccupancyLogOdds {
 public:
  static constexpr float hit = 0.8473f, miss = -0.4055f, clamp_min = -1.9924f, clamp_max = 3.5115f;
  // Known voxels start clamped: free at clamp_min, solid at clamp_max; unknown ones carry no evidence yet.
  explicit OccupancyLogOdds(const World& belief);
  float& at(const World& world, const Eigen::Vector3i& v) { return values_[std::size_t(world.voxel_index(v))]; }

 private:
  std::vector<float> values_;
};

// Free along each ray, occupied at each hit; within one frame a voxel that is hit is not also cleared, so the
// result does not depend on the order of the rays. Rays walk the engine's voxel traversal (engine/voxel_walk.h)
// from the camera, which must lie inside the world, and end at the world's bounds. Without `evidence`, only
// unknown voxels become free and a hit makes any voxel occupied; with it, each distinct voxel of the frame adds
// one hit or one miss to its log-odds and takes the label they give (a landmark keeps its label while occupied).
// `scratch`: one byte per voxel, zero (or empty: it is then sized), left zero again; passing the same vector frame after
// frame saves clearing a whole world's worth each time.
MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence = nullptr,
                          std::vector<std::uint8_t>* scratch = nullptr);

enum class SensorModel {
  log_odds,  // OccupancyLogOdds: stray hits are cleared by later misses
  hard,      // a hit is occupied for good, a miss frees only unknown voxels
};

// The robot's belief: the engine world and its occupancy evidence, updated only through integrate().
class BeliefMap {
 public:
  // `max_depth`: how far a ray without a match is taken to be free (the stereo range).
  BeliefMap(World world, SensorModel model, double max_depth);
  BeliefMap(const BeliefMap&) = delete;  // evaluators keep a reference to world()
  BeliefMap& operator=(const BeliefMap&) = delete;

  World& world() { return world_; }
  const World& world() const { return world_; }
  MapUpdate integrate(const StereoFrame& frame);

 private:
  World world_;
  std::optional<OccupancyLogOdds> evidence_;
  double max_depth_;
  std::vector<std::uint8_t> marks_;  // integrate_frame's scratch
};

}  // namespace vantage::robots
