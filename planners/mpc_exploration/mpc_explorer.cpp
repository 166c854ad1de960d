#include "planners/mpc_exploration/mpc_explorer.h"

#include "robots/visual_odometry.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

namespace vantage::planners::mpc_exploration {

std::vector<ControlSequence> control_library(const ExplorationParameters& p) {
  std::vector<Control> controls;
  for (int k = 0; k < p.speed_levels; ++k)
    for (int m = 0; m < p.turn_levels; ++m) {
      const double v = p.v_max * k / (p.speed_levels - 1);
      const double omega = p.turn_levels == 1 ? 0.0 : p.omega_max * (2.0 * m / (p.turn_levels - 1) - 1.0);
      controls.push_back({v, omega});
    }
  // u_a until H_c/2, then u_b, held after H_c; a control horizon of one holds u_a throughout.
  const int switch_step = std::max(1, p.hc / 2);
  std::vector<ControlSequence> library;
  for (const Control& a : controls)
    for (const Control& b : controls) {
      // Standing still first is left out: J_loc sees only the first H_loc steps, so "stand still now, turn later"
      // would put off every turn away from the tracked points for ever (it did in vo_room, step 54 on).
      if (a.v == 0 && a.omega == 0) continue;
      if (p.hc < 2 && (b.v != a.v || b.omega != a.omega)) continue;
      // Turning, then driving straight (or the reverse) stays either way.
      if (!p.turn_back_sequences && a.omega * b.omega < 0) continue;
      ControlSequence sequence;
      for (int s = 0; s < p.hp; ++s) sequence.controls.push_back(s < switch_step ? a : b);
      library.push_back(std::move(sequence));
    }
  return library;
}

const ControlSequence& MpcExplorer::candidate(std::size_t s) const {
  return s < library_.size() ? library_[s] : *rest_of_plan_;
}

PlanarPose unicycle_step(const PlanarPose& pose, const Control& u, double t_e) {
  return {pose.x + t_e * u.v * std::cos(pose.heading), pose.y + t_e * u.v * std::sin(pose.heading),
          pose.heading + t_e * u.omega};
}

double obstacle_penalty(double distance, double d_sec, double d_des) {
  if (distance < d_sec) return 1.0;
  if (distance >= d_des) return 0.0;
  return 0.5 * (1.0 + std::cos(std::numbers::pi * (distance - d_sec) / (d_des - d_sec)));
}

MpcExplorer::MpcExplorer(const ExplorationParameters& parameters, const robots::RobotDescription& robot,
                         const World& belief)
    : p_(parameters), robot_(robot), library_(control_library(parameters)) {
  const Camera& camera = robot.stereo.camera;
  intrinsics_ = {camera.fx, camera.fy, camera.cx, camera.cy, robot.stereo.baseline, camera.width, camera.height,
                 p_.image_border};
  if (p_.stereo_range) {
    // What the odometry the explorer runs with (simulated_exploration: default options) can measure.
    const robots::MeasurableDisparities measurable = robots::measurable_disparities(robot.stereo);
    intrinsics_.min_usable_disparity = measurable.min;
    intrinsics_.max_usable_disparity = measurable.max;
    intrinsics_.right_image_margin = measurable.right_margin;
  }
  noise_.sigma_theta.setZero();
  noise_.sigma_theta.diagonal() << Eigen::Vector3d::Constant(p_.sigma_position * p_.sigma_position),
      Eigen::Vector3d::Constant(p_.sigma_rotation * p_.sigma_rotation);
  noise_.sigma_uvd = Eigen::Vector3d(p_.sigma_pixel * p_.sigma_pixel, p_.sigma_pixel * p_.sigma_pixel,
                                     p_.sigma_disparity * p_.sigma_disparity)
                         .asDiagonal();
  grid_ = PlanarGrid::covering(belief, p_.cell);
  resolution_ = belief.resolution();
  explored_.assign(grid_.size(), 0);
  obstacles_.assign(grid_.size(), 0);
  distance_.assign(grid_.size(), std::numeric_limits<float>::infinity());
}

Pose MpcExplorer::camera_at(const PlanarPose& pose, const robots::RobotState& robot) const {
  robots::HeadConfiguration head = robot.head;
  head.x = pose.x;
  head.y = pose.y;
  head.waist = pose.heading;
  return robots::left_camera_pose(robot_, head);
}

void MpcExplorer::observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
                          const robots::MapUpdate&) {
  localised_ = robot.localised;
  obstacles_ = obstacle_cells(map.world(), grid_, p_.obstacle_min_z, robot_.body_height);
  distance_ = obstacle_distance(grid_, obstacles_);
  const PlanarPose pose{robot.head.x, robot.head.y, robot.head.waist};
  for_each_swept_cell(grid_, obstacles_, pose, p_.sensor_range, p_.sensor_opening,
                      [&](std::size_t cell) { explored_[cell] = 1; });
  if (p_.frontier_weight > 0) {
    // Unexplored cells the body could stand in, reached over cells it fits in.
    std::vector<std::uint8_t> frontier(grid_.size()), passable(grid_.size());
    for (std::size_t c = 0; c < grid_.size(); ++c) {
      passable[c] = distance_[c] > robot_.body_radius;
      frontier[c] = !explored_[c] && passable[c];
    }
    to_frontier_ = distance_to_targets(grid_, frontier, passable);
  }
  points_.clear();
  for (const Eigen::Vector3d& f : frame.tracked_features) points_.push_back({f.x(), f.y(), f.z()});
  ExplorationStep step;
  step.step = int(history_.size()) + 1;
  step.pose = pose;
  step.tracked_points = int(points_.size());
  step.explored_cells = explored_free_cells();
  step.obstacle_cells = std::size_t(std::count(obstacles_.begin(), obstacles_.end(), std::uint8_t(1)));
  history_.push_back(step);
}

