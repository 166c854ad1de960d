#include "planners/nbv_modelling/object_modelling.h"

#include "engine/figure.h"

#include "engine/error.h"
#include "engine/image_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <tuple>

namespace vantage::planners::nbv_modelling {

namespace {

std::vector<double> as_point(const PoseVector& v) { return {v.begin(), v.end()}; }
PoseVector as_vector(const std::vector<double>& x) { return {x[0], x[1], x[2], x[3], x[4], x[5]}; }

// Thrown from NEWUOA's objective when the termination condition is reached: minimise_from_starts then stops
// every optimisation and passes it on.
struct Terminated {};

}  // namespace

std::pair<Eigen::Vector3i, Eigen::Vector3i> grid_voxels(const World& world, const Eigen::AlignedBox3d& box) {
  // Voxels whose centre lies in the box (as the scene rules for shapes).
  Eigen::Vector3i lo, hi;
  const double res = world.resolution();
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, int(std::ceil((box.min()[a] - world.origin()[a]) / res - 0.5)));
    hi[a] = std::min(world.dims()[a], int(std::floor((box.max()[a] - world.origin()[a]) / res - 0.5)) + 1);
  }
  return {lo, hi};
}

bool has_free_neighbour(const World& world, const Eigen::Vector3i& v) {
  for (const auto& d : kFaceSteps) {
    const Eigen::Vector3i n = v + Eigen::Vector3i(d[0], d[1], d[2]);
    if (world.contains(n) && world.at(n).is_free()) return true;
  }
  return false;
}

ObjectModelling::ObjectModelling(robots::BeliefMap& map, const robots::RobotDescription& robot,
                                 const ModellingParameters& parameters)
    : robot_(robot), parameters_(parameters), rng_(parameters.seed * 7919 + 3) {
  {
    ModellingParameters copy = parameters;
    declare_parameters(copy).check();
  }
  const World& belief = map.world();
  const Eigen::AlignedBox3d& box = parameters_.grid;
  if (!belief.bounds().contains(box))
    throw InputError("", 0, "grid.min", "[" + quote_number(box.min().x()) + ", " + quote_number(box.min().y()) +
                     ", " + quote_number(box.min().z()) + "] .. [" + quote_number(box.max().x()) + ", " +
                     quote_number(box.max().y()) + ", " + quote_number(box.max().z()) + "]",
                     "a grid box inside the scene bounds");
  std::tie(grid_lo_, grid_hi_) = grid_voxels(belief, box);
  // The rating camera sees what stereo can match: its range is the stereo depth range, not the recognition range.
  rating_camera_ = robots::rating_camera(robot, parameters_.rating_width, parameters_.rating_height);
  rating_camera_.min_range = robot.stereo.min_depth;
  rating_camera_.max_range = robot.stereo.max_depth;
  initial_unknown_surface_ = unknown_surface(belief);
  view_sample_ = feasible_view_sample(robot, parameters_, belief);
  for (const PoseVector& view : view_sample_) view_sample_poses_.push_back(pose_from_vector(view));
  const PoseVector start = vector_looking_at(parameters_.start_position, parameters_.grid_centre());
  if (const FeasibilityCheck check = feasibility(belief, start); !check.feasible())
    throw InputError("", 0, "start.position",
                     quote_number(start[0]) + ", " + quote_number(start[1]) + ", " + quote_number(start[2]),
                     "a feasible first view (" + check.violation + ")");
}

std::vector<Eigen::Vector3i> ObjectModelling::unknown_surface_voxels(const World& belief) const {
  std::vector<Eigen::Vector3i> voxels;
  for (int z = grid_lo_.z(); z < grid_hi_.z(); ++z)
    for (int y = grid_lo_.y(); y < grid_hi_.y(); ++y)
      for (int x = grid_lo_.x(); x < grid_hi_.x(); ++x)
        if (belief.at({x, y, z}).label == Label::unknown && has_free_neighbour(belief, {x, y, z})) voxels.emplace_back(x, y, z);
  return voxels;
}

std::int64_t ObjectModelling::unknown_surface(const World& belief) const {
  return std::int64_t(unknown_surface_voxels(belief).size());
}

