#include "planners/nbv_modelling/modelling_parameters.h"

#include "engine/error.h"

#include <cmath>

namespace vantage::planners::nbv_modelling {

std::string to_string(ViewStrategy strategy) {
  switch (strategy) {
    case ViewStrategy::newuoa: return "newuoa";
    case ViewStrategy::circle: return "circle";
    case ViewStrategy::random: return "random";
  }
  return "?";
}

namespace {

// The message of a reversed interval, or "" when lo < hi.
std::string above(const Interval& interval, const std::string& lo_name, double scale = 1.0) {
  return interval.lo < interval.hi ? std::string()
                                   : "above " + lo_name + " (" + quote_number(interval.lo / scale) + ")";
}

}  // namespace

ParameterSet declare_parameters(ModellingParameters& p) {
  constexpr double deg = 3.14159265358979323846 / 180;
  ObjectiveParameters& o = p.objective;
  NewuoaParameters& n = p.newuoa;
  ParameterSet s("modelling parameters");
  s.choice("strategy", p.strategy,
           {{"newuoa", ViewStrategy::newuoa}, {"circle", ViewStrategy::circle}, {"random", ViewStrategy::random}},
           "How the next view is chosen: NEWUOA on f_e, or a baseline (fixed rings, random feasible views)")
      .seed("seed", p.seed, "Seed of the stereo noise, the landmarks and the random baseline")
      .point("grid.min", p.grid.min(), "m", "The occupancy grid og round the object (unknown at the start): minimum corner")
      .point("grid.max", p.grid.max(), "m", "The grid's maximum corner")
      .point("start.position", p.start_position, "m", "The first view, looking at the grid centre")
      .number("objective.lambda_z", o.lambda_z, Range::at_least(0), "", "Eq. 10: weight of K_Cz")
      .number("objective.lambda_x", o.lambda_x, Range::at_least(0), "", "Eq. 10: weight of K_Θx (tilt)")
      .number("objective.lambda_y", o.lambda_y, Range::at_least(0), "", "Eq. 10: weight of K_Θy (roll)")
      .number("objective.lambda_d", o.lambda_d, Range::at_least(0), "", "Eq. 10: weight of K_d")
      .number("objective.lambda_l", o.lambda_l, Range::at_least(0), "", "Eq. 10: weight of K_l")
      .number("objective.lambda_n", o.lambda_n, Range::at_least(0), "", "Eq. 10: weight of N_up (the unknown share of the image)")
      .number("objective.camera_z_min", o.camera_z.lo, Range::any(), "m", "Eq. 1: C_zmin")
      .number("objective.camera_z_max", o.camera_z.hi, Range::any(), "m", "Eq. 1: C_zmax")
      .angle("objective.tilt_min_deg", o.tilt.lo, Range::any(), "Eq. 3: Θ_x (tilt, positive looks down) minimum")
      .angle("objective.tilt_max_deg", o.tilt.hi, Range::any(), "Eq. 3: Θ_x maximum")
      .angle("objective.roll_min_deg", o.roll.lo, Range::any(), "Eq. 4: Θ_y (roll about the optical axis) minimum")
      .angle("objective.roll_max_deg", o.roll.hi, Range::any(), "Eq. 4: Θ_y maximum")
      .integer("objective.p", o.p, 2, 1000, "", "Eq. 6: the exponent of the interval penalties", Parity::even)
      .number("objective.d_min", o.d_min, Range::at_least(0), "m", "Eq. 2: minimum distance camera - grid centre")
      .number("objective.gamma", o.gamma, Range::above(0), "1/m", "Eq. 7: γ")
      .number("objective.r", o.r, Range::above(0), "", "Eq. 7: r")
      .choice("objective.distance_form", o.distance_form,
              {{"power_of_exp", DistancePenaltyForm::power_of_exp}, {"exp_of_power", DistancePenaltyForm::exp_of_power}},
              "Eq. 7's reading: (exp(γ(d_min - d)))^r or exp((γ(d_min - d))^r)")
      .integer("objective.n_l_min", o.n_l_min, 0, 1000000, "", "Eq. 5: landmarks to keep in view")
      .number("objective.beta", o.beta, Range::at_least(0), "", "Eq. 8: β")
      .number("objective.delta", o.delta, Range::at_least(0), "", "Eq. 9: δ")
      .integer("objective.landmark_min_px", o.landmark_min_px, 1, 1000000, "px", "Pixels of one landmark id for it to count as visible")
      .number("objective.invalid_pose_penalty", o.invalid_pose_penalty, Range::at_least(0), "",
              "Ours: added for a pose the engine cannot score")
      .number("newuoa.rho_beg", n.rho_beg, Range::above(0), "m, rad", "Initial trust-region radius")
      .number("newuoa.rho_end", n.rho_end, Range::above(0), "m, rad", "Final trust-region radius (the optimum's accuracy)")
      .integer("newuoa.max_evaluations", n.max_evaluations, 14, 1000000, "", "Evaluations per NEWUOA run (at least 2n + 2 for n = 6)")
      .integer("newuoa.restart_cap", n.restart_cap, 1, 1000, "", "NEWUOA runs per start (restarts from the optimum)")
      .points("newuoa.start_offsets", n.start_offsets, "m",
              "Offsets (radial, tangential, vertical) of the extra starts from the computed one")
      .flag("newuoa.start_at_unknown", n.start_at_unknown,
            "One more start: the sampled feasible view that sees the most of the unknown surface still visible")
      .flag("newuoa.concurrent", n.concurrent, "Starts in parallel threads, their evaluations batched into one engine call")
      .number("feasibility.squat_camera_z", p.feasibility.squat_camera_z, Range::above(0), "m",
              "Lowest camera height reachable by squatting")
      .angle("feasibility.roll_limit_deg", p.feasibility.roll_limit, Range::half_open(0, 90), "|roll| the body can lean the head by")
      .number("feasibility.object_clearance", p.feasibility.object_clearance, Range::at_least(0), "m",
              "The footprint keeps this from the grid box, beyond the body radius")
      .integer("landmarks.per_view", p.landmarks_per_view, 0, 1000000, "", "Known surface voxels drawn as new landmarks after each view")
      .choice("map.sensor_model", p.sensor_model,
              {{"log_odds", robots::SensorModel::log_odds}, {"hard", robots::SensorModel::hard}},
              "How views update the belief: OctoMap's log-odds, or the hard rule of space carving (a hit is occupied for good)")
      .number("stop.unknown_fraction", p.stop_fraction, Range::half_open(0, 1), "",
              "Modelled once the unknown surface a feasible view could still see is at most this fraction of the unknown surface at the start")
      .integer("stop.min_change_voxels", p.stop_min_change, 0, 100000000, "voxels",
               "A view that makes fewer unknown voxels known ends the run")
      .integer("stop.max_views", p.max_views, 1, 100000, "", "Views at most")
      .integer("rating_camera.width", p.rating_width, 4, 4096, "px", "Width of the image f_e is rated on")
      .integer("rating_camera.height", p.rating_height, 4, 4096, "px", "Height of the image f_e is rated on")
      .points("circle.rings", p.circle_rings, "m",
              "Circle baseline: rings taken in turn, each [radius round the grid centre, camera height, height looked at on the grid's axis]")
      .angle("circle.step_deg", p.circle_step, Range::left_open(0, 180), "Circle baseline: step between views on a ring")
      .number("random.max_distance", p.random_max_distance, Range::above(0), "m",
              "Random baseline: views d_min .. this from the grid centre")
      .integer("landscape.cells", p.landscape_cells, 2, 4096, "", "Fig. 1 landscape: cells per side")
      .number("landscape.camera_z", p.landscape_camera_z, Range::above(0), "m", "Fig. 1 landscape: camera height")
      .angles("landscape.tilt_offsets_deg", p.landscape_tilt_offsets, "Fig. 1 landscape: tilt offsets tried per cell")
      .integer("stereo_stride", p.stereo_stride, 1, 64, "px", "Every n-th pixel of the head images becomes a stereo ray");
  s.rule("grid.max", [&p] {
     return (p.grid.min().array() < p.grid.max().array()).all() ? std::string() : std::string("above grid.min on every axis");
   })
      .rule("circle.rings", [&p] {
        for (const Eigen::Vector3d& r : p.circle_rings)
          if (!(r.x() > 0) || !(r.y() > 0)) return std::string("rings with a radius and a camera height > 0");
        return p.circle_rings.empty() ? std::string("at least one ring") : std::string();
      })
      .rule("objective.camera_z_max", [&o] { return above(o.camera_z, "objective.camera_z_min"); })
      .rule("objective.tilt_max_deg", [&o, deg] { return above(o.tilt, "objective.tilt_min_deg", deg); })
      .rule("objective.roll_max_deg", [&o, deg] { return above(o.roll, "objective.roll_min_deg", deg); })
      .rule("objective.r", [&o] {
        if (o.distance_form != DistancePenaltyForm::exp_of_power) return std::string();
        const double rounded = std::round(o.r);
        return rounded == o.r && int(rounded) % 2 == 1 ? std::string()
                                                       : std::string("an odd positive integer with distance_form exp_of_power");
      })
      .rule("newuoa.rho_end", [&n] {
        return n.rho_end < n.rho_beg ? std::string() : "below newuoa.rho_beg (" + quote_number(n.rho_beg) + ")";
      })
      .rule("objective.camera_z_min", [&p] {
        return p.feasibility.squat_camera_z <= p.objective.camera_z.lo
                   ? std::string()
                   : "at least feasibility.squat_camera_z (" + quote_number(p.feasibility.squat_camera_z) + ")";
      });
  return s;
}

ModellingParameters load_modelling_parameters(const std::string& path) {
  ModellingParameters p;
  ParameterSet declared = declare_parameters(p);
  declared.read_file(path);
  declared.check();
  return p;
}

}  // namespace vantage::planners::nbv_modelling
