// Paper 003's exploration with prediction of the quality of visual localisation: a model-predictive controller
// over a finite library of control sequences for a unicycle (eqs. 11–14), minimising
//   J = w_loc J_loc + w_expl J_expl + w_obs J_obs  (eq. 15, weights renormalised to sum 1)
//   J_loc  = 1 − N(X_{n+H_loc}) / N_max           (eq. 16; N from planners/mpc_exploration/localisation_prediction.h)
//   J_expl = 1 − r²·(cells newly swept over H_p) / (H_p·α·d²/2)   (eq. 17, see below)
//   J_obs  = (1/H_p) Σ_k f_obs(G_dist(X_k))       (eq. 18)
// (optionally, ours, − frontier_weight × the progress along the map towards the nearest unexplored cell over the
// horizon, normalised by the most a sequence can make, added to J_expl; off by default), and applying the first
// control of the best sequence, every step. N counts the points inside the image less the band along its edges
// where the odometry finds no corner (image_border_px), and (ours, stereo_range, off by default) only those whose
// predicted disparity the odometry can measure (robots::measurable_disparities).
//
// Eq. 17 as extracted, (2r²/(H_p α d²)) Σ (g(n) − g(n + H_p)), is the newly explored area over H_p sensor sectors
// (α d²/2 each); it is a gain, so we minimise one minus it (the extraction loses the sign).
//
// The control library (ours; the paper says only "a finite set of predefined sequences"): every control pair
// (u_a, u_b) of speed_levels × turn_levels controls, u_a for the first H_c/2 steps, u_b up to H_c, u_b held to
// H_p, except those that stand still first: 14·15 = 210 sequences with the defaults (138 without the ones that
// turn one way, then the other: turn_back_sequences). The rover drives forwards only (its exploring sensor looks
// ahead). Each step also rates the rest of the last step's plan (its first control done, its last one held a step
// more), so that a plan is kept unless another costs no more.
//
// It is a ViewPlanner: each MPC step is one view of an episode (planners/episode.h). It sees the robot's own pose
// (visual odometry, robots/visual_odometry.h) and map; the truth only scores.
#pragma once

#include "planners/mpc_exploration/exploration_grid.h"
#include "planners/mpc_exploration/exploration_parameters.h"
#include "planners/mpc_exploration/localisation_prediction.h"
#include "planners/view_planner.h"
#include "robots/robot_description.h"

#include <optional>
#include <vector>

namespace vantage::planners::mpc_exploration {

struct Control {
  double v = 0, omega = 0;  // m/s, rad/s
};

struct ControlSequence {
  std::vector<Control> controls;  // one per predicted step (H_p)
};
std::vector<ControlSequence> control_library(const ExplorationParameters& p);

// Eq. 11: one unicycle step of t_e.
PlanarPose unicycle_step(const PlanarPose& pose, const Control& u, double t_e);

// Eq. 18's f_obs: 1 below d_sec, 0 above d_des, a cosine step in between (a step when they are equal).
double obstacle_penalty(double distance, double d_sec, double d_des);

struct StepCosts {
  double j_loc = 0, j_expl = 0, j_obs = 0, j = 0;
  double frontier_progress = 0;  // ours: m gained towards the nearest unexplored cell ÷ (H_p·t_e·v_max)
  int predicted = 0;       // N(X_{n+H_loc})
  int predicted_next = 0;  // N(X_{n+1}): what the next frame's tracking is compared with
};

// What one MPC step decided, for steps.csv.
struct ExplorationStep {
  int step = 0;
  PlanarPose pose;  // where the robot believed it was
  Control control;
  StepCosts costs;
  int tracked_points = 0;  // N_max: the points the odometry tracks now
  double planning_ms = 0;
  std::size_t explored_cells = 0, obstacle_cells = 0;
};

class MpcExplorer : public ViewPlanner {
 public:
  // `parameters` is copied; `robot` must outlive this.
  MpcExplorer(const ExplorationParameters& parameters, const robots::RobotDescription& robot, const World& belief);

  std::string name() const override { return "mpc_exploration"; }
  void observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
               const robots::MapUpdate& update) override;
  PlanStatus progress() const override { return localised_ ? PlanStatus::chose : PlanStatus::no_progress; }
  PlanResult plan(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator,
                  const Termination& termination) override;
  nlohmann::json outcome() const override;

  // Every step so far: what the robot believed at it and, once planned, what it chose.
  const std::vector<ExplorationStep>& history() const { return history_; }
  const PlanarGrid& grid() const { return grid_; }
  const std::vector<std::uint8_t>& explored() const { return explored_; }
  const std::vector<std::uint8_t>& obstacles() const { return obstacles_; }
  std::size_t explored_free_cells() const;  // explored cells the robot's map does not hold as obstacles
  const std::vector<ControlSequence>& library() const { return library_; }

  // The costs of every sequence of the library from `pose` with the current maps and tracked points (the part of
  // plan() the benchmark times), then, after the first plan(), of the rest of the last plan. `evaluator` rates on the robot's map (occlusion mode only).
  std::vector<StepCosts> rate_library(const PlanarPose& pose, const robots::RobotState& robot, Evaluator& evaluator);

 private:
  Pose camera_at(const PlanarPose& pose, const robots::RobotState& robot) const;
  // Sequence s of what rate_library() rates: the library's, then (s = library size) the rest of the last plan.
  const ControlSequence& candidate(std::size_t s) const;

  ExplorationParameters p_;
  const robots::RobotDescription& robot_;
  std::vector<ControlSequence> library_;
  std::optional<ControlSequence> rest_of_plan_;  // the last plan less its first control: rated with the library
  StereoIntrinsics intrinsics_;
  PredictionNoise noise_;
  PlanarGrid grid_;
  double resolution_ = 0;  // of the robot's map
  std::vector<std::uint8_t> explored_, obstacles_;
  std::vector<float> distance_;
  std::vector<float> to_frontier_;  // path length to the nearest unexplored cell (ours, frontier_weight)
  std::vector<TrackedPoint> points_;  // tracked now, with their disparity
  bool localised_ = true;
  std::vector<ExplorationStep> history_;
};

}  // namespace vantage::planners::mpc_exploration