ObjectModelling::UnknownSurfaceLook ObjectModelling::look_at_unknown_surface(Evaluator& evaluator, const World& belief,
                                                                            std::int64_t limit) const {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3i& v : unknown_surface_voxels(belief)) points.push_back(belief.centre(v));
  // In chunks, so that a count past the limit ends early: while much of the surface is still to be seen, the first
  // chunk settles it (each point costs one voxel walk per pose of the sample). Shuffled (with a fixed seed, so
  // runs repeat), so that the chunks counted are a fair sample of the surface for the best view.
  std::shuffle(points.begin(), points.end(), std::mt19937_64(1));
  const std::size_t chunk = std::size_t(std::max<std::int64_t>(256, 2 * limit));
  UnknownSurfaceLook look;
  std::vector<std::int64_t> seen_by(view_sample_.size(), 0);
  std::int64_t visible = 0;
  bool over = false;
  for (std::size_t first = 0; first < points.size() && !over; first += chunk) {
    const std::span<const Eigen::Vector3d> part(points.data() + first, std::min(chunk, points.size() - first));
    std::vector<std::uint8_t> seen(part.size(), 0);
    const std::vector<PointVisibility> poses = evaluator.point_visibility(robot_.stereo.camera, view_sample_poses_, part);
    for (std::size_t p = 0; p < poses.size(); ++p)
      for (std::size_t k = 0; k < part.size(); ++k)
        if (poses[p].status == PoseStatus::ok && poses[p].in_view[k] && !poses[p].hidden[k]) {
          seen[k] = 1;
          ++seen_by[p];
        }
    visible += std::count(seen.begin(), seen.end(), std::uint8_t(1));
    over = visible > limit;
  }
  if (!over) look.visible = visible;
  const auto best = std::max_element(seen_by.begin(), seen_by.end());
  if (best != seen_by.end() && *best > 0) look.best_view = view_sample_[std::size_t(best - seen_by.begin())];
  return look;
}

std::int64_t ObjectModelling::unknown_in_grid(const World& belief) const {
  std::int64_t count = 0;
  for (int z = grid_lo_.z(); z < grid_hi_.z(); ++z)
    for (int y = grid_lo_.y(); y < grid_hi_.y(); ++y)
      for (int x = grid_lo_.x(); x < grid_hi_.x(); ++x) count += belief.at({x, y, z}).label == Label::unknown;
  return count;
}

std::vector<ObjectiveTerms> ObjectModelling::evaluate(Evaluator& evaluator, const std::vector<PoseVector>& vectors) {
  std::vector<Pose> poses;
  poses.reserve(vectors.size());
  for (const PoseVector& v : vectors) poses.push_back(pose_from_vector(v));
  EvaluateOptions options;
  options.landmark_min_px = std::uint32_t(parameters_.objective.landmark_min_px);
  options.volumetric = false;  // f_e needs pixel counts only
  const std::vector<ViewCounts> counts = evaluator.evaluate(rating_camera_, poses, options);
  std::vector<ObjectiveTerms> terms;
  terms.reserve(vectors.size());
  for (std::size_t i = 0; i < vectors.size(); ++i)
    terms.push_back(objective_terms(vectors[i], counts[i], rating_camera_.pixel_count(), parameters_.grid_centre(),
                                    detected_from_, parameters_.objective));
  evaluations_ += std::int64_t(vectors.size());
  return terms;
}

FeasibilityCheck ObjectModelling::feasibility(const World& belief, const PoseVector& v) const {
  return check_feasibility(robot_, parameters_.feasibility, parameters_.grid, belief, pose_from_vector(v));
}

