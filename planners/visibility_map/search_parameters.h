// The object search's parameters (paper 000), each declared once in declare_parameters(): name, unit, range,
// help. `vantage search` makes its flags from that declaration and reads --parameters files through it.
#pragma once

#include "planners/parameters.h"
#include "planners/visibility_map/detector.h"
#include "planners/visibility_map/probability_map.h"

#include <cstdint>
#include <numbers>

namespace vantage::planners::visibility_map {

struct SearchParameters {
  double lambda_dp = 1000, lambda_ni = 1000, lambda_mc = 1.0;
  int max_views = 15;
  bool keep_going = false;          // explore all max_views views after a find (the paper's λ_MC table is over 50)
  std::uint64_t seed = 1;
  double found_threshold = 0.9;     // p mass within one voxel of the most probable voxel
  int target_id = 1;                // the landmark id the detector looks for
  double xy_step = 0.1;             // visibility map x, y step (m)
  double orientation_step = std::numbers::pi / 10;  // 18°
  int rotation_window = 3, translation_window = 3;  // 3 cells of 0.1 m (the paper: 9 of 5 cm); 5 leaves ~90 maxima here
  std::size_t max_candidates = 1000;
  // Candidates aimed at where the target may be (our addition, see add_probable_candidates): how many draws
  // from p vote, and how many configurations join the candidate set (0 turns it off).
  std::size_t probable_draws = 256, probable_candidates = 64;
  int rating_width = 64, rating_height = 48;
  // Rate every candidate with occlusion instead of bounding first (see rating.h): the same choice, slower.
  bool rate_all = false;
  double alpha_pan = 0.1, alpha_tilt = 0.1, alpha_waist = 0.5, alpha_nf = 1.0;
  // The units MC is measured in. The paper names none; `paper` is our reading of its setting: the navigation
  // function in cells of its 5 cm translation step, the head and waist angles in degrees (its 18° rotation step).
  enum class McUnits { si, paper };
  McUnits mc_units = McUnits::si;
  // The detector model of the Bayes update (and of the simulated detector); its ranges are the robot's.
  double detection_probability = 0.9, false_rate = 0.05, location_sigma = 0.05;
  int detector_min_pixels = 10;
  // The simulated detector misses a target it sees as often as the Bayes update assumes (1 − P_d·eq. 1); false:
  // it never misses one in view with detector_min_pixels points (kinder than the update's model).
  bool detector_misses = true;
  // The presence prior (see PresencePrior): the layer above the support surfaces found in the robot's own map
  // weighs more, small things resting on them more still; or uniform.
  enum class Prior { support, uniform };
  Prior prior = Prior::support;
  double prior_layer_height = 0.3, prior_layer_weight = 100, prior_object_weight = 10000, prior_plane_area = 1.0;
  // > 0: each object weighs this much in all instead of prior_object_weight per voxel (PresencePrior::object_mass).
  // 2·10⁶ was chosen on the tuning rooms 101-140 (planner seeds 1 and 2: 52 of 80 finds within budget against 41
  // per voxel; 2·10⁵, 5·10⁵ and 10⁷ gave 24/40, 49/80 and 20/40).
  double prior_object_mass = 2e6;
  int stereo_stride = 2;
  // Plan walks through unknown cells (optimistic; the walk stops before a real obstacle, see SimulatedRobot).
  bool walk_unknown = true;
  int max_replans_per_view = 5;     // after safety stops, before the view is taken anyway
  double start_x = 0.8, start_y = 2.0, start_yaw = 0.0;
  double start_free_radius = 0.5;   // the belief is free in this square (half side) around the start
  double start_tilt = 0.3;
};

// Binds every parameter of `p` (which must outlive the set) by name.
ParameterSet declare_parameters(SearchParameters& p);

// The presence prior of the parameters.
PresencePrior presence_prior(const SearchParameters& p);

// The detector model of the parameters, with the robot's recognition range.
DetectorModel detector_model(const SearchParameters& p, double min_range, double max_range);

}  // namespace vantage::planners::visibility_map
