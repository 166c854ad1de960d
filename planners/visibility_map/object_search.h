// The object search loop of paper 000 on a simulated stereo head: view → map update → recognition → Bayes
// update of p(v, t) → visibility map → local maxima → candidate cap → rating → A* → move → view ...
//
// Rating (eq. 3): RF = λ_DP·DP + λ_NI·NI − λ_MC·MC. DP (eq. 4) and NI (eq. 5) come from the engine's
// volumetric counts: the belief world carries p(v) (unnormalised) as its weight layer, so with the Gaussian
// range weighting (eq. 1) weighted_sum / Σw = DP, and unknown_voxels / (unknown voxels in the map) = NI (we
// read eq. 5's garbled denominator as all unknown voxels of the map). One engine call bounds the whole
// candidate batch (the counts without occlusion); exact calls then rate candidates in bound order until no
// bound can beat the best (branch and bound, same choice as rating all; see plan()). MC: without walking, the head
// metric sqrt(α_pan Δpan² + α_tilt Δtilt²) when the new yaw is within the pan limits of the current waist,
// α_wr·|Δyaw| when the waist must turn; with walking, α_NF·NF (the navigation function over known free cells,
// metres = the length A* walks).
//
// Candidates (our addition to the paper's chain, see plan()): the local maxima are taken over the visibility
// map masked to the configurations the robot can take now (x, y reachable by NF — through unknown cells too
// with walk_unknown, the default — and the camera not in a known solid voxel), so every candidate can be rated
// and walked to. The reachable configurations that best see draws from p join the candidates (a departure
// from the paper, see add_probable_candidates). p starts from a floor-layer prior (PresencePrior); the walk
// stops before obstacles the map does not hold yet (execute()).
#pragma once

#include "planners/visibility_map/navigation.h"
#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/visibility_map.h"
#include "robots/robot_description.h"
#include "robots/stereo.h"

#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <vector>

namespace vantage::planners {

struct SearchParameters {
  double lambda_dp = 1000, lambda_ni = 1000, lambda_mc = 1.0;
  int max_views = 15;
  bool stop_when_found = true;      // false: explore all max_views views (the paper's λ_MC table is over 50 views)
  std::uint64_t seed = 1;
  double found_threshold = 0.9;     // p mass within one voxel of the most probable voxel
  std::uint16_t target_id = 1;
  double xy_step = 0.1;             // visibility map x, y step (m)
  double orientation_step = std::numbers::pi / 10;  // 18°
  int rotation_window = 3, translation_window = 3;  // 3 cells of 0.1 m (the paper: 9 of 5 cm); 5 leaves ~90 maxima here
  std::size_t max_candidates = 1000;
  // Candidates aimed at where the target may be (our addition, see add_probable_candidates): how many draws
  // from p vote, and how many configurations join the candidate set (0 turns it off).
  std::size_t probable_voxels = 256, probable_candidates = 64;
  int rating_width = 64, rating_height = 48;
  // Rate every candidate with occlusion instead of bounding first (see plan()): the same choice, slower.
  bool rate_every_candidate = false;
  double alpha_pan = 0.1, alpha_tilt = 0.1, alpha_waist = 0.5, alpha_nf = 1.0;
  DetectorModel detector;           // min_range/max_range are taken from the robot
  // The presence prior (see PresencePrior): the layer above the floor the robot stands on weighs more. The floor
  // top is the world's lowest voxel layer (the floor the scene stands on).
  double prior_layer_height = 0.3, prior_layer_weight = 100;
  int stereo_stride = 2;
  // Plan walks through unknown cells (optimistic; the walk stops before a real obstacle, see execute()).
  bool walk_unknown = true;
  int max_replans_per_view = 5;     // after safety stops, before the view is taken anyway (see run())
  double start_x = 0.8, start_y = 2.0, start_yaw = 0.0;
  double start_free_radius = 0.5;   // the belief is free in this square (half side) around the start
  double start_tilt = 0.3;
};

struct PlanningTimes {
  double visibility_map_s = 0, candidates_s = 0, rating_s = 0, path_s = 0;
  double total() const { return visibility_map_s + candidates_s + rating_s + path_s; }
};

struct ViewRecord {
  int view = 0;
  robots::HeadConfiguration configuration;
  Pose pose;  // left camera
  double dp = 0, ni = 0, mc = 0, rf = 0;
  std::size_t candidates = 0, rated = 0;
  std::size_t rated_exactly = 0;  // of the rated, those whose RF bound made an exact rating necessary
  PlanningTimes times;
  double distance = 0;          // walked so far (m)
  double unknown_fraction = 0;  // of the belief's voxels
  double target_mass = 0;       // p mass within one voxel of the most probable voxel
  Eigen::Vector3d estimate{0, 0, 0};
  bool detected = false, found = false;
  int target_points = 0;  // the target's stereo points within the recognition range (in view from min_pixels on)
  int false_detections = 0;  // the simulator's false alarms in this view (bookkeeping; the update cannot tell)
};

struct Plan {
  robots::HeadConfiguration configuration;
  double dp = 0, ni = 0, mc = 0, rf = 0;
  std::size_t candidates = 0, rated = 0, rated_exactly = 0, local_maxima = 0, clusters = 0;
  PlanningTimes times;
  Path path;
};

class ObjectSearch {
 public:
  // Keeps references to truth and robot.
  ObjectSearch(const World& truth, const robots::RobotDescription& robot, const SearchParameters& parameters);
  // Views from the current configuration and updates the map, p and (lazily, in plan) the visibility map.
  ViewRecord observe();
  // The best reachable candidate, or nothing when none is.
  std::optional<Plan> plan();
  // Walks the plan's path; false when the safety stop cut it short (see the comment in the definition).
  bool execute(const Plan& plan);