std::size_t MpcExplorer::explored_free_cells() const {
  std::size_t n = 0;
  for (std::size_t c = 0; c < explored_.size(); ++c) n += explored_[c] && !obstacles_[c];
  return n;
}

std::vector<StepCosts> MpcExplorer::rate_library(const PlanarPose& pose, const robots::RobotState& robot,
                                                 Evaluator& evaluator) {
  // The library, and the rest of the last step's plan (its first control done, its last held one step more): a
  // plan is kept unless another costs no more (ties go to the library, rated first), so that two near-equal
  // sequences that turn opposite ways cannot take turns for ever (they did: the robot rocked ±3° in place for 280
  // steps of vo_room).
  const std::size_t count = library_.size() + (rest_of_plan_ ? 1 : 0);
  const int hp = p_.hp;
  std::vector<PlanarPose> poses(count * std::size_t(hp));  // X_{n+1} .. X_{n+H_p} per sequence
  for (std::size_t s = 0; s < count; ++s) {
    PlanarPose x = pose;
    for (int k = 0; k < hp; ++k) poses[s * hp + k] = x = unicycle_step(x, candidate(s).controls[std::size_t(k)], p_.t_e);
  }
  std::vector<StepCosts> costs(count);

  // J_expl and J_obs per sequence.
  const double sector_area = p_.sensor_opening * p_.sensor_range * p_.sensor_range / 2;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::uint32_t> seen(grid_.size(), 0);  // stamps: a cell swept twice counts once
    std::uint32_t stamp = 0;
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      ++stamp;
      std::size_t fresh = 0;
      double obstacle = 0;
      for (int k = 0; k < hp; ++k) {
        const PlanarPose& x = poses[s * hp + k];
        for_each_swept_cell(grid_, obstacles_, x, p_.sensor_range, p_.sensor_opening, [&](std::size_t cell) {
          if (explored_[cell] || seen[cell] == stamp) return;
          seen[cell] = stamp;
          ++fresh;
        });
        const auto cell = grid_.index(x.x, x.y);
        obstacle += cell ? obstacle_penalty(distance_[*cell], p_.d_sec, p_.d_des) : 1.0;
      }
      costs[s].j_expl = 1.0 - double(fresh) * p_.cell * p_.cell / (hp * sector_area);
      costs[s].j_obs = obstacle / hp;
      if (p_.frontier_weight > 0) {
        const auto distance_at = [&](const PlanarPose& x) {
          const auto cell = grid_.index(x.x, x.y);
          return cell ? double(to_frontier_[*cell]) : std::numeric_limits<double>::infinity();
        };
        const double reach = hp * p_.t_e * p_.v_max;
        const double from = distance_at(pose), to = distance_at(poses[s * hp + std::size_t(hp - 1)]);
        costs[s].frontier_progress = std::isfinite(from) && std::isfinite(to) ? std::clamp((from - to) / reach, -1.0, 1.0)
                                     : std::isfinite(from)                    ? -1.0
                                                                              : 0.0;
        costs[s].j_expl -= p_.frontier_weight * costs[s].frontier_progress;
      }
    }
  });

  // N at X_{n+1} for every sequence and at X_{n+H_loc} when J_loc counts: the distinct future poses (sequences
  // that share their first controls share them), predicted once each.
  const bool with_loc = p_.w_loc > 0 && p_.h_loc > 0;
  if (!points_.empty()) {
    std::map<std::tuple<double, double, double>, int> distinct;
    std::vector<PlanarPose> targets;
    std::vector<int> next_of(count), loc_of(count, -1);
    const auto target = [&](const PlanarPose& x) {
      const auto [it, added] = distinct.emplace(std::make_tuple(x.x, x.y, x.heading), int(targets.size()));
      if (added) targets.push_back(x);
      return it->second;
    };
    for (std::size_t s = 0; s < count; ++s) {
      next_of[s] = target(poses[s * hp]);
      if (with_loc) loc_of[s] = target(poses[s * hp + std::size_t(p_.h_loc - 1)]);
    }
    const Pose here = camera_at(pose, robot);
    std::vector<Pose> cameras;
    for (const PlanarPose& x : targets) cameras.push_back(camera_at(x, robot));
    std::vector<PointVisibility> visibility;
    if (p_.predict == PredictionMode::occlusion) {
      // In the frame of the planar prediction (as the future cameras), each point drawn occlusion_pull voxels
      // towards the camera that saw it: a disparity that overshoots the surface puts the point in the voxel behind
      // the map's face, which would hide it from every pose, this one included.
      std::vector<Eigen::Vector3d> world_points;
      for (const TrackedPoint& t : points_) {
        const Eigen::Vector3d y = back_project(intrinsics_, t);
        world_points.push_back(here * (y - p_.occlusion_pull * resolution_ * y.normalized()));
      }
      visibility = evaluator.point_visibility(robot_.stereo.camera, cameras, world_points);
    }
    std::vector<int> predicted(targets.size());
    tbb::parallel_for(std::size_t(0), targets.size(), [&](std::size_t t) {
      std::vector<std::uint8_t> counted(points_.size(), 0);
      predicted_visible_count(intrinsics_, points_, cameras[t].inverse() * here, noise_, p_.s_proba, counted);
      int n = 0;
      for (std::size_t k = 0; k < points_.size(); ++k)
        n += counted[k] && (visibility.empty() || (visibility[t].status == PoseStatus::ok && !visibility[t].hidden[k]));
      predicted[t] = n;
    });
    for (std::size_t s = 0; s < count; ++s) {
      costs[s].predicted_next = predicted[std::size_t(next_of[s])];
      if (with_loc) {
        costs[s].predicted = predicted[std::size_t(loc_of[s])];
        costs[s].j_loc = 1.0 - double(costs[s].predicted) / double(points_.size());
      }
    }
  } else if (with_loc) {
    for (StepCosts& c : costs) c.j_loc = 1.0;  // nothing tracked: every sequence is as bad
  }
  const double sum = p_.weight_sum();
  for (StepCosts& c : costs) c.j = (p_.w_loc * c.j_loc + p_.w_expl * c.j_expl + p_.w_obs * c.j_obs) / sum;
  return costs;
}