void ObjectModelling::observe(robots::BeliefMap& map, const robots::RobotState&, const robots::StereoFrame& frame,
                              const robots::MapUpdate& update) {
  World& belief = map.world();
  const PoseVector& v = coming_.vector;
  bool detected = false;
  std::vector<Eigen::Vector3i> candidates;
  for (const Eigen::Vector3i& voxel : update.hit_voxels) {
    const Cell cell = belief.at(voxel);
    if (cell.label == Label::landmark) detected = true;
    const bool in_grid = (voxel.array() >= grid_lo_.array()).all() && (voxel.array() < grid_hi_.array()).all();
    if (in_grid && cell.label == Label::occupied && has_free_neighbour(belief, voxel)) candidates.push_back(voxel);
  }
  // Partial Fisher–Yates with the run's generator: the first landmarks_per_view candidates become landmarks.
  const std::size_t wanted = std::min(candidates.size(), std::size_t(std::max(0, parameters_.landmarks_per_view)));
  for (std::size_t k = 0; k < wanted && next_landmark_id_ < std::numeric_limits<std::uint16_t>::max(); ++k) {
    std::uniform_int_distribution<std::size_t> pick(k, candidates.size() - 1);
    std::swap(candidates[k], candidates[pick(rng_)]);
    belief.set(candidates[k], Cell::landmark(next_landmark_id_++));
    detected = true;
  }
  if (detected) detected_from_.push_back(frame.left_pose.translation());
  executed_.push_back(v);

  ModellingView record;
  record.view = int(executed_.size());
  record.vector = v;
  record.terms = coming_.terms;
  record.evaluations = coming_.evaluations;
  record.optimisation_s = coming_.seconds;
  record.starts = coming_.starts;
  record.newuoa_runs = int(coming_.minima.size());
  record.widest_batch = coming_.widest_batch;
  record.infeasible_skipped = coming_.skipped;
  record.minima = coming_.minima;
  record.unknown_surface = unknown_surface(belief);
  record.unknown_surface_fraction =
      double(record.unknown_surface) / double(std::max<std::int64_t>(1, initial_unknown_surface_));
  record.landmarks = int(next_landmark_id_) - 1;
  record_ = record;
  stalled_ = unknown_before_ - unknown_in_grid(belief) < parameters_.stop_min_change;
  landscape_due_ = record.view == 1;
}

PlanStatus ObjectModelling::progress() const {
  if (modelled_) return PlanStatus::done;
  return PlanStatus::chose;
}

robots::Motion ObjectModelling::commit(Choice choice, Evaluator& evaluator, const World& belief) {
  coming_ = std::move(choice);
  unknown_before_ = unknown_in_grid(belief);
  // What the planner expects to see there (belief labels, landmarks by id), at the head's resolution.
  expected_view_ = evaluator.render(robot_.stereo.camera, pose_from_vector(coming_.vector));
  robots::Motion motion;
  motion.left_camera = pose_from_vector(coming_.vector);
  return motion;
}

std::optional<robots::Motion> ObjectModelling::start(robots::BeliefMap& map, const robots::RobotState&, Evaluator& evaluator) {
  const PoseVector start = vector_looking_at(parameters_.start_position, parameters_.grid_centre());
  Choice choice;
  choice.vector = start;
  choice.terms = evaluate(evaluator, {start}).front();
  choice.evaluations = 1;
  return commit(std::move(choice), evaluator, map.world());
}

PlanResult ObjectModelling::plan(robots::BeliefMap& map, const robots::RobotState&, Evaluator& evaluator,
                                 const Termination& termination) {
  const World& belief = map.world();
  PlanResult result;
  if (landscape_due_) {
    landscape_ = landscape(evaluator, belief);
    landscape_due_ = false;
  }
  // Modelled once what a feasible view could still see of the unknown surface is small enough.
  const auto limit = std::int64_t(std::floor(parameters_.stop_fraction * double(initial_unknown_surface_)));
  const UnknownSurfaceLook look = look_at_unknown_surface(evaluator, belief, limit);
  visible_unknown_surface_ = look.visible;
  if (visible_unknown_surface_) {
    modelled_ = true;
    result.status = PlanStatus::done;
    return result;
  }
  if (stalled_) {
    result.status = PlanStatus::no_progress;
    return result;
  }
  const std::int64_t before = evaluations_;
  plan_started_at_ = before;
  terminated_ = false;
  std::optional<Choice> next;
  try {
    switch (parameters_.strategy) {
      case ViewStrategy::newuoa:
        next = next_newuoa(evaluator, belief, termination,
                           parameters_.newuoa.start_at_unknown ? look.best_view : std::nullopt);
        break;
      case ViewStrategy::circle: next = next_circle(evaluator, belief); break;
      case ViewStrategy::random: next = next_random(evaluator, belief); break;
    }
  } catch (...) {
    if (!terminated_) throw;
    result.status = PlanStatus::timeout;
    result.evaluations = evaluations_ - before;
    return result;
  }
  result.evaluations = evaluations_ - before;
  if (!next) {
    result.status = PlanStatus::no_reachable_view;
    return result;
  }
  result.status = PlanStatus::chose;
  result.motion = commit(std::move(*next), evaluator, belief);
  return result;
}

