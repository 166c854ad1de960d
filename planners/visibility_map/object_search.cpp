#include "planners/visibility_map/object_search.h"

#include "engine/error.h"
#include "planners/visibility_map/rating.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace vantage::planners::visibility_map {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::int64_t unknown_voxels(const World& world) {
  std::int64_t unknown = 0;
  for (int z = 0; z < world.dims().z(); ++z)
    for (int y = 0; y < world.dims().y(); ++y)
      for (int x = 0; x < world.dims().x(); ++x) unknown += world.at({x, y, z}).label == Label::unknown;
  return unknown;
}

const SearchParameters& checked(const SearchParameters& p) {
  SearchParameters copy = p;
  declare_parameters(copy).check();
  return p;
}

}  // namespace

double movement_cost(const robots::RobotDescription& robot, const SearchParameters& p, const robots::HeadConfiguration& now,
                     const Candidate& c, bool same_cell, double nf) {
  const bool paper = p.mc_units == SearchParameters::McUnits::paper;
  const double length = paper ? 1 / 0.05 : 1.0, angle = paper ? 180 / std::numbers::pi : 1.0;
  if (!same_cell) return p.alpha_nf * nf * length;
  const double pan = robots::wrap_angle(c.pan - now.waist);
  if (pan >= robot.pan_min && pan <= robot.pan_max)
    return angle * std::sqrt(p.alpha_pan * std::pow(pan - now.pan, 2) + p.alpha_tilt * std::pow(c.tilt - now.tilt, 2));
  return p.alpha_waist * angle * std::abs(robots::wrap_angle(c.pan - now.waist - now.pan));
}

robots::NavigationGrid planning_navigation_map(const World& belief, const robots::RobotDescription& robot, double step,
                                               const std::vector<Eigen::Vector2d>& walked,
                                               const std::vector<Eigen::Vector2d>& blocked) {
  robots::NavigationGrid nav = robots::footprint_map(belief, robot, step);
  const auto mark = [&nav](const std::vector<Eigen::Vector2d>& places, robots::NavCell as) {
    for (const Eigen::Vector2d& xy : places)
      if (const auto c = nav.cell_of(xy)) nav.cells[std::size_t(c->y()) * nav.nx + c->x()] = as;
  };
  mark(walked, robots::NavCell::free);
  mark(blocked, robots::NavCell::blocked);
  return nav;
}

World initial_belief(const World& like, const robots::RobotDescription& robot, const SearchParameters& p) {
  World belief(like.origin(), like.resolution(), like.dims(), Cell::unknown());
  // The robot stands in free space: the square around it, above the floor layer, up to above its head.
  const double r = p.start_free_radius;
  const auto lo = belief.voxel_at({p.start_x - r, p.start_y - r, like.origin().z() + like.resolution() * 1.5});
  const auto hi = belief.voxel_at({p.start_x + r, p.start_y + r,
                                   std::min(like.bounds().max().z() - 1e-6, robot.camera_heights[0] + 0.1)});
  if (!lo || !hi) {
    const Eigen::AlignedBox3d b = like.bounds();
    const bool x_inside = p.start_x - r >= b.min().x() && p.start_x + r <= b.max().x();
    throw InputError("", 0, x_inside ? "start_y" : "start_x", quote_number(x_inside ? p.start_y : p.start_x),
                     "a start whose free square (start_free_radius " + quote_number(r) + ") lies inside the scene bounds");
  }
  belief.fill(*lo, *hi + Eigen::Vector3i::Ones(), Cell::free());
  return belief;
}

robots::HeadConfiguration start_configuration(const robots::RobotDescription& robot, const SearchParameters& p) {
  const robots::HeadConfiguration start{p.start_x, p.start_y, robot.camera_heights[0], 0.0, p.start_tilt, p.start_yaw};
  // The start has no head pan, so only the waist (start_yaw_deg) and the tilt (start_tilt_deg) can break a limit.
  const double deg = 180 / std::numbers::pi;
  if (p.start_tilt < robot.tilt_min || p.start_tilt > robot.tilt_max)
    throw InputError("", 0, "start_tilt_deg", quote_number(p.start_tilt * deg),
                     "a tilt within the head's limits [" + quote_number(robot.tilt_min * deg) + ", " +
                         quote_number(robot.tilt_max * deg) + "] deg");
  if (const std::string violation = robots::limit_violation(robot, start); !violation.empty())
    throw InputError("", 0, "start_yaw_deg", quote_number(p.start_yaw * deg), "a start within the joint limits (" + violation + ")");
  return start;
}

ObjectSearch::ObjectSearch(robots::BeliefMap& map, const robots::RobotDescription& robot,
                           const SearchParameters& parameters, TargetDetector& detector)
    : robot_(robot),
      parameters_(checked(parameters)),
      detector_model_(detector_model(parameters, robot.recognition_min_range, robot.recognition_max_range)),
      detector_(detector),
      probability_(map.world(), presence_prior(parameters)),
      visibility_(map.world(),
                  make_visibility_grid(map.world(), parameters.xy_step, robot.camera_heights, parameters.orientation_step,
                                       robot.tilt_min, robot.tilt_max),
                  robots::rating_camera(robot, parameters.rating_width, parameters.rating_height),
                  robot.recognition_min_range, robot.recognition_max_range),
      lut_detection_weight_(lut_detection_weights(visibility_, detector_model_)),
      rating_camera_(robots::rating_camera(robot, parameters.rating_width, parameters.rating_height)) {
  probability_.write_weights(map.world());
}

