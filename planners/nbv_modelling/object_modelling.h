// Next-best-view object modelling (paper 001) on the simulated stereo head:
// view → space carving of the belief → landmarks drawn among the known surface voxels → next pose (NEWUOA on
// f_e, or a baseline) → feasibility check → view ...
//
// The belief starts as the truth outside the paper's occupancy grid og (the box `grid` of the parameters:
// the robot knows the room around the object) and unknown inside it. "Unknown surface" = the unknown voxels of
// the grid box with at least one free 6-neighbour: the unknown boundary that a camera could still carve. Voxels
// enclosed by occupied and unknown ones (the statue's inside) are not surface and never count. The loop stops
// when the unknown surface falls to stop_fraction of its start (modelled), when a view leaves the number of
// unknown voxels of the box unchanged (nothing more can be perceived under the constraints), when no feasible
// pose is found, or after max_views views.
//
// Landmarks (paper: "some known voxels are randomly selected"): after each view, landmarks_per_view voxels
// drawn with the run's seed among the hits of that view that are known surface voxels of the grid box
// (occupied, with a free 6-neighbour) become Label::landmark with fresh ids. A view's position joins the
// positions C_p "from which landmarks were detected" when its hits include landmark voxels or it produced new
// landmarks. N_l = ids with at least landmark_min_px pixels in the rating view (the engine's distinct_landmarks).
#pragma once

#include "planners/nbv_modelling/batched_newuoa.h"
#include "planners/nbv_modelling/feasibility.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "planners/nbv_modelling/objective.h"
#include "robots/stereo.h"

#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace vantage::planners {

enum class ViewStrategy { newuoa, circle, random };
// "newuoa" | "circle" | "random"; throws InputError naming --strategy.
ViewStrategy view_strategy_from_name(std::string_view name);
std::string to_string(ViewStrategy strategy);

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

class ObjectModelling {
 public:
  // Keeps references to truth and robot. backend: the engine backend that rates candidate poses.
  ObjectModelling(const World& truth, const robots::RobotDescription& robot, const ModellingParameters& parameters,
                  ViewStrategy strategy, std::uint64_t seed, const std::string& backend = "embree");

  // The whole loop; on_view sees each view once it is integrated.
  std::vector<ModellingView> run(const std::function<void(const ModellingView&, const ObjectModelling&)>& on_view = {});

  // f_e on the current belief for a batch of pose vectors (one engine call), and the count of evaluations so far.
  std::vector<ObjectiveTerms> evaluate(const std::vector<PoseVector>& vectors);
  std::int64_t evaluations() const { return evaluations_; }

  // The evaluation landscape (Fig. 1) over an n × n grid of camera x, y over the world at the parameters' height:
  // per cell the best f_e over the landscape tilt offsets of a view at the grid centre (row 0 = south).
  std::vector<double> landscape();
  // The landscape as a PNG: better (lower) f_e brighter, as the paper's "darker points mean worse evaluations";
  // cells whose poses the engine cannot score black; the grid box outlined in blue.
  std::string encode_landscape_png(const std::vector<double>& values, int scale = 8) const;

  // The landscape computed right after the first view (the grid carved once, as in Fig. 1); empty before.
  const std::vector<double>& first_landscape() const { return landscape_; }

  bool modelled() const { return modelled_; }
  const std::string& stop_reason() const { return stop_reason_; }
  const World& belief() const { return belief_; }
  const LabelImage& last_view() const { return last_view_; }
  std::int64_t initial_unknown_surface() const { return initial_unknown_surface_; }
  std::int64_t unknown_surface() const;
  const Camera& rating_camera() const { return rating_camera_; }

 private:
  struct Choice {
    PoseVector vector{};
    ObjectiveTerms terms;
    int evaluations = 0, starts = 0, widest_batch = 0, skipped = 0;
    std::vector<NewuoaRun> minima;
    double seconds = 0;
  };
  std::optional<Choice> next_newuoa();
  // A baseline's chosen view, scored by the engine like an optimum (one evaluation).
  Choice scored_baseline_view(const PoseVector& v, int skipped);
  std::optional<Choice> next_circle();
  std::optional<Choice> next_random();
  FeasibilityCheck feasibility(const PoseVector& v) const;
  void observe(const PoseVector& v);
  std::int64_t unknown_in_grid() const;

  const World& truth_;
  const robots::RobotDescription& robot_;
  ModellingParameters parameters_;
  ViewStrategy strategy_;
  World belief_;
  robots::SimulatedStereo stereo_;
  std::unique_ptr<Evaluator> rater_;
  Camera rating_camera_;
  std::mt19937_64 rng_;
  Eigen::Vector3i grid_lo_, grid_hi_;  // voxel range [lo, hi) of the grid box
  std::vector<Eigen::Vector3d> detected_from_;
  std::vector<PoseVector> executed_;
  LabelImage last_view_;
  std::vector<double> landscape_;
  std::int64_t evaluations_ = 0, initial_unknown_surface_ = 0;
  std::uint16_t next_landmark_id_ = 1;
  bool modelled_ = false;
  std::string stop_reason_;
};

}  // namespace vantage::planners
