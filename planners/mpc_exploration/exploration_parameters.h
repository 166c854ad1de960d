// Parameters of paper 003's localisation-aware MPC exploration (`vantage explore`), declared once
// (planners/parameters.h): the file keys, the command-line flags (--w-loc, --h-loc, --hp, ...), the rules and the
// run record all come from declare_parameters. Defaults are the paper's (Section 5.1) unless marked "ours".
#pragma once

#include "planners/parameters.h"

#include <cstdint>
#include <string>

namespace vantage::planners::mpc_exploration {

enum class PredictionMode {
  paper,      // eqs. 1–10: a point counts when its predicted ellipse lies mostly inside the future image
  occlusion,  // ours: and it is not hidden from the future pose in the robot's map (Evaluator::point_visibility)
};
std::string to_string(PredictionMode mode);

struct ExplorationParameters {
  // The cost J = w_loc J_loc + w_expl J_expl + w_obs J_obs, the weights renormalised to sum 1 (eq. 15).
  double w_loc = 0.05, w_expl = 0.3, w_obs = 0.7;
  int h_loc = 1;  // J_loc is predicted at step n + H_loc (eq. 16); 0 leaves J_loc out
  // MPC (eqs. 11–14): unicycle steps of t_e; H_p predicted steps, H_c controls.
  double t_e = 0.25;
  int hp = 20, hc = 8;  // the library switches from its first to its second control at H_c/2
  double v_max = 0.25;                                     // m/s
  double omega_max = 0.4;                                  // rad/s
  int speed_levels = 3;  // ours: the library's speeds, evenly 0 .. v_max (the rover drives forwards only)
  int turn_levels = 5;   // ours: the library's turn rates, evenly −ω_max .. ω_max
  // Ours: whether the library holds sequences that turn one way, then the other. Off, the robot no longer rocks in
  // place: only a sequence's first control is carried out, and "a little right, then far left" kept J_loc low for
  // that step and J_expl for the rest, so the next step chose "a little left, then far right" (±3° for hundreds of
  // steps in vo_room, tuning seeds 101-103, with stereo_range on).
  bool turn_back_sequences = true;
  // Localisation criterion (eqs. 1–10).
  PredictionMode predict = PredictionMode::paper;
  double s_proba = 0.5;
  // --predict occlusion: how far (in map voxels) each tracked point is drawn towards the camera that saw it before
  // the visibility test (see MpcExplorer::rate_library). At 1.5 the test hides points the odometry keeps tracking
  // (seeds 101-103, 300 steps at H_loc 1, w_loc 0.05: mean predicted - tracked -58 points); 3 halved the error
  // there (-18), but on seeds 1-5 the rover then hardly left its start (median coverage 8.7 % against 42 %), so
  // the default stays 1.5 until the cause is understood.
  double occlusion_pull = 1.5;
  double sigma_position = 0.005;     // σ_x = σ_y = σ_z (m)
  double sigma_rotation = 0.001;     // σ_θx = σ_θy = σ_θz (rad)
  double sigma_pixel = 0.2;          // σ_u = σ_v (px)
  double sigma_disparity = 0.4;      // σ_d (px)
  // Ours: the image of eq. 10 leaves out the band along its edges where the odometry detects no corner
  // (VisualOdometryOptions::detector_border_px, robots/visual_odometry.h). The odometry detects its corners anew
  // every frame, so a point that lands in that band is followed into that frame but not carried to the one after:
  // as good as lost. (At H_loc = 1 this undercounts the points followed into the next frame, the measured column.)
  double image_border = 31;          // px
  // Ours, off by default: eq. 10 also drops the points the stereo odometry will not measure a disparity for at
  // their predicted pixel and depth (robots::measurable_disparities: nearer than its disparity search reaches,
  // deeper than it lifts, or with the matching window off the right image). Without it the prediction kept all 449
  // points of a robot driving at the textured north wall of vo_room while the odometry measured 269, 114, 24 and
  // then none (tuning seed 101, w_loc 0.07, steps 167-171): lost with J_loc at 0. With it the prediction error of
  // the Table 1 rows fell by a quarter to a half, but the grid's coverage no longer falls with H_loc or past
  // w_loc 0.07 (bench/results/explore_stereo_range, with turn_back_sequences off): not the paper's planner.
  bool stereo_range = false;
  // Exploration map G (eq. 17): cells of r swept by a sensor of range d and opening α.
  double cell = 0.2;
  double sensor_range = 2.5;
  double sensor_opening = 0.5;  // rad, the whole opening angle
  // Ours, off by default: the exploration term can also reward progress along the map towards the nearest
  // unexplored cell, by this weight (0: the paper's J_expl alone). It was meant for a robot standing still once
  // nothing new lies within the horizon's reach (H_p·t_e·v_max + d = 3.75 m); at 0.1 it outweighed J_loc and drove
  // the robot into the textureless corner (vo_room, tuning seeds 101-103), and at 0.02 or 0.05 it changed the
  // coverage after 920 steps by less than the seeds do.
  double frontier_weight = 0;
  // Obstacle cost (eq. 18): f_obs = 1 below d_sec, 0 above d_des, a cosine step in between.
  double d_sec = 0.5, d_des = 0.5;
  double obstacle_min_z = 0.1;  // ours: occupied voxels from this height to the body's height are obstacles
  // The run.
  int max_steps = 920;  // 230 s: the paper's longest run lasted 229 s
  double start_x = 1.5, start_y = 1.5, start_heading = 0;  // the scenario's start (m, rad)
  double start_jitter = 0.1, start_heading_jitter = 0.0872664625997165;  // ours: each seed moves the start by up to this
  std::uint64_t seed = 1;
  int stereo_stride = 8;  // every n-th pixel of the depth camera (or, without one, the stereo pair) becomes a map ray

  double weight_sum() const { return w_loc + w_expl + w_obs; }
};

// Binds every parameter of `p` (which must outlive the set), with the rules between them: H_c ≤ H_p,
// H_loc ≤ H_p, d_des ≥ d_sec, weights summing to a positive value.
ParameterSet declare_parameters(ExplorationParameters& p);
ExplorationParameters load_exploration_parameters(const std::string& path);

}  // namespace vantage::planners::mpc_exploration
