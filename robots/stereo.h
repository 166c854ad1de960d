// A simulated stereo head and the map update from its point clouds.
//
// The simulation renders the ground-truth world from both cameras with the engine, keeps the left pixels that
// the right camera sees too (a match exists), turns their true depth into a disparity d = f·b/z, adds Gaussian
// noise of σ_d pixels, and triangulates back: the point cloud has the depth noise of real stereo,
// σ_z ≈ z²·σ_d/(f·b). Pixels with no surface within the stereo range give free rays up to max_depth (the
// simulation has perfect texture, so no match means nothing there).
#pragma once

#include "engine/evaluator.h"
#include "robots/robot_description.h"

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace vantage::robots {

struct StereoFrame {
  Pose left_pose;
  std::vector<Eigen::Vector3d> points;         // triangulated hits, world frame
  std::vector<std::uint16_t> point_landmarks;  // per point: the ground-truth landmark id seen (0 = none); only
                                               // the simulated detector may read it
  std::vector<Eigen::Vector3d> free_directions;  // world-frame unit directions of rays without a match in range
  LabelImage left;                               // the left view of the ground truth
};

class SimulatedStereo {
 public:
  // Every `pixel_stride`-th pixel in each direction becomes a ray; the truth world must outlive this.
  SimulatedStereo(const World& truth, const RobotDescription& robot, std::uint64_t seed, int pixel_stride = 2);
  StereoFrame capture(const HeadConfiguration& configuration);
  // A capture from any left-camera pose (the right camera one baseline along its x axis), for planners whose
  // poses carry a roll the head's pan/tilt form cannot express (paper 001's 6-DOF camera pose).
  StereoFrame capture(const Pose& left_pose);
  Evaluator& evaluator() { return *evaluator_; }

 private:
  StereoFrame capture(const Pose& left_pose, const Pose& right_pose);

  const RobotDescription& robot_;
  std::unique_ptr<Evaluator> evaluator_;
  std::mt19937_64 rng_;
  int stride_;
};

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
  float& at(const World& world, const Eigen::Vector3i& v) {
    return values_[(std::size_t(v.z()) * world.dims().y() + v.y()) * world.dims().x() + v.x()];
  }

 private:
  std::vector<float> values_;
};

// Free along each ray, occupied at each hit; within one frame a voxel that is hit is not also cleared, so the
// result does not depend on the order of the rays. Rays end at the world's bounds. Without `evidence`, only
// unknown voxels become free and a hit makes any voxel occupied; with it, each distinct voxel of the frame adds
// one hit or one miss to its log-odds and takes the label they give (a landmark keeps its label while occupied).
MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence = nullptr);

// The voxels a segment crosses, in order (Amanatides–Woo), clipped to the world; the last is the end voxel
// when the end lies inside.
std::vector<Eigen::Vector3i> traverse_segment(const World& world, const Eigen::Vector3d& from,
                                              const Eigen::Vector3d& to);

}  // namespace vantage::robots
