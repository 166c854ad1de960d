// Parameters of next-best-view object modelling (paper 001), each declared once in declare_parameters() and
// read from one YAML file through that declaration (assets/modelling/default.yaml documents every key with its
// meaning in the paper); `vantage model` makes its flags from the same declaration.
//
// Angles are radians here; files and flags give them in keys ending in _deg.
#pragma once

#include "planners/parameters.h"
#include "robots/map_update.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace vantage::planners::nbv_modelling {

// An interval constraint lo < v < hi of eq. (1), (3), (4).
struct Interval {
  double lo = 0, hi = 1;
};

// Which reading of eq. (7), K_d = exp^r(γ (d_min − d)), the text extraction leaves open.
enum class DistancePenaltyForm {
  power_of_exp,  // (exp(γ (d_min − d)))^r, read as sin² x = (sin x)²; r then only rescales γ
  exp_of_power,  // exp((γ (d_min − d))^r), r an odd positive integer so that the sign survives
};

struct ObjectiveParameters {
  // eq. (10) weights
  double lambda_z = 0.05, lambda_x = 0.05, lambda_y = 0.05, lambda_d = 0.05, lambda_l = 0.05, lambda_n = 1.0;
  Interval camera_z{0.9, 1.4};  // C_zmin, C_zmax (m), eq. (1)
  Interval tilt{-0.4363323129985824, 0.6981317007977318};  // Θ_x: tilt (positive looks down), eq. (3): −25°..40°
  Interval roll{-0.13962634015954636, 0.13962634015954636};  // Θ_y: roll about the optical axis, eq. (4): ±8°
  int p = 16;                   // even exponent of eq. (6)
  double d_min = 0.8;           // eq. (2): minimum distance from the camera to the grid centre (m)
  double gamma = 10.0;          // eq. (7) (1/m)
  double r = 1.0;               // eq. (7)
  DistancePenaltyForm distance_form = DistancePenaltyForm::power_of_exp;
  int n_l_min = 3;              // eq. (5)
  double beta = 0.02;           // eq. (8)
  double delta = 1.0;           // eq. (9)
  int landmark_min_px = 2;      // pixels of one landmark id for it to count as visible
  // Our addition: a pose the engine cannot score (outside the world, inside a solid or unknown voxel) gets
  // this on top of its penalties, and N_up = N_l = 0.
  double invalid_pose_penalty = 10.0;
};

struct NewuoaParameters {
  double rho_beg = 0.1;   // initial trust-region radius (m and rad alike)
  double rho_end = 0.005; // final trust-region radius (the NLopt xtol_abs)
  int max_evaluations = 300;  // per NEWUOA run
  int restart_cap = 3;        // NEWUOA runs per start at most (the first run and its restarts from the optimum)
  // Offsets of the additional starts from the computed one (the paper's "fixed sampling of 3D positions
  // centred on the computed one"), in the frame (radial, tangential, vertical) of the grid centre (m). The
  // computed start itself is always used.
  std::vector<Eigen::Vector3d> start_offsets{{0, 0.4, 0}, {0, -0.4, 0}, {0.25, 0, 0}, {-0.15, 0, 0}, {0, 0, 0.2},
                                             {0, 0, -0.25}, {0, 0.8, 0}};
  // Ours: one more start, at the view of feasible_view_sample() that sees the most of the visible unknown surface.
  bool start_at_unknown = true;
  bool concurrent = true;  // run the starts in parallel with batched evaluation (false: one after another)
};

struct FeasibilityParameters {
  double squat_camera_z = 0.85;  // lowest camera height reachable by squatting (m); the highest is the walking height
  double roll_limit = 0.17453292519943295;  // |roll| the body can lean the head by (rad)
  double object_clearance = 0.1;  // the body's footprint keeps this from the grid box (m), beyond its radius
};

// How the next view is chosen: NEWUOA on f_e (the paper), or a baseline.
enum class ViewStrategy {
  newuoa,
  circle,  // views round fixed rings (radii × heights), none repeated
  random,  // random feasible views
};
std::string to_string(ViewStrategy strategy);

struct ModellingParameters {
  ViewStrategy strategy = ViewStrategy::newuoa;
  std::uint64_t seed = 1;  // of the stereo noise, the landmarks and the random baseline
  Eigen::AlignedBox3d grid{Eigen::Vector3d(-0.34, -0.34, 0.02), Eigen::Vector3d(0.34, 0.34, 1.28)};  // the paper's og
  Eigen::Vector3d start_position{1.2, 0.0, 1.3};  // the first view looks at the grid centre from here
  ObjectiveParameters objective;
  NewuoaParameters newuoa;
  FeasibilityParameters feasibility;
  int landmarks_per_view = 8;
  // How views update the belief: OctoMap's log-odds (a stray stereo point is cleared by later rays through it), or
  // the hard rule of space carving (a hit is occupied for good), which grows a layer of false surface.
  robots::SensorModel sensor_model = robots::SensorModel::log_odds;
  // Modelled once the visible unknown surface (object_modelling.h) falls to this fraction of the unknown surface
  // at the start.
  double stop_fraction = 0.01;
  // "Does not change after a space carving": a view that makes fewer unknown voxels of the grid known than this
  // ends the run (a few voxels flip on stereo noise alone, so 0 would rarely trigger).
  int stop_min_change = 10;
  int max_views = 30;
  int rating_width = 80, rating_height = 60;
  // baselines
  // The circle baseline's rings, taken in turn: (radius round the grid centre, camera height, height of the point
  // of the grid's vertical axis every view of the ring looks at). The head's 25° vertical field of view covers
  // about 0.5 m of the statue at 1.1 m, so the default rings look at its top, bottom and middle from the
  // objective's camera heights (C_zmax 1.4 m down to 1.0 m), then at the middle from farther.
  std::vector<Eigen::Vector3d> circle_rings{{1.1, 1.4, 1.0}, {1.1, 1.0, 0.3}, {1.1, 1.2, 0.65}, {1.4, 1.4, 0.65}};
  double circle_step = 0.7853981633974483;  // 45°
  double random_max_distance = 1.4;
  // the evaluation landscape (Fig. 1): cells per side over the world's x, y, at this camera height
  int landscape_cells = 32;
  double landscape_camera_z = 1.2;
  std::vector<double> landscape_tilt_offsets{-0.17453292519943295, 0.0, 0.17453292519943295};
  int stereo_stride = 2;

  Eigen::Vector3d grid_centre() const { return grid.center(); }
};

// Binds every parameter of `p` (which must outlive the set) by its file name ("objective.p", "grid.min", ...),
// with the rules between them: reversed intervals, rho_end >= rho_beg, a non-odd r with exp_of_power, and a
// squatting height above camera_z_min.
ParameterSet declare_parameters(ModellingParameters& p);

// A parameter file through the declaration: throws InputError naming file:line, the parameter, the value and
// the rule, for unknown keys, non-numbers and values outside their rules. Keys left out keep the defaults above.
ModellingParameters load_modelling_parameters(const std::string& path);

}  // namespace vantage::planners::nbv_modelling
