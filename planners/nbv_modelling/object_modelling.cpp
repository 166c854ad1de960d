#include "planners/nbv_modelling/object_modelling.h"

#include "engine/error.h"
#include "engine/rgb_png.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

namespace vantage::planners {

namespace {

constexpr std::array<std::array<int, 3>, 6> kNeighbours{{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}};

bool has_free_neighbour(const World& world, const Eigen::Vector3i& v) {
  for (const auto& d : kNeighbours) {
    const Eigen::Vector3i n = v + Eigen::Vector3i(d[0], d[1], d[2]);
    if (world.contains(n) && world.at(n).is_free()) return true;
  }
  return false;
}

std::vector<double> as_point(const PoseVector& v) { return {v.begin(), v.end()}; }
PoseVector as_vector(const std::vector<double>& x) { return {x[0], x[1], x[2], x[3], x[4], x[5]}; }

}  // namespace

ViewStrategy view_strategy_from_name(std::string_view name) {
  if (name == "newuoa") return ViewStrategy::newuoa;
  if (name == "circle") return ViewStrategy::circle;
  if (name == "random") return ViewStrategy::random;
  throw InputError("--strategy", 0, "strategy", std::string(name), "newuoa | circle | random");
}

std::string to_string(ViewStrategy strategy) {
  switch (strategy) {
    case ViewStrategy::newuoa: return "newuoa";
    case ViewStrategy::circle: return "circle";
    case ViewStrategy::random: return "random";
  }
  return "?";
}

ObjectModelling::ObjectModelling(const World& truth, const robots::RobotDescription& robot,
                                 const ModellingParameters& parameters, ViewStrategy strategy, std::uint64_t seed,
                                 const std::string& backend)
    : truth_(truth),
      robot_(robot),
      parameters_(parameters),
      strategy_(strategy),
      belief_(truth.origin(), truth.resolution(), truth.dims(), Cell::free()),
      stereo_(truth, robot, seed, parameters.stereo_stride),
      rng_(seed * 7919 + 3) {
  const Eigen::AlignedBox3d& box = parameters_.grid;
  if (!truth.bounds().contains(box))
    throw InputError(parameters_.source, 0, "grid", "[" + quote_number(box.min().x()) + ", " + quote_number(box.min().y()) +
                     ", " + quote_number(box.min().z()) + "] .. [" + quote_number(box.max().x()) + ", " +
                     quote_number(box.max().y()) + ", " + quote_number(box.max().z()) + "]",
                     "a box inside the scene bounds");
  // Voxels whose centre lies in the box (as the scene rules for shapes).
  const double res = truth.resolution();
  for (int a = 0; a < 3; ++a) {
    grid_lo_[a] = std::max(0, int(std::ceil((box.min()[a] - truth.origin()[a]) / res - 0.5)));
    grid_hi_[a] = std::min(truth.dims()[a], int(std::floor((box.max()[a] - truth.origin()[a]) / res - 0.5)) + 1);
  }
  // The belief: the truth outside the grid box (the robot knows the room), unknown inside it. Landmarks of the
  // truth are not known to the robot: they become occupied.
  for (int z = 0; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x)
        if (const Cell c = truth.at({x, y, z}); !c.is_free())
          belief_.set({x, y, z}, c.is_solid() ? Cell::occupied() : c);
  belief_.fill(grid_lo_, grid_hi_, Cell::unknown());
  rater_ = make_evaluator(backend, belief_);
  // The rating camera sees what stereo can match: its range is the stereo depth range, not the recognition range.
  rating_camera_ = robots::rating_camera(robot, parameters_.rating_width, parameters_.rating_height);
  rating_camera_.min_range = robot.stereo.min_depth;
  rating_camera_.max_range = robot.stereo.max_depth;
  initial_unknown_surface_ = unknown_surface();
  const PoseVector start = vector_looking_at(parameters_.start_position, parameters_.grid_centre());
  if (const FeasibilityCheck check = feasibility(start); !check.feasible())
    throw InputError(parameters_.source, 0, "start.position",
                     quote_number(start[0]) + ", " + quote_number(start[1]) + ", " + quote_number(start[2]),
                     "a feasible first view (" + check.violation + ")");
}

std::int64_t ObjectModelling::unknown_surface() const {
  std::int64_t count = 0;
  for (int z = grid_lo_.z(); z < grid_hi_.z(); ++z)
    for (int y = grid_lo_.y(); y < grid_hi_.y(); ++y)
      for (int x = grid_lo_.x(); x < grid_hi_.x(); ++x)
        if (belief_.at({x, y, z}).label == Label::unknown && has_free_neighbour(belief_, {x, y, z})) ++count;
  return count;
}

std::int64_t ObjectModelling::unknown_in_grid() const {
  std::int64_t count = 0;
  for (int z = grid_lo_.z(); z < grid_hi_.z(); ++z)
    for (int y = grid_lo_.y(); y < grid_hi_.y(); ++y)
      for (int x = grid_lo_.x(); x < grid_hi_.x(); ++x) count += belief_.at({x, y, z}).label == Label::unknown;
  return count;
}

std::vector<ObjectiveTerms> ObjectModelling::evaluate(const std::vector<PoseVector>& vectors) {
  std::vector<Pose> poses;
  poses.reserve(vectors.size());
  for (const PoseVector& v : vectors) poses.push_back(pose_from_vector(v));
  EvaluateOptions options;
  options.landmark_min_px = std::uint32_t(parameters_.objective.landmark_min_px);
  options.volumetric = false;  // f_e needs pixel counts only
  const std::vector<ViewCounts> counts = rater_->evaluate(rating_camera_, poses, options);
  std::vector<ObjectiveTerms> terms;
  terms.reserve(vectors.size());
  for (std::size_t i = 0; i < vectors.size(); ++i)
    terms.push_back(objective_terms(vectors[i], counts[i], rating_camera_.pixel_count(), parameters_.grid_centre(),
                                    detected_from_, parameters_.objective));
  evaluations_ += std::int64_t(vectors.size());
  return terms;
}

FeasibilityCheck ObjectModelling::feasibility(const PoseVector& v) const {
  return check_feasibility(robot_, parameters_.feasibility, parameters_.grid, belief_, pose_from_vector(v));
}

void ObjectModelling::observe(const PoseVector& v) {
  const Pose pose = pose_from_vector(v);
  // What the planner expected to see (belief labels, landmarks by id), at the head's resolution.
  last_view_ = rater_->render(robot_.stereo.camera, pose);
  const robots::StereoFrame frame = stereo_.capture(pose);
  const robots::MapUpdate update = robots::integrate_frame(belief_, frame, robot_.stereo.max_depth);
  bool detected = false;
  std::vector<Eigen::Vector3i> candidates;
  for (const Eigen::Vector3i& voxel : update.hit_voxels) {
    const Cell cell = belief_.at(voxel);
    if (cell.label == Label::landmark) detected = true;
    const bool in_grid = (voxel.array() >= grid_lo_.array()).all() && (voxel.array() < grid_hi_.array()).all();
    if (in_grid && cell.label == Label::occupied && has_free_neighbour(belief_, voxel)) candidates.push_back(voxel);
  }
  // Partial Fisher–Yates with the run's generator: the first landmarks_per_view candidates become landmarks.
  const std::size_t wanted = std::min(candidates.size(), std::size_t(std::max(0, parameters_.landmarks_per_view)));
  for (std::size_t k = 0; k < wanted && next_landmark_id_ < std::numeric_limits<std::uint16_t>::max(); ++k) {
    std::uniform_int_distribution<std::size_t> pick(k, candidates.size() - 1);
    std::swap(candidates[k], candidates[pick(rng_)]);
    belief_.set(candidates[k], Cell::landmark(next_landmark_id_++));
    detected = true;
  }
  if (detected) detected_from_.push_back(pose.translation());
  executed_.push_back(v);
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_newuoa() {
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
    std::vector<double> values;
    for (const ObjectiveTerms& t : evaluate(vectors)) values.push_back(t.f_e);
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
    if (!feasibility(as_vector(x)).feasible()) {
      ++choice.skipped;
      continue;
    }
    choice.vector = as_vector(x);
    choice.terms = evaluate({choice.vector}).front();
    choice.evaluations = stats.evaluations + 1;
    return choice;
  }
  return std::nullopt;
}

ObjectModelling::Choice ObjectModelling::scored_baseline_view(const PoseVector& v, int skipped) {
  Choice choice;
  choice.vector = v;
  choice.terms = evaluate({v}).front();
  choice.evaluations = 1;
  choice.skipped = skipped;
  return choice;
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_circle() {
  // Views on a fixed circle round the grid centre, step_deg apart, from the bearing of the first view on.
  const Eigen::Vector3d g = parameters_.grid_centre();
  const Eigen::Vector3d first = parameters_.start_position - g;
  const double bearing = std::atan2(first.y(), first.x());
  const int per_turn = int(std::ceil(2 * std::numbers::pi / parameters_.circle_step - 1e-9));
  Choice choice;
  for (int k = 0; k < per_turn; ++k) {
    const double angle = bearing + double(executed_.size() + std::size_t(choice.skipped)) * parameters_.circle_step;
    const Eigen::Vector3d position(g.x() + parameters_.circle_radius * std::cos(angle),
                                   g.y() + parameters_.circle_radius * std::sin(angle), parameters_.circle_camera_z);
    const PoseVector v = vector_looking_at(position, g);
    if (!feasibility(v).feasible()) {
      ++choice.skipped;
      continue;
    }
    return scored_baseline_view(v, choice.skipped);
  }
  return std::nullopt;
}

std::optional<ObjectModelling::Choice> ObjectModelling::next_random() {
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
    if (v[4] < q.tilt.lo || v[4] > q.tilt.hi || !feasibility(v).feasible()) {
      ++choice.skipped;
      continue;
    }
    return scored_baseline_view(v, choice.skipped);
  }
  return std::nullopt;
}

std::vector<double> ObjectModelling::landscape() {
  const int n = parameters_.landscape_cells;
  const Eigen::AlignedBox3d bounds = belief_.bounds();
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
  const std::vector<ObjectiveTerms> terms = evaluate(vectors);
  evaluations_ = counted;  // the picture is not part of the planning
  std::vector<double> values(std::size_t(n) * n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t cell = 0; cell < values.size(); ++cell)
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      const ObjectiveTerms& t = terms[cell * offsets.size() + k];
      if (t.valid && !(t.f_e >= values[cell])) values[cell] = t.f_e;  // NaN compares false: the first valid wins
    }
  return values;
}

