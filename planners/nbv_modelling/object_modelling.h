// Next-best-view object modelling (paper 001) as a view planner:
// view → the belief's update (the episode's map update: log-odds, or space carving) → landmarks drawn among the known surface
// voxels → next pose (NEWUOA on f_e, or a baseline) → feasibility check → view ...
//
// The belief starts as the room known around the paper's occupancy grid og (the box `grid` of the parameters)
// and unknown inside it (modelling_truth.h builds it in simulation). "Unknown surface" = the unknown voxels of
// the grid box with at least one free 6-neighbour: the unknown boundary that a camera could still carve. Voxels
// enclosed by occupied and unknown ones (the statue's inside) are not surface and never count. Part of it no
// feasible view can ever see (under a chair's seat, seen only through the seat; deep in a pocket): the *visible*
// unknown surface is the part that some pose of feasible_view_sample() has in view and not hidden behind a solid
// voxel of the belief (Evaluator::point_visibility; unknown voxels do not hide). The object is modelled once the
// visible unknown surface falls to stop_fraction of the unknown surface at the start: plan() counts it before it
// chooses the next view (it needs the evaluator) and says done then, so a run that reaches stop.max_views is not
// counted after its last view. After that count, plan() says no_progress when the last view left the number of
// unknown voxels of the box nearly unchanged (nothing more can be perceived under the constraints), and
// no_reachable_view when no feasible pose is found.
//
// Landmarks (paper: "some known voxels are randomly selected"): after each view, landmarks_per_view voxels
// drawn with the run's seed among the hits of that view that are known surface voxels of the grid box
// (occupied, with a free 6-neighbour) become Label::landmark with fresh ids. A view's position joins the
// positions C_p "from which landmarks were detected" when its hits include landmark voxels or it produced new
// landmarks. N_l = ids with at least landmark_min_px pixels in the rating view (the engine's distinct_landmarks).
#pragma once

#include "engine/image_io.h"
#include "planners/nbv_modelling/batched_newuoa.h"
#include "planners/nbv_modelling/feasibility.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "planners/nbv_modelling/objective.h"
#include "planners/view_planner.h"

#include <array>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace vantage::planners::nbv_modelling {

// The voxels whose centre lies in `box`, [first, second) per axis (the grid box's voxels).
std::pair<Eigen::Vector3i, Eigen::Vector3i> grid_voxels(const World& world, const Eigen::AlignedBox3d& box);
// The steps to a voxel's 6 face neighbours.
inline constexpr std::array<std::array<int, 3>, 6> kFaceSteps{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};
// Whether a 6-neighbour of `v` is free (a surface voxel, when v is not).
bool has_free_neighbour(const World& world, const Eigen::Vector3i& v);

struct ModellingView {
  int view = 0;
  PoseVector vector{};   // the executed left-camera pose
  ObjectiveTerms terms;  // f_e and its terms for that pose, on the belief before the view
  int evaluations = 0;   // f_e evaluations that chose it (1 for the baselines: the prediction itself)
  double optimisation_s = 0;
  int starts = 0, newuoa_runs = 0, widest_batch = 0;
  int infeasible_skipped = 0;  // better optima or starts rejected by the feasibility check
  std::vector<NewuoaRun> minima;  // every NEWUOA call of this view
  std::int64_t unknown_surface = 0;  // after the view
  double unknown_surface_fraction = 0;  // of the start's
  int landmarks = 0;                    // in the belief after the view
};

class ObjectModelling : public ViewPlanner {
 public:
  // `map` holds the belief the modelling starts from; `robot` must outlive this. Throws InputError naming the
  // parameter (grid.min: a grid off the world; start.position: an infeasible first view).
  ObjectModelling(robots::BeliefMap& map, const robots::RobotDescription& robot, const ModellingParameters& parameters);