nlohmann::json ObjectModelling::outcome() const {
  return {{"modelled", modelled_},
          {"views", record_.view},
          {"unknown_surface", record_.unknown_surface},
          {"initial_unknown_surface", initial_unknown_surface_},
          {"unknown_surface_fraction", record_.unknown_surface_fraction},
          {"visible_unknown_surface", visible_unknown_surface_ ? nlohmann::json(*visible_unknown_surface_) : nlohmann::json()},
          {"landmarks", record_.landmarks}};
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_newuoa(Evaluator& evaluator, const World& belief,
                                                                    const Termination& termination,
                                                                    const std::optional<PoseVector>& extra_start) {
  const Eigen::Vector3d g = parameters_.grid_centre();
  const PoseVector& previous = executed_.back();
  // The computed start: the previous camera turned 90° about the vertical axis through the grid centre, at the
  // same distance, looking at the grid centre.
  const Eigen::Vector3d offset = Eigen::Vector3d(previous[0], previous[1], previous[2]) - g;
  const Eigen::Vector3d turned = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) * offset;
  const Eigen::Vector3d s = g + turned;
  Eigen::Vector3d radial(turned.x(), turned.y(), 0);
  radial = radial.norm() > 1e-9 ? radial.normalized() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d tangential = Eigen::Vector3d::UnitZ().cross(radial);
  std::vector<std::vector<double>> starts{as_point(vector_looking_at(s, g))};
  for (const Eigen::Vector3d& o : parameters_.newuoa.start_offsets)
    starts.push_back(as_point(vector_looking_at(s + o.x() * radial + o.y() * tangential + o.z() * Eigen::Vector3d::UnitZ(), g)));
  // Ours: the sampled feasible view that sees the most of what is left to see, so that small patches the starts
  // round the computed one do not reach are still found.
  if (extra_start) starts.push_back(as_point(*extra_start));

  NewuoaOptions options;
  options.rho_beg = parameters_.newuoa.rho_beg;
  options.rho_end = parameters_.newuoa.rho_end;
  options.max_evaluations = parameters_.newuoa.max_evaluations;
  options.restart_cap = parameters_.newuoa.restart_cap;
  options.concurrent = parameters_.newuoa.concurrent;
  const BatchObjective objective = [&](const std::vector<std::vector<double>>& points) {
    std::vector<PoseVector> vectors;
    vectors.reserve(points.size());
    for (const auto& x : points) vectors.push_back(as_vector(x));
    if (termination.reached(evaluations_ - plan_started_at_)) {
      terminated_ = true;  // NLopt may wrap what is thrown from its callback: the flag says why it stopped
      throw Terminated{};
    }
    std::vector<double> values;
    for (const ObjectiveTerms& t : evaluate(evaluator, vectors)) values.push_back(t.f_e);
    return values;
  };
  BatchStatistics stats;
  const std::vector<StartResult> results = minimise_from_starts(starts, objective, options, &stats);

  // Every optimum and every start, best first: infeasible ones fall back to the next best.
  std::vector<std::pair<double, std::vector<double>>> ranked;
  for (const StartResult& r : results) {
    ranked.emplace_back(r.f, r.x);
    ranked.emplace_back(r.f_start, r.start);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Choice choice;
  choice.starts = int(starts.size());
  choice.widest_batch = stats.widest_batch;
  choice.seconds = stats.seconds;
  for (const StartResult& r : results) choice.minima.insert(choice.minima.end(), r.runs.begin(), r.runs.end());
  for (const auto& [f, x] : ranked) {
    if (!feasibility(belief, as_vector(x)).feasible()) {
      ++choice.skipped;
      continue;
    }
    choice.vector = as_vector(x);
    choice.terms = evaluate(evaluator, {choice.vector}).front();
    choice.evaluations = stats.evaluations + 1;
    return choice;
  }
  return std::nullopt;
}

ObjectModelling::Choice ObjectModelling::scored_baseline_view(Evaluator& evaluator, const PoseVector& v, int skipped) {
  Choice choice;
  choice.vector = v;
  choice.terms = evaluate(evaluator, {v}).front();
  choice.evaluations = 1;
  choice.skipped = skipped;
  return choice;
}

std::vector<PoseVector> ObjectModelling::circle_views() const {
  // Ring after ring, step_deg apart from the bearing of the first view on, each view looking at the ring's aim
  // point on the grid's vertical axis; ring k turned by k·step / rings so that no two rings share a bearing.
  const Eigen::Vector3d g = parameters_.grid_centre();
  const Eigen::Vector3d first = parameters_.start_position - g;
  const double bearing = std::atan2(first.y(), first.x());
  const int per_ring = int(std::ceil(2 * std::numbers::pi / parameters_.circle_step - 1e-9));
  const std::size_t rings = parameters_.circle_rings.size();
  std::vector<PoseVector> views;
  for (std::size_t ring = 0; ring < rings; ++ring) {
    const Eigen::Vector3d& r = parameters_.circle_rings[ring];  // radius, camera height, aim height
    for (int k = 0; k < per_ring; ++k) {
      const double angle = bearing + (k + double(ring) / double(rings)) * parameters_.circle_step;
      views.push_back(vector_looking_at({g.x() + r.x() * std::cos(angle), g.y() + r.x() * std::sin(angle), r.y()},
                                        {g.x(), g.y(), r.z()}));
    }
  }
  return views;
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_circle(Evaluator& evaluator, const World& belief) {
  // The next feasible view of the rings not yet taken or skipped; one within 5 cm of a view already taken (the
  // start may be one of the ring views) is passed over, so that no view repeats.
  const std::vector<PoseVector> views = circle_views();
  const auto taken = [&](const PoseVector& v) {
    return std::any_of(executed_.begin(), executed_.end(), [&](const PoseVector& e) {
      return (Eigen::Vector3d(e[0], e[1], e[2]) - Eigen::Vector3d(v[0], v[1], v[2])).norm() < 0.05;
    });
  };
  Choice choice;
  while (next_circle_view_ < views.size()) {
    const PoseVector& v = views[next_circle_view_++];
    if (taken(v)) continue;
    if (!feasibility(belief, v).feasible()) {
      ++choice.skipped;
      continue;
    }
    return scored_baseline_view(evaluator, v, choice.skipped);
  }
  return std::nullopt;
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_random(Evaluator& evaluator, const World& belief) {
  // Feasible views at random: horizontal distance in [d_min, max_distance] from the grid centre, height within
  // the C_z interval, looking at a random point of the grid box, tilt within the Θ_x interval.
  const Eigen::Vector3d g = parameters_.grid_centre();
  const ObjectiveParameters& q = parameters_.objective;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Choice choice;
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double angle = 2 * std::numbers::pi * unit(rng_);
    const double radius = q.d_min + (parameters_.random_max_distance - q.d_min) * unit(rng_);
    const double z = q.camera_z.lo + (q.camera_z.hi - q.camera_z.lo) * unit(rng_);
    const Eigen::Vector3d position(g.x() + radius * std::cos(angle), g.y() + radius * std::sin(angle), z);
    const Eigen::AlignedBox3d& box = parameters_.grid;
    const Eigen::Vector3d target = box.min() + (box.max() - box.min()).cwiseProduct(
                                                   Eigen::Vector3d(unit(rng_), unit(rng_), unit(rng_)));
    const PoseVector v = vector_looking_at(position, target);
    if (v[4] < q.tilt.lo || v[4] > q.tilt.hi || !feasibility(belief, v).feasible()) {
      ++choice.skipped;
      continue;
    }
    return scored_baseline_view(evaluator, v, choice.skipped);
  }
  return std::nullopt;
}

std::vector<double> ObjectModelling::landscape(Evaluator& evaluator, const World& belief) {
  const int n = parameters_.landscape_cells;
  const Eigen::AlignedBox3d bounds = belief.bounds();
  const Eigen::Vector3d g = parameters_.grid_centre();
  const auto& offsets = parameters_.landscape_tilt_offsets;
  std::vector<PoseVector> vectors;
  vectors.reserve(std::size_t(n) * n * offsets.size());
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const Eigen::Vector3d position(bounds.min().x() + (ix + 0.5) * bounds.sizes().x() / n,
                                     bounds.min().y() + (iy + 0.5) * bounds.sizes().y() / n, parameters_.landscape_camera_z);
      for (double offset : offsets) {
        PoseVector v = vector_looking_at(position, g);
        v[4] += offset;
        vectors.push_back(v);
      }
    }
  const std::int64_t counted = evaluations_;
  const std::vector<ObjectiveTerms> terms = evaluate(evaluator, vectors);
  evaluations_ = counted;  // the picture is not part of the planning
  std::vector<double> values(std::size_t(n) * n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t cell = 0; cell < values.size(); ++cell)
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      const ObjectiveTerms& t = terms[cell * offsets.size() + k];
      if (t.valid && !(t.f_e >= values[cell])) values[cell] = t.f_e;  // NaN compares false: the first valid wins
    }
  return values;
}