  // The whole loop until found or max_views views; on_view sees each record as it is made.
  std::vector<ViewRecord> run(const std::function<void(const ViewRecord&, const ObjectSearch&)>& on_view = {});

  bool found() const { return found_; }
  // Found and the most probable voxel within one voxel of a true target voxel.
  bool found_truth() const;
  const World& belief() const { return belief_; }
  const ProbabilityMap& probability() const { return probability_; }
  const VisibilityMap& visibility_map() const { return visibility_; }
  const std::vector<Eigen::Vector2d>& trajectory() const { return trajectory_; }
  const std::vector<Eigen::Vector3i>& target_voxels() const { return target_voxels_; }
  const LabelImage& last_view() const { return last_view_; }
  double distance() const { return distance_; }
  const robots::HeadConfiguration& configuration() const { return configuration_; }

 private:
  const World& truth_;
  const robots::RobotDescription& robot_;
  SearchParameters parameters_;
  World belief_;
  robots::OccupancyLogOdds evidence_;
  robots::SimulatedStereo stereo_;
  std::mt19937_64 detector_rng_;
  ProbabilityMap probability_;
  VisibilityMap visibility_;
  std::vector<std::vector<float>> lut_detection_weight_;  // p(c | v) (eq. 1) at each look-up table entry's range
  std::unique_ptr<Evaluator> rater_;
  Camera rating_camera_;
  NavigationGrid truth_navigation_;  // the real room's footprint map: only the simulated walk's safety stop reads it
  std::vector<Eigen::Vector2i> bumped_cells_;  // cells where that stop fired, blocked for planning from then on
  robots::HeadConfiguration configuration_;
  std::vector<Eigen::Vector2d> trajectory_;
  std::vector<Eigen::Vector3i> target_voxels_;
  LabelImage last_view_;
  double distance_ = 0;
  bool found_ = false;
  int views_ = 0;
  void add_probable_candidates(CandidateSet& set, const std::vector<std::uint8_t>& position_ok) const;

  std::optional<Plan> last_plan_;
  bool fallback_here_ = false;
};

World initial_belief(const World& truth, const robots::RobotDescription& robot, const SearchParameters& parameters);

}  // namespace vantage::planners