  std::string name() const override { return "nbv_modelling"; }
  std::optional<robots::Motion> start(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator) override;
  void observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
               const robots::MapUpdate& update) override;
  PlanStatus progress() const override;
  PlanResult plan(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator,
                  const Termination& termination) override;
  // modelled, views, unknown_surface, unknown_surface_fraction, visible_unknown_surface (last counted; null when
  // above the stop level), landmarks
  nlohmann::json outcome() const override;

  // f_e for a batch of pose vectors (one engine call on the evaluator's world, the belief).
  std::vector<ObjectiveTerms> evaluate(Evaluator& evaluator, const std::vector<PoseVector>& vectors);
  // The evaluation landscape (Fig. 1) over an n × n grid of camera x, y over the world at the parameters' height:
  // per cell the best f_e over the landscape tilt offsets of a view at the grid centre (row 0 = south).
  std::vector<double> landscape(Evaluator& evaluator, const World& belief);
  // The landscape as a PNG: better (lower) f_e brighter, as the paper's "darker points mean worse evaluations";
  // cells whose poses the engine cannot score black; the grid box outlined in blue.
  std::string encode_landscape_png(const World& belief, const std::vector<double>& values, int scale = 8) const;
  // The landscape right after the first view (the grid carved once, as in Fig. 1), made by the next plan() or
  // by landscape(); empty before.
  const std::vector<double>& first_landscape() const { return landscape_; }

  const ModellingView& record() const { return record_; }  // of the last view
  // The belief from the camera of the chosen view, rendered when it was chosen: what the planner expected to see.
  const LabelImage& expected_view() const { return expected_view_; }
  // The camera and pose it was rendered with, to shade it by surface normal.
  LabelShading expected_view_shading() const { return {robot_.stereo.camera, pose_from_vector(coming_.vector)}; }
  bool modelled() const { return modelled_; }
  std::int64_t initial_unknown_surface() const { return initial_unknown_surface_; }
  std::int64_t unknown_surface(const World& belief) const;
  // The unknown voxels of the grid box with a free 6-neighbour.
  std::vector<Eigen::Vector3i> unknown_surface_voxels(const World& belief) const;
  struct UnknownSurfaceLook {
    std::optional<std::int64_t> visible;  // nullopt: more than the limit (the count stopped there)
    std::optional<PoseVector> best_view;  // the sample's view that sees the most of the voxels counted
  };
  // The unknown surface voxels that some pose of the feasible view sample sees (see the top of this file).
  UnknownSurfaceLook look_at_unknown_surface(Evaluator& evaluator, const World& belief, std::int64_t limit) const;
  const Camera& rating_camera() const { return rating_camera_; }

 private:
  struct Choice {
    PoseVector vector{};
    ObjectiveTerms terms;
    int evaluations = 0, starts = 0, widest_batch = 0, skipped = 0;
    std::vector<NewuoaRun> minima;
    double seconds = 0;
  };
  // `extra_start`: besides the paper's starts round the computed one (newuoa.start_at_unknown).
  std::optional<Choice> next_newuoa(Evaluator& evaluator, const World& belief, const Termination& termination,
                                    const std::optional<PoseVector>& extra_start);
  // A baseline's chosen view, scored by the engine like an optimum (one evaluation).
  Choice scored_baseline_view(Evaluator& evaluator, const PoseVector& v, int skipped);
  std::optional<Choice> next_circle(Evaluator& evaluator, const World& belief);
  std::vector<PoseVector> circle_views() const;  // the circle baseline's views in order, feasible or not
  std::optional<Choice> next_random(Evaluator& evaluator, const World& belief);
  FeasibilityCheck feasibility(const World& belief, const PoseVector& v) const;
  std::int64_t unknown_in_grid(const World& belief) const;
  // Remembers the choice as the coming view and returns the motion there.
  robots::Motion commit(Choice choice, Evaluator& evaluator, const World& belief);

  const robots::RobotDescription& robot_;
  ModellingParameters parameters_;
  Camera rating_camera_;
  std::mt19937_64 rng_;
  Eigen::Vector3i grid_lo_, grid_hi_;  // voxel range [lo, hi) of the grid box
  std::vector<PoseVector> view_sample_;  // feasible_view_sample() of the starting belief
  std::vector<Pose> view_sample_poses_;  // the same as poses
  std::vector<Eigen::Vector3d> detected_from_;
  std::vector<PoseVector> executed_;
  Choice coming_;                       // the view chosen last, executed before the next observe
  std::int64_t unknown_before_ = 0;     // unknown voxels of the grid when it was chosen
  LabelImage expected_view_;
  std::vector<double> landscape_;
  bool landscape_due_ = false;
  ModellingView record_;
  std::int64_t evaluations_ = 0, initial_unknown_surface_ = 0;
  std::optional<std::int64_t> visible_unknown_surface_;  // last counted; nullopt: above the stop level
  std::uint16_t next_landmark_id_ = 1;
  std::size_t next_circle_view_ = 0;  // of circle_views()
  bool modelled_ = false, stalled_ = false;
  std::int64_t plan_started_at_ = 0;  // evaluations_ when the current plan began (its budget counts from there)
  bool terminated_ = false;           // the current plan reached its termination condition
};

}  // namespace vantage::planners::nbv_modelling
