#include "robots/simulated_robot.h"

#include "robots/rendered_stereo.h"
#include "robots/simulated_stereo.h"

namespace vantage::robots {

std::unique_ptr<FrameSource> make_simulated_head(Evaluator& truth_renderer, const World& truth,
                                                 const RobotDescription& robot, std::uint64_t seed, int pixel_stride) {
  if (robot.stereo.simulation == StereoSimulation::rendered_images)
    return std::make_unique<RenderedStereo>(truth_renderer, truth, robot.stereo, pixel_stride);
  return std::make_unique<SimulatedStereo>(truth_renderer, robot, seed, pixel_stride);
}

SimulatedRobot::SimulatedRobot(const World& truth, const RobotDescription& robot, FrameSource& stereo,
                               const HeadConfiguration& start, double navigation_step)
    : truth_(truth), robot_(robot), stereo_(stereo), navigation_step_(navigation_step), head_(start) {}

RobotState SimulatedRobot::state() const {
  return {head_, camera_ ? *camera_ : left_camera_pose(robot_, head_), walked_};
}

MotionResult SimulatedRobot::execute(const Motion& motion) {
  if (motion.left_camera) {
    // Reached at once (the posture is the planner's business); the head's position follows the camera, so
    // that trajectories show where the views were taken.
    camera_ = motion.left_camera;
    const Eigen::Vector3d c = camera_->translation();
    head_.x = c.x();
    head_.y = c.y();
    head_.z = c.z();
    return {};
  }
  camera_.reset();
  head_ = motion.head;
  MotionResult result;
  result.walked = motion.path_length;
  if (motion.path.size() > 1) {
    if (!truth_navigation_) truth_navigation_ = footprint_map(truth_, robot_, navigation_step_);
    const NavigationGrid& nav = *truth_navigation_;
    std::vector<Eigen::Vector2i> cells;
    for (const Eigen::Vector2d& waypoint : motion.path) {
      const auto cell = nav.cell_of(waypoint);
      if (!cell) throw std::logic_error("SimulatedRobot: a waypoint outside the room");
      cells.push_back(*cell);
    }
    for (std::size_t k = 1; k < cells.size(); ++k) {
      if (nav.at(cells[k]) != NavCell::blocked) continue;
      result.completed = false;
      result.blocked = motion.path[k];
      result.walked = 0;
      for (std::size_t j = 1; j < k; ++j) result.walked += (cells[j] - cells[j - 1]).cast<double>().norm() * nav.step;
      const Eigen::Vector2d stop = nav.centre(cells[k - 1]);
      head_.x = stop.x();
      head_.y = stop.y();
      break;
    }
  }
  walked_ += result.walked;
  return result;
}

StereoFrame SimulatedRobot::capture() {
  if (camera_) return stereo_.capture(*camera_, right_camera_of(robot_.stereo, *camera_));
  return stereo_.capture(left_camera_pose(robot_, head_), right_camera_pose(robot_, head_));
}

}  // namespace vantage::robots