void ObjectSearch::observe(robots::BeliefMap& map, const robots::RobotState& robot, const robots::StereoFrame& frame,
                           const robots::MapUpdate& update) {
  World& belief = map.world();
  const std::vector<Detection> detections = detector_.detect(frame);
  probability_.update(belief, update, detections, detector_model_);
  probability_.write_weights(belief);

  ViewRecord record;
  record.view = ++views_;
  record.configuration = robot.head;
  record.pose = frame.left_pose;
  if (last_plan_) {
    record.dp = last_plan_->dp;
    record.ni = last_plan_->ni;
    record.mc = last_plan_->mc;
    record.rf = last_plan_->rf;
    record.candidates = last_plan_->candidates;
    record.rated = last_plan_->rated;
    record.rated_exactly = last_plan_->rated_exactly;
    record.times = last_plan_->times;
  }
  record.distance = robot.walked;
  record.unknown_fraction = double(unknown_voxels(belief)) / double(belief.voxel_count());
  const std::optional<Eigen::Vector3i> best = probability_.most_probable();
  record.target_mass = best ? probability_.mass_near(*best, 1) : 0.0;
  record.estimate = best ? std::optional(belief.centre(*best)) : std::nullopt;
  found_ = record.target_mass >= parameters_.found_threshold;
  record.found = found_;
  record_ = record;
  cut_short_ = {};
}

PlanStatus ObjectSearch::progress() const {
  return found_ && !parameters_.keep_going ? PlanStatus::done : PlanStatus::chose;
}

void ObjectSearch::moved(const robots::MotionResult& result) {
  if (!last_plan_) return;
  // The cells the body passed through are free whatever the map says later (see walked_): every waypoint of a
  // completed walk, those before the one the safety stop refused of a walk cut short.
  for (const Eigen::Vector2d& xy : last_plan_->waypoints) {
    if (!result.completed && result.blocked && xy == *result.blocked) break;
    walked_.push_back(xy);
  }
  if (result.completed) return;
  // The robot felt what its map does not hold yet; the next plan (from where it stopped) avoids that cell.
  if (result.blocked) blocked_.push_back(*result.blocked);
  cut_short_ = last_plan_->times;
}

PlanResult ObjectSearch::plan(robots::BeliefMap& map, const robots::RobotState& robot, Evaluator& evaluator,
                              const Termination& termination) {
  PlanResult result;
  bool terminated = false;
  std::optional<SearchPlan> chosen =
      choose(map.world(), robot.head, evaluator, termination, false, result.evaluations, terminated);
  if (!chosen && !terminated) {
    // Nothing the visibility map proposes can be reached: look around from here (the current cell's
    // configurations), which always can.
    chosen = choose(map.world(), robot.head, evaluator, termination, true, result.evaluations, terminated);
  }
  if (!chosen) {
    result.status = terminated ? PlanStatus::timeout : PlanStatus::no_reachable_view;
    return result;
  }
  chosen->times += cut_short_;
  last_plan_ = chosen;
  result.status = PlanStatus::chose;
  result.motion.head = chosen->configuration;
  result.motion.path = chosen->waypoints;
  result.motion.path_length = chosen->path.length;
  return result;
}

