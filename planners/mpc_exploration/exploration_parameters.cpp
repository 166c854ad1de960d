#include "planners/mpc_exploration/exploration_parameters.h"

#include "engine/error.h"

namespace vantage::planners::mpc_exploration {

std::string to_string(PredictionMode mode) {
  return mode == PredictionMode::occlusion ? "occlusion" : "paper";
}

ParameterSet declare_parameters(ExplorationParameters& p) {
  ParameterSet s("exploration parameters");
  s.number("w_loc", p.w_loc, Range::at_least(0), "", "Eq. 15: weight of J_loc (the localisation quality)")
      .number("w_expl", p.w_expl, Range::at_least(0), "", "Eq. 15: weight of J_expl (the newly explored area)")
      .number("w_obs", p.w_obs, Range::at_least(0), "", "Eq. 15: weight of J_obs (the obstacle distance)")
      .integer("h_loc", p.h_loc, 0, 1000, "steps", "Eq. 16: J_loc is predicted H_loc steps ahead (0: no J_loc)")
      .number("t_e", p.t_e, Range::above(0), "s", "Eq. 11: the MPC's time step")
      .integer("hp", p.hp, 1, 1000, "steps", "Prediction horizon H_p")
      .integer("hc", p.hc, 1, 1000, "steps", "Control horizon H_c: the library's second control starts at step H_c/2 and holds to H_p")
      .number("v_max", p.v_max, Range::above(0), "m/s", "Speed limit |v|")
      .angle("omega_max_deg", p.omega_max, Range::above(0), "Turn-rate limit |ω| (deg/s)")
      .integer("speed_levels", p.speed_levels, 2, 50, "", "Ours: speeds of the control library, evenly 0 .. v_max")
      .integer("turn_levels", p.turn_levels, 1, 51, "", "Ours: turn rates of the library, evenly -ω_max .. ω_max",
               Parity::odd)
      .choice("predict", p.predict, {{"paper", PredictionMode::paper}, {"occlusion", PredictionMode::occlusion}},
              "J_loc's prediction: the paper's (eqs. 1-10), or also dropping points the robot's map hides")
      .number("occlusion_pull_voxels", p.occlusion_pull, Range::closed(0, 10), "voxels",
              "Ours, --predict occlusion: each point is drawn this far towards the camera that saw it before the test")
      .number("s_proba", p.s_proba, Range::half_open(0, 1), "", "A point counts when this share of its ellipse is in the image")
      .number("sigma_position", p.sigma_position, Range::at_least(0), "m", "Σ_Θ: σ_x = σ_y = σ_z")
      .angle("sigma_rotation_deg", p.sigma_rotation, Range::at_least(0), "Σ_Θ: σ_θx = σ_θy = σ_θz")
      .number("sigma_pixel", p.sigma_pixel, Range::at_least(0), "px", "Σ_uvd: σ_u = σ_v")
      .number("sigma_disparity", p.sigma_disparity, Range::at_least(0), "px", "Σ_uvd: σ_d")
      .number("image_border_px", p.image_border, Range::at_least(0), "px",
              "Ours: eq. 10's image leaves out this band along its edges, where the odometry finds no corner")
      .flag("stereo_range", p.stereo_range,
            "Ours: eq. 10 also drops points whose predicted disparity the stereo odometry cannot measure")
      .flag("turn_back_sequences", p.turn_back_sequences,
            "Ours: the library holds sequences that turn one way, then the other")
      .number("cell", p.cell, Range::above(0), "m", "Eq. 17: cell size r of the exploration and obstacle maps")
      .number("sensor_range", p.sensor_range, Range::above(0), "m", "Eq. 17: range d of the exploring sensor")
      .angle("sensor_opening_deg", p.sensor_opening, Range::left_open(0, 360), "Eq. 17: opening α of the exploring sensor")
      .number("frontier_weight", p.frontier_weight, Range::at_least(0), "",
              "Ours: J_expl also rewards progress towards the nearest unexplored cell by this weight (0: the paper's)")
      .number("d_sec", p.d_sec, Range::at_least(0), "m", "Eq. 18: f_obs = 1 nearer than this to an obstacle")
      .number("d_des", p.d_des, Range::at_least(0), "m", "Eq. 18: f_obs = 0 farther than this")
      .number("obstacle_min_z", p.obstacle_min_z, Range::at_least(0), "m", "Ours: obstacles are occupied voxels from this height up to the body's")
      .integer("max_steps", p.max_steps, 1, 10000000, "steps", "MPC steps at most")
      .number("start.x", p.start_x, Range::any(), "m", "The scenario's start: x")
      .number("start.y", p.start_y, Range::any(), "m", "The scenario's start: y")
      .angle("start.heading_deg", p.start_heading, Range::any(), "The scenario's start: heading")
      .number("start.jitter", p.start_jitter, Range::at_least(0), "m", "Ours: each seed moves the start by up to this")
      .angle("start.heading_jitter_deg", p.start_heading_jitter, Range::at_least(0), "Ours: and turns it by up to this")
      .seed("seed", p.seed, "Seed of the start's jitter and of the depth camera's noise")
      .integer("stereo_stride", p.stereo_stride, 1, 64, "px", "Every n-th pixel of the depth camera (or the stereo pair) becomes a map ray");
  s.rule("hc", [&p] { return p.hc <= p.hp ? std::string() : "at most hp (" + std::to_string(p.hp) + ")"; })
      .rule("h_loc", [&p] { return p.h_loc <= p.hp ? std::string() : "at most hp (" + std::to_string(p.hp) + ")"; })
      .rule("d_des", [&p] { return p.d_des >= p.d_sec ? std::string() : "at least d_sec (" + quote_number(p.d_sec) + ")"; })
      .rule("w_obs", [&p] {
        return p.weight_sum() > 0 ? std::string() : std::string("w_loc + w_expl + w_obs above 0 (they are renormalised)");
      });
  return s;
}

ExplorationParameters load_exploration_parameters(const std::string& path) {
  ExplorationParameters p;
  ParameterSet declared = declare_parameters(p);
  declared.read_file(path);
  declared.check();
  return p;
}

}  // namespace vantage::planners::mpc_exploration