std::string ObjectModelling::encode_landscape_png(const std::vector<double>& values, int scale) const {
  const int n = parameters_.landscape_cells;
  std::vector<double> valid;
  for (double v : values)
    if (std::isfinite(v)) valid.push_back(v);
  std::sort(valid.begin(), valid.end());
  // Brightness from the best value up to the 90th percentile: the distance penalty reaches e^(γ d_min) near the
  // centre and would otherwise squeeze every other cell into one shade.
  const double best = valid.empty() ? 0 : valid.front();
  const double worst = valid.empty() ? 1 : valid[std::size_t(0.9 * double(valid.size() - 1))];
  const auto ramp = [](double t) {  // black → red → yellow → white
    t = std::clamp(t, 0.0, 1.0) * 3;
    const auto c = [](double v) { return std::uint8_t(std::lround(255 * std::clamp(v, 0.0, 1.0))); };
    return Rgb{c(t), c(t - 1), c(t - 2)};
  };
  const Eigen::AlignedBox3d bounds = belief_.bounds();
  const Eigen::AlignedBox3d& box = parameters_.grid;
  const int w = n * scale;
  std::vector<Rgb> pixels(std::size_t(w) * w);
  for (int py = 0; py < w; ++py)
    for (int px = 0; px < w; ++px) {
      const int ix = px / scale, iy = n - 1 - py / scale;  // north up
      const double v = values[std::size_t(iy) * n + ix];
      Rgb colour = std::isfinite(v) ? ramp(worst > best ? (worst - v) / (worst - best) : 1.0) : Rgb{0, 0, 0};
      // Outline of the grid box, one pixel wide.
      const double x = bounds.min().x() + (px + 0.5) * bounds.sizes().x() / w;
      const double y = bounds.min().y() + (w - py - 0.5) * bounds.sizes().y() / w;
      const double pixel = bounds.sizes().x() / w;
      const bool inside = x >= box.min().x() && x <= box.max().x() && y >= box.min().y() && y <= box.max().y();
      const bool edge = inside && (x - box.min().x() < pixel || box.max().x() - x < pixel || y - box.min().y() < pixel ||
                                   box.max().y() - y < pixel);
      if (edge) colour = {40, 90, 255};
      pixels[std::size_t(py) * w + px] = colour;
    }
  return encode_rgb_png(w, w, pixels);
}

