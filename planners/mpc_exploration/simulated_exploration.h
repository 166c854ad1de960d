// Paper 003's exploration in simulation, assembled as `vantage explore` runs it: the ground truth rendered with
// its texture into the rover's stereo head, a simulated unicycle base, stereo visual odometry on the rendered
// pairs (the robot's only localisation), the robot's map built at the odometry's poses, the MPC explorer, and
// the judge that holds the run against the truth. Tests run exactly what the command runs.
#pragma once

#include "planners/episode.h"
#include "planners/mpc_exploration/mpc_explorer.h"
#include "robots/simulated_robot.h"
#include "robots/visual_odometry.h"

#include <memory>
#include <string>
#include <vector>

namespace vantage::planners::mpc_exploration {

// One MPC step against the truth.
struct ExplorationRow {
  ExplorationStep planner;           // what the planner believed and chose
  PlanarPose truth;                  // where the robot really was
  bool odometry_ok = false;          // the odometry estimated the motion into this step
  int matched_from_previous = 0;     // corners of the previous step matched in this one
  int tracked_from_previous = 0;     // of those, PnP inliers (0 when the odometry failed)
  double step_error = 0;             // m: |estimated − true| translation of the motion into this step
  // The true free area is the obstacle-free cells connected to the start. coverage (the and the paper's
  // measure) counts what the robot's own map holds as explored and free, where the robot believes it is: after
  // drift it may exceed true_coverage, which counts the cells really swept from the true poses in the true room.
  double coverage = 0;
  double true_coverage = 0;
};

class SimulatedExploration {
 public:
  // `truth` and `robot` must outlive this; `robot_file` names the robot in errors. Throws InputError before
  // anything runs: a robot whose stereo head is not simulated with rendered images, a start outside the room or
  // in an obstacle.
  SimulatedExploration(const World& truth, const robots::RobotDescription& robot, const std::string& robot_file,
                       const ExplorationParameters& parameters, const EvaluatorFactory& make_backend);
  ~SimulatedExploration();
  // The whole run; `on_step` sees every row once its step has been planned (the last one at the end).
  EpisodeResult run(const std::function<void(const ExplorationRow&)>& on_step = {});

  MpcExplorer& planner() { return *explorer_; }
  robots::BeliefMap& map() { return *map_; }
  Evaluator& evaluator() { return *rater_; }
  const std::vector<ExplorationRow>& rows() const { return rows_; }
  const PlanarGrid& grid() const { return explorer_->grid(); }
  const std::vector<std::uint8_t>& true_obstacles() const { return true_obstacles_; }
  const std::vector<std::uint8_t>& truly_swept() const { return truly_swept_; }
  std::size_t true_free_cells() const { return true_free_cells_; }
  double max_step_error() const;
  bool odometry_lost() const { return odometry_->lost(); }
  const robots::HeadConfiguration& start() const { return start_; }

 private:
  class Scorer;
  void record_step();

  ExplorationParameters p_;
  robots::HeadConfiguration start_;
  std::unique_ptr<robots::BeliefMap> map_;
  std::unique_ptr<Evaluator> truth_renderer_, rater_;
  std::unique_ptr<robots::FrameSource> stereo_;
  std::unique_ptr<robots::SimulatedRobot> body_;
  std::unique_ptr<robots::VisualOdometryRobot> odometry_;
  std::unique_ptr<MpcExplorer> explorer_;
  std::unique_ptr<Scorer> scorer_;
  std::vector<std::uint8_t> true_obstacles_, truly_swept_;
  std::size_t true_free_cells_ = 0;
  std::optional<Pose> previous_true_camera_;
  std::vector<ExplorationRow> rows_;
};

}  // namespace vantage::planners::mpc_exploration
