// A simulated stereo head: a FrameSource that renders the ground-truth world.
//
// The simulation renders the truth from both cameras with the engine, keeps the left pixels that the right
// camera sees too (a match exists), turns their true depth into a disparity d = f·b/z, adds Gaussian noise of
// σ_d pixels, and triangulates back: the point cloud has the depth noise of real stereo, σ_z ≈ z²·σ_d/(f·b).
// Pixels with no surface within the stereo range give free rays up to max_depth (the simulation has perfect
// texture, so no match means nothing there).
#pragma once

#include "robots/robot_description.h"
#include "robots/stereo.h"

#include <random>

namespace vantage::robots {

class SimulatedStereo : public FrameSource {
 public:
  // `truth_renderer` renders the ground truth (any backend); it and `robot` must outlive this. Every
  // `pixel_stride`-th pixel in each direction becomes a ray.
  SimulatedStereo(Evaluator& truth_renderer, const RobotDescription& robot, std::uint64_t seed, int pixel_stride = 2);
  StereoFrame capture(const Pose& left_pose, const Pose& right_pose) override;

 private:
  Evaluator& renderer_;
  const RobotDescription& robot_;
  std::mt19937_64 rng_;
  int stride_;
};

}  // namespace vantage::robots