std::string ObjectModelling::encode_landscape_png(const World& belief, const std::vector<double>& values, int scale) const {
  const int n = parameters_.landscape_cells;
  std::vector<double> valid;
  for (double v : values)
    if (std::isfinite(v)) valid.push_back(v);
  std::sort(valid.begin(), valid.end());
  // Colours from the best value up to the 90th percentile: the distance penalty reaches e^(γ d_min) near the
  // centre and would otherwise squeeze every other cell into one shade. Lower f_e is better, and brighter, as in
  // the paper's figure ("darker points mean worse evaluations").
  const double best = valid.empty() ? 0 : valid.front();
  const double worst = valid.empty() ? 1 : valid[std::size_t(0.9 * double(valid.size() - 1))];
  const Eigen::AlignedBox3d bounds = belief.bounds();
  const Eigen::Vector2d cell = bounds.sizes().head<2>() / n;
  figure::MapFigure figure("Object modelling: best f_e over camera x, y after the first view",
                           bounds.min().head<2>(), cell, n, n, std::max(scale, figure::readable_scale(n)));
  const cv::Scalar no_view(40, 40, 40);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const double v = values[std::size_t(iy) * n + ix];
      figure.fill_cell(ix, iy, std::isfinite(v) ? cv::Scalar(figure::viridis(worst > best ? (worst - v) / (worst - best) : 1.0))
                                                : no_view);
    }
  // The NEWUOA search box and the object (the box's centre, where every view looks).
  const Eigen::AlignedBox3d& box = parameters_.grid;
  cv::rectangle(figure.plot(), figure.pixel(box.min().head<2>()), figure.pixel(box.max().head<2>()),
                figure::colour::vermillion, 2);
  cv::drawMarker(figure.plot(), figure.pixel(parameters_.grid_centre().head<2>()), figure::colour::white,
                 cv::MARKER_CROSS, 14, 2, cv::LINE_AA);
  char subtitle[160];
  std::snprintf(subtitle, sizeof subtitle, "camera at z = %.2f m looking at the object, best of %zu tilts per cell",
                parameters_.landscape_camera_z, parameters_.landscape_tilt_offsets.size());
  figure.set_subtitle(subtitle);
  figure.set_colour_bar(worst, best, "f_e (lower = better)");
  using Mark = figure::LegendItem::Mark;
  figure.add_legend({Mark::swatch, cv::Scalar(figure::viridis(0)), "f_e at or above the 90th percentile"});
  figure.add_legend({Mark::swatch, no_view, "no valid view from here"});
  figure.add_legend({Mark::outline, figure::colour::vermillion, "the object's grid (grid.min to grid.max)"});
  figure.add_legend({Mark::none, figure::colour::white, "white +: the object (the box centre, where every view looks)"});
  return figure.encode_png();
}

}  // namespace vantage::planners::nbv_modelling
