// The object search of paper 000 as a view planner: view → map update (the episode) → recognition → Bayes
// update of p(v, t) → visibility map → local maxima → candidate cap → rating → A* → move → view ...
//
// Rating (eq. 3): RF = λ_DP·DP + λ_NI·NI − λ_MC·MC. DP (eq. 4) and NI (eq. 5) come from the engine's
// volumetric counts: the belief world carries p(v) (unnormalised) as its weight layer, so with the Gaussian
// range weighting (eq. 1) weighted_sum / Σw = DP, and unknown_voxels / (unknown voxels in the map) = NI (we
// read eq. 5's garbled denominator as all unknown voxels of the map). The batch is rated by branch and bound
// (rating.h: same choice as rating all). MC: without walking, the head metric
// sqrt(α_pan Δpan² + α_tilt Δtilt²) when the new yaw is within the pan limits of the current waist,
// α_wr·|Δyaw| when the waist must turn; with walking, α_NF·NF (the navigation function over the belief's
// footprint map, metres = the length A* walks). --mc-units paper measures MC as we read the paper's own units:
// the walk in its 5 cm cells, the angles in degrees.
//
// Candidates (candidates.h): the local maxima of the visibility map masked to the configurations the robot
// can take now, plus the reachable configurations that best see draws from p. p's prior comes from the
// robot's own map after every view (PresencePrior: the space above the surfaces found, things resting on them). A walk through unknown cells may be cut short by the robot's safety stop; the cell it
// could not enter stays blocked in the planner's navigation map from then on.
#pragma once

#include "planners/view_planner.h"
#include "planners/visibility_map/candidates.h"
#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/search_parameters.h"
#include "planners/visibility_map/visibility_map.h"
#include "robots/navigation.h"

#include <optional>
#include <vector>

namespace vantage::planners::visibility_map {

struct PlanningTimes {
  double visibility_map_s = 0, candidates_s = 0, rating_s = 0, path_s = 0;
  double total() const { return visibility_map_s + candidates_s + rating_s + path_s; }
  PlanningTimes& operator+=(const PlanningTimes& o) {
    visibility_map_s += o.visibility_map_s;
    candidates_s += o.candidates_s;
    rating_s += o.rating_s;
    path_s += o.path_s;
    return *this;
  }
};

// The search's chosen view, with how it was rated.
struct SearchPlan {
  robots::HeadConfiguration configuration;
  double dp = 0, ni = 0, mc = 0, rf = 0;
  std::size_t candidates = 0, rated = 0, rated_exactly = 0, local_maxima = 0, clusters = 0;
  PlanningTimes times;  // of this plan and of the plans cut short before it in the same step
  robots::Path path;                        // in the cells of the planner's navigation map
  std::vector<Eigen::Vector2d> waypoints;   // the same path as the robot walks it (cell centres)
};

// One view, as the planner saw it (its belief, not the truth).
struct ViewRecord {
  int view = 0;
  robots::HeadConfiguration configuration;
  Pose pose = Pose::Identity();  // left camera
  double dp = 0, ni = 0, mc = 0, rf = 0;  // of the plan that led here (0 for the first view)
  std::size_t candidates = 0, rated = 0;
  std::size_t rated_exactly = 0;  // of the rated, those whose RF bound made an exact rating necessary
  PlanningTimes times;
  double distance = 0;          // walked so far (m)
  double unknown_fraction = 0;  // of the belief's voxels
  double target_mass = 0;       // p mass within one voxel of the most probable voxel (0 when there is none)
  std::optional<Eigen::Vector3d> estimate;  // the most probable voxel's centre, if there is one place

  bool found = false;
};

// The belief the search starts from: unknown everywhere except the free square the robot stands in (above
// the floor layer, up to above its head). Throws InputError (field start_x) when that square leaves the world.
World initial_belief(const World& like, const robots::RobotDescription& robot, const SearchParameters& parameters);
// The robot's start configuration. Throws InputError (field start_yaw_deg / start_tilt_deg) outside the limits.
robots::HeadConfiguration start_configuration(const robots::RobotDescription& robot, const SearchParameters& parameters);

// MC of eq. 3 for moving from `now` to candidate `c`, which lies in the robot's own navigation cell
// (`same_cell`) or `nf` metres of navigation function away, in the units of p.mc_units.
double movement_cost(const robots::RobotDescription& robot, const SearchParameters& p, const robots::HeadConfiguration& now,
                     const Candidate& c, bool same_cell, double nf);

// The navigation map the search plans its walks in: the belief's footprint map (robots::footprint_map) with the
// cells the robot's body has passed through (`walked`) free, whatever the map holds there now, and the cells a
// safety stop refused (`blocked`) blocked.
robots::NavigationGrid planning_navigation_map(const World& belief, const robots::RobotDescription& robot, double step,
                                               const std::vector<Eigen::Vector2d>& walked,
                                               const std::vector<Eigen::Vector2d>& blocked);

class ObjectSearch : public ViewPlanner {
 public:
  // `map` holds the belief the search starts from (initial_belief); the search writes p(v) into its weight
  // layer. Checks the parameters (InputError naming the parameter). `robot` and `detector` must outlive this.
  ObjectSearch(robots::BeliefMap& map, const robots::RobotDescription& robot, const SearchParameters& parameters,
               TargetDetector& detector);

  std::string name() const override { return "visibility_map"; }
  void observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
               const robots::MapUpdate& update) override;
  PlanStatus progress() const override;
  PlanResult plan(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator,
                  const Termination& termination) override;
  void moved(const robots::MotionResult& result) override;
  nlohmann::json outcome() const override;  // found, views, target_mass, estimate (m), estimate_voxel

  const ViewRecord& record() const { return record_; }  // of the last view
  bool found() const { return found_; }
  const ProbabilityMap& probability() const { return probability_; }
  const VisibilityMap& visibility_map() const { return visibility_; }

 private:
  std::optional<SearchPlan> choose(World& belief, const robots::HeadConfiguration& here_configuration,
                                   Evaluator& evaluator, const Termination& termination, bool look_around_here,
                                   std::int64_t& evaluations, bool& terminated);

  const robots::RobotDescription& robot_;
  SearchParameters parameters_;
  DetectorModel detector_model_;
  TargetDetector& detector_;
  ProbabilityMap probability_;
  VisibilityMap visibility_;
  std::vector<std::vector<float>> lut_detection_weight_;  // p(c | v) (eq. 1) at each look-up table entry's range
  Camera rating_camera_;
  std::vector<Eigen::Vector2d> blocked_;  // where the safety stop fired: blocked for planning from then on
  // Where the robot's body has been (the waypoints it walked): passable for planning from then on. Stereo noise
  // on a wall or a table edge beside the robot can block the cells around it in the footprint map, and the
  // robot then stood in a pocket the navigation function could not leave (seen in a generated room: 48 views
  // taken from one place), while the way it came in is free in the room.
  std::vector<Eigen::Vector2d> walked_;
  std::optional<SearchPlan> last_plan_;   // the plan being executed
  PlanningTimes cut_short_;               // planning time of this step's plans whose walks were cut short
  ViewRecord record_;
  int views_ = 0;
  bool found_ = false;
};

}  // namespace vantage::planners::visibility_map
