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
  Evaluator& evaluator() { return *evaluator_; }

 private:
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

// Free along each ray (only unknown voxels become free), occupied at each hit (whatever the voxel was), so the
// result does not depend on the order of the rays. Rays end at the world's bounds.
MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth);

// The voxels a segment crosses, in order (Amanatides–Woo), clipped to the world; the last is the end voxel
// when the end lies inside.
std::vector<Eigen::Vector3i> traverse_segment(const World& world, const Eigen::Vector3d& from,
                                              const Eigen::Vector3d& to);

}  // namespace vantage::robots