std::vector<ModellingView> ObjectModelling::run(
    const std::function<void(const ModellingView&, const ObjectModelling&)>& on_view) {
  std::vector<ModellingView> views;
  if (!executed_.empty()) return views;
  const PoseVector start = vector_looking_at(parameters_.start_position, parameters_.grid_centre());
  Choice choice;
  choice.vector = start;
  choice.terms = evaluate({start}).front();
  choice.evaluations = 1;
  for (;;) {
    const std::int64_t unknown_before = unknown_in_grid();
    observe(choice.vector);
    ModellingView record;
    record.view = int(views.size()) + 1;
    record.vector = choice.vector;
    record.terms = choice.terms;
    record.evaluations = choice.evaluations;
    record.optimisation_s = choice.seconds;
    record.starts = choice.starts;
    record.newuoa_runs = int(choice.minima.size());
    record.widest_batch = choice.widest_batch;
    record.infeasible_skipped = choice.skipped;
    record.minima = choice.minima;
    record.unknown_surface = unknown_surface();
    record.unknown_surface_fraction = double(record.unknown_surface) / double(std::max<std::int64_t>(1, initial_unknown_surface_));
    record.landmarks = int(next_landmark_id_) - 1;
    views.push_back(record);
    if (record.view == 1 && parameters_.landscape_cells > 0) landscape_ = landscape();
    if (on_view) on_view(record, *this);
    if (record.unknown_surface_fraction <= parameters_.stop_fraction) {
      modelled_ = true;
      stop_reason_ = "unknown surface at " + quote_number(std::round(1000 * record.unknown_surface_fraction) / 10) +
                     " % of its start";
      break;
    }
    if (unknown_before - unknown_in_grid() < parameters_.stop_min_change) {
      stop_reason_ = "the last view made fewer than " + std::to_string(parameters_.stop_min_change) + " voxels known";
      break;
    }
    if (record.view >= parameters_.max_views) {
      stop_reason_ = "max views reached";
      break;
    }
    std::optional<Choice> next;
    switch (strategy_) {
      case ViewStrategy::newuoa: next = next_newuoa(); break;
      case ViewStrategy::circle: next = next_circle(); break;
      case ViewStrategy::random: next = next_random(); break;
    }
    if (!next) {
      stop_reason_ = "no feasible view";
      break;
    }
    choice = std::move(*next);
  }
  return views;
}

}  // namespace vantage::planners