PlanResult MpcExplorer::plan(robots::BeliefMap&, const robots::RobotState& robot, Evaluator& evaluator,
                             const Termination&) {
  const auto started = std::chrono::steady_clock::now();
  const PlanarPose pose{robot.head.x, robot.head.y, robot.head.waist};
  const std::vector<StepCosts> costs = rate_library(pose, robot, evaluator);
  // The first best sequence in library order, so that ties break the same way every run.
  const std::size_t best = std::size_t(
      std::min_element(costs.begin(), costs.end(), [](const StepCosts& a, const StepCosts& b) { return a.j < b.j; }) -
      costs.begin());
  const ControlSequence& chosen = candidate(best);
  const Control u = chosen.controls.front();
  ControlSequence rest;
  rest.controls.assign(chosen.controls.begin() + 1, chosen.controls.end());
  rest.controls.push_back(chosen.controls.back());
  rest_of_plan_ = std::move(rest);
  const PlanarPose next = unicycle_step(pose, u, p_.t_e);
  ExplorationStep& step = history_.back();
  step.control = u;
  step.costs = costs[best];
  step.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();

  PlanResult result;
  result.status = PlanStatus::chose;
  result.motion.head = robot.head;
  result.motion.head.x = next.x;
  result.motion.head.y = next.y;
  result.motion.head.waist = robots::wrap_angle(next.heading);
  result.motion.path_length = std::hypot(next.x - pose.x, next.y - pose.y);
  if (result.motion.path_length > 0) result.motion.path = {{pose.x, pose.y}, {next.x, next.y}};
  if (p_.predict == PredictionMode::occlusion && !points_.empty()) result.evaluations = 1;
  return result;
}

nlohmann::json MpcExplorer::outcome() const {
  return {{"steps", history_.size()},
          {"explored_cells", explored_free_cells()},
          {"explored_area_m2", double(explored_free_cells()) * p_.cell * p_.cell},
          {"localised", localised_}};
}

}  // namespace vantage::planners::mpc_exploration