std::optional<SearchPlan> ObjectSearch::choose(World& belief, const robots::HeadConfiguration& now, Evaluator& evaluator,
                                               const Termination& termination, bool look_around_here,
                                               std::int64_t& evaluations, bool& terminated) {
  SearchPlan plan;
  auto start = std::chrono::steady_clock::now();
  visibility_.update(belief);
  plan.times.visibility_map_s = seconds_since(start);

  // The navigation grid comes first (it is counted as path-planning time): the candidates are restricted to
  // the configurations the robot can take now.
  start = std::chrono::steady_clock::now();
  const robots::NavigationGrid nav = planning_navigation_map(belief, robot_, parameters_.xy_step, walked_, blocked_);
  const auto here = nav.cell_of({now.x, now.y});
  if (!here) throw std::logic_error("ObjectSearch: the robot stands outside the navigation grid");
  // The paper's NF runs on the projected occupancy grid without saying what unknown cells are. With
  // walk_unknown (the default) NF and A* pass through unknown cells, optimistically, and the robot walks the
  // path with a safety stop at the first cell the real room blocks; without it they keep to known free cells,
  // and a cell NF cannot reach is a configuration the robot cannot take this step. Walking only through known
  // space kept the robot in the half of the room it started in: a cell counts as known once half of its body
  // slice is, and the flanks of the large obstacle needed many views of their own before that (the target
  // behind it was found in 2 of 10 seeds within 15 views).
  const std::vector<double> nf = robots::navigation_function(nav, *here, parameters_.walk_unknown);
  const double nav_s = seconds_since(start);

  start = std::chrono::steady_clock::now();
  const CandidateSet set =
      plan_candidates(visibility_, belief, nav, nf, probability_, lut_detection_weight_, parameters_, views_);
  plan.candidates = set.candidates.size();
  plan.local_maxima = set.local_maxima;
  plan.clusters = set.clusters;
  plan.times.candidates_s = seconds_since(start);

  start = std::chrono::steady_clock::now();
  const std::vector<Candidate> own = look_around_here ? candidates_here(visibility_, {now.x, now.y}) : std::vector<Candidate>{};
  std::vector<RatedCandidate> rateable;
  std::vector<Pose> poses;
  for (const Candidate& c : look_around_here ? own : set.candidates) {
    const auto cell = nav.cell_of(c.position.head<2>());
    if (!cell) continue;
    const double nf_there = nf[std::size_t(cell->y()) * nav.nx + cell->x()];
    if (!std::isfinite(nf_there)) continue;
    rateable.push_back({&c, *cell, movement_cost(robot_, parameters_, now, c, *cell == *here, nf_there)});
    const robots::HeadConfiguration q{c.position.x(), c.position.y(), c.position.z(), 0.0, c.tilt, c.pan};
    poses.push_back(robots::left_camera_pose(robot_, q));
  }
  const double path_prep_s = nav_s + seconds_since(start);

  start = std::chrono::steady_clock::now();
  // A camera in an unknown voxel cannot be rated (PoseStatus::inside_unknown), yet with walk_unknown the robot
  // may plan to stand where its head is in unknown space: once there, that voxel holds its head and so is free.
  // The rating assumes exactly that: those camera voxels are free while the batch is rated, then unknown again.
  const RatingWeights weights{parameters_.lambda_dp, parameters_.lambda_ni, parameters_.lambda_mc,
                              probability_.total_weight(), unknown_voxels(belief)};
  std::vector<Eigen::Vector3i> assumed_free;
  for (const Pose& pose : poses)
    if (const auto v = belief.voxel_at(pose.translation()); v && belief.at(*v).label == Label::unknown) {
      belief.set(*v, Cell::free());
      assumed_free.push_back(*v);
    }
  BoundedRating rating(evaluator, rating_camera_, rateable, poses, weights, parameters_.rate_all);
  double rating_s = seconds_since(start), selection_s = 0;

  std::optional<SearchPlan> chosen;
  for (;;) {
    start = std::chrono::steady_clock::now();
    const std::optional<std::size_t> best = rating.best(termination, evaluations);
    rating_s += seconds_since(start);
    if (!best) break;
    start = std::chrono::steady_clock::now();
    const RatedCandidate& r = rating[*best];
    // The current view again teaches nothing new but costs nothing: never pick it.
    const bool current = r.cell == *here &&
                         std::abs(robots::wrap_angle(r.candidate->pan - now.waist - now.pan)) < 1e-6 &&
                         std::abs(r.candidate->tilt - now.tilt) < 1e-6 && std::abs(r.candidate->position.z() - now.z) < 1e-6;
    const auto path = current ? std::nullopt : robots::a_star(nav, *here, r.cell, parameters_.walk_unknown);
    selection_s += seconds_since(start);
    if (!path) {
      rating.reject(*best);
      continue;
    }
    plan.path = *path;
    for (const Eigen::Vector2i& c : path->cells) plan.waypoints.push_back(nav.centre(c));
    plan.dp = r.dp;
    plan.ni = r.ni;
    plan.mc = r.mc;
    plan.rf = r.rf;
    robots::HeadConfiguration q{r.candidate->position.x(), r.candidate->position.y(), r.candidate->position.z(), 0.0,
                                r.candidate->tilt, r.candidate->pan};
    if (r.cell == *here) {
      const double pan = robots::wrap_angle(r.candidate->pan - now.waist);
      if (pan >= robot_.pan_min && pan <= robot_.pan_max) {
        q.waist = now.waist;
        q.pan = pan;
      }
    }
    plan.configuration = q;
    chosen = plan;
    break;
  }
  for (const Eigen::Vector3i& v : assumed_free) belief.set(v, Cell::unknown());
  evaluations += rating.evaluations();
  terminated = rating.terminated();
  if (!chosen) return chosen;
  chosen->rated = rating.rateable();
  chosen->rated_exactly = rating.rated_exactly();
  chosen->times.rating_s = rating_s;
  chosen->times.path_s = path_prep_s + selection_s;
  return chosen;
}

nlohmann::json ObjectSearch::outcome() const {
  // No estimate (null) while no one place is most probable.
  const std::optional<Eigen::Vector3i> best = probability_.most_probable();
  nlohmann::json outcome = {{"found", found_}, {"views", views_}, {"target_mass", record_.target_mass},
                            {"estimate", nullptr}, {"estimate_voxel", nullptr}};
  if (record_.estimate) outcome["estimate"] = {record_.estimate->x(), record_.estimate->y(), record_.estimate->z()};
  if (best) outcome["estimate_voxel"] = {best->x(), best->y(), best->z()};
  return outcome;
}

}  // namespace vantage::planners::visibility_map
