#include "planners/visibility_map/object_search.h"

#include "engine/error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

namespace vantage::planners {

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

DetectorModel with_ranges(DetectorModel model, const robots::RobotDescription& robot) {
  model.min_range = robot.recognition_min_range;
  model.max_range = robot.recognition_max_range;
  return model;
}

// The 2-D navigation map of a world for the robot's body: the slice from above the floor layer to the body's
// height, inflated by its radius. The planner's map (of the belief) and the walk's safety stop (of the truth)
// must use the same one.
NavigationGrid footprint_map(const World& world, const robots::RobotDescription& robot, const SearchParameters& p) {
  return project_world(world, p.xy_step, world.origin().z() + 2 * world.resolution(),
                       std::min(robot.body_height, world.bounds().max().z()), robot.body_radius);
}

}  // namespace

World initial_belief(const World& truth, const robots::RobotDescription& robot, const SearchParameters& p) {
  World belief(truth.origin(), truth.resolution(), truth.dims(), Cell::unknown());
  // The robot stands in free space: the square around it, above the floor layer, up to above its head.
  const double r = p.start_free_radius;
  const auto lo = belief.voxel_at({p.start_x - r, p.start_y - r, truth.origin().z() + truth.resolution() * 1.5});
  const auto hi = belief.voxel_at({p.start_x + r, p.start_y + r,
                                   std::min(truth.bounds().max().z() - 1e-6, robot.camera_heights[0] + 0.1)});
  if (!lo || !hi)
    throw InputError("--start", 0, "start", quote_number(p.start_x) + "," + quote_number(p.start_y),
                     "a start whose free square lies inside the scene bounds");
  belief.fill(*lo, *hi + Eigen::Vector3i::Ones(), Cell::free());
  return belief;
}

ObjectSearch::ObjectSearch(const World& truth, const robots::RobotDescription& robot, const SearchParameters& parameters)
    : truth_(truth),
      robot_(robot),
      parameters_(parameters),
      belief_(initial_belief(truth, robot, parameters)),
      evidence_(belief_),
      stereo_(truth, robot, parameters.seed, parameters.stereo_stride),
      detector_rng_(parameters.seed * 7919 + 17),
      probability_(belief_, PresencePrior{truth.origin().z() + truth.resolution(), parameters.prior_layer_height,
                                          parameters.prior_layer_weight}),
      visibility_(belief_,
                  make_visibility_grid(belief_, parameters.xy_step, robot.camera_heights, parameters.orientation_step,
                                       robot.tilt_min, robot.tilt_max),
                  robots::rating_camera(robot, parameters.rating_width, parameters.rating_height),
                  robot.recognition_min_range, robot.recognition_max_range),
      rating_camera_(robots::rating_camera(robot, parameters.rating_width, parameters.rating_height)),
      truth_navigation_(footprint_map(truth, robot, parameters)) {
  parameters_.detector = with_ranges(parameters_.detector, robot);
  configuration_ = {parameters.start_x, parameters.start_y, robot.camera_heights[0], 0.0, parameters.start_tilt,
                    parameters.start_yaw};
  if (const std::string violation = robots::limit_violation(robot, configuration_); !violation.empty())
    throw InputError("--start", 0, "start", violation, "a start configuration within the joint limits");
  // initial_belief has checked that the start's free square lies inside the scene.
  if (truth.at(*truth.voxel_at({parameters.start_x, parameters.start_y, robot.camera_heights[0]})).is_solid())
    throw InputError("--start", 0, "start", quote_number(parameters.start_x) + "," + quote_number(parameters.start_y),
                     "a start in free space");
  for (int z = 0; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x) {
        const Cell c = truth.at({x, y, z});
        if (c.label == Label::landmark && c.landmark_id == parameters.target_id) target_voxels_.push_back({x, y, z});
      }
  if (target_voxels_.empty())
    throw InputError("--scene", 0, "target", std::to_string(parameters.target_id), "a scene holding the target landmark");
  probability_.write_weights(belief_);
  for (const std::vector<LutEntry>& entries : visibility_.lut()) {
    lut_detection_weight_.emplace_back();
    for (const LutEntry& e : entries)
      lut_detection_weight_.back().push_back(float(recognition_likelihood(e.range, parameters_.detector)));
  }
  rater_ = make_evaluator("embree", belief_);
  trajectory_.push_back({configuration_.x, configuration_.y});
}

bool ObjectSearch::found_truth() const {
  if (!found_) return false;
  const Eigen::Vector3i best = probability_.most_probable();
  for (const Eigen::Vector3i& v : target_voxels_)
    if ((v - best).cwiseAbs().maxCoeff() <= 1) return true;
  return false;
}

ViewRecord ObjectSearch::observe() {
  robots::StereoFrame frame = stereo_.capture(configuration_);
  const robots::MapUpdate seen = robots::integrate_frame(belief_, frame, robot_.stereo.max_depth, &evidence_);
  int target_points = 0;
  const std::vector<Detection> detections =
      simulate_detections(frame, parameters_.target_id, parameters_.detector, detector_rng_, &target_points);
  probability_.update(belief_, seen, frame.left_pose.translation(), detections, parameters_.detector);
  probability_.write_weights(belief_);
  last_view_ = std::move(frame.left);

  ViewRecord record;
  record.view = ++views_;
  record.configuration = configuration_;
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
  record.distance = distance_;
  record.unknown_fraction = double(unknown_voxels(belief_)) / double(belief_.voxel_count());
  const Eigen::Vector3i best = probability_.most_probable();
  record.target_mass = probability_.mass_near(best, 1);
  record.estimate = belief_.centre(best);
  record.target_points = target_points;
  record.false_detections = int(std::count_if(detections.begin(), detections.end(), [](const Detection& d) { return d.false_alarm; }));
  record.detected = std::any_of(detections.begin(), detections.end(), [](const Detection& d) { return !d.false_alarm; });
  found_ = record.target_mass >= parameters_.found_threshold;
  record.found = found_;
  return record;
}

void ObjectSearch::add_probable_candidates(CandidateSet& set, const std::vector<std::uint8_t>& position_ok) const {
  // A departure from the paper, which caps its candidates by visibility votes alone: the votes count surface
  // points, not where the target may be, so the capped set held no configuration looking at the half of the
  // room that carried half of p (we saw the robot spend 15 views rating only views of the open western half).
  // Here p itself votes: `probable_voxels` draws from p (systematic sampling, so the draws spread over p's
  // support when it is flat and pile onto its peak once a detection has made one) each vote, through the
  // visibility look-up table (the voxel's visibility sphere), for every reachable configuration that sees it,
  // with its probability times p(c | v) (eq. 1 at the range); occlusions are left to the rating. The best
  // configuration of each x, y cell and pan, best first, spread apart (below), join the candidate set, which
  // the rating then judges like any other.
  if (parameters_.probable_voxels == 0 || parameters_.probable_candidates == 0) return;
  // The offset of the systematic sample moves on each view (golden-ratio steps), so successive plans draw
  // different voxels of a flat p instead of the same lattice.
  const double offset = std::fmod(0.5 + 0.6180339887498949 * double(views_), 1.0);
  const auto top = probability_.systematic_sample(parameters_.probable_voxels, offset);
  if (top.empty()) return;
  const VisibilityGrid& g = visibility_.grid();
  const std::size_t per_xyz = std::size_t(g.n_pan) * g.tilts.size();
  // p(c | v) at the look-up table's range (to the centre of the voxel's x, y cell, so within half a cell
  // diagonal of the voxel's own), computed once per entry (lut_detection_weight_), not once per draw and entry
  // (~3·10^6 per plan). A dense score array for the same reason: a hash map per entry was most of this time.
  std::vector<double> score(g.size(), 0.0);
  std::vector<std::size_t> scored;
  for (const auto& [voxel, p] : top) {
    const Eigen::Vector3d centre = belief_.centre(voxel);
    const int cx = int(std::floor((centre.x() - g.origin.x()) / g.xy_step));
    const int cy = int(std::floor((centre.y() - g.origin.y()) / g.xy_step));
    const std::vector<LutEntry>& entries = visibility_.lut()[std::size_t(voxel.z())];
    const std::vector<float>& weights = lut_detection_weight_[std::size_t(voxel.z())];
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const LutEntry& e = entries[k];
      const int ix = cx + e.dx, iy = cy + e.dy;
      if (ix < 0 || iy < 0 || ix >= g.nx || iy >= g.ny) continue;
      const std::size_t cell = g.index(ix, iy, e.iz, e.ipan, e.itilt);
      if (!position_ok[cell / per_xyz]) continue;
      if (score[cell] == 0.0) scored.push_back(cell);
      score[cell] += p * weights[k];
    }
  }
  // Best configuration per x, y cell and pan: one cell may look several ways (a corner of the obstacle, seen
  // past on the left and on the right), and one best view per cell missed the way that mattered. `scored` is
  // ascending within each draw only, so ties are broken by the lower cell explicitly.
  std::unordered_map<std::size_t, std::pair<std::size_t, double>> best_of_xy_pan;
  for (const std::size_t cell : scored) {
    const double value = score[cell];
    const auto c = g.coords(cell);
    const std::size_t xy_pan = (cell / (per_xyz * g.heights.size())) * std::size_t(g.n_pan) + std::size_t(c[3]);
    auto [it, inserted] = best_of_xy_pan.try_emplace(xy_pan, cell, value);
    if (!inserted && (value > it->second.second || (value == it->second.second && cell < it->second.first)))
      it->second = {cell, value};
  }
  std::vector<std::pair<std::size_t, double>> ranked;
  for (const auto& [xy_pan, best] : best_of_xy_pan) ranked.push_back(best);
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    return a.second > b.second || (a.second == b.second && a.first < b.first);
  });
  std::unordered_set<std::size_t> present;
  for (const Candidate& c : set.candidates) present.insert(c.cell);
  std::vector<std::array<int, 5>> chosen;
  for (const auto& [cell, value] : ranked) {
    if (chosen.size() >= parameters_.probable_candidates) break;
    const auto c = g.coords(cell);
    // Spread: no two chosen within one cell in x, y that also look within one pan bin of each other.
    const bool near = std::any_of(chosen.begin(), chosen.end(), [&](const std::array<int, 5>& o) {
      const int pan_gap = std::abs(o[3] - c[3]);
      return std::max(std::abs(o[0] - c[0]), std::abs(o[1] - c[1])) < 2 && std::min(pan_gap, g.n_pan - pan_gap) < 2;
    });
    if (near) continue;
    chosen.push_back(c);
    if (!present.insert(cell).second) continue;
    set.candidates.push_back({cell, g.position(c[0], c[1], c[2]), g.pan(c[3]), g.tilts[std::size_t(c[4])],
                              visibility_.votes()[cell]});
  }
}

std::optional<Plan> ObjectSearch::plan() {
  const bool fallback = fallback_here_;
  Plan plan;
  auto start = std::chrono::steady_clock::now();
  visibility_.update(belief_);
  plan.times.visibility_map_s = seconds_since(start);

  // The navigation grid comes first (it is counted as path-planning time): the candidates are restricted to
  // the configurations the robot can take now.
  start = std::chrono::steady_clock::now();
  NavigationGrid nav = footprint_map(belief_, robot_, parameters_);
  // Cells where the walk's safety stop fired are blocked: the robot felt what its map does not hold yet.
  for (const Eigen::Vector2i& c : bumped_cells_) nav.cells[std::size_t(c.y()) * nav.nx + c.x()] = NavCell::blocked;
  const auto here = nav.cell_of({configuration_.x, configuration_.y});
  if (!here) throw std::logic_error("ObjectSearch: the robot stands outside the navigation grid");
  // The paper's NF runs on the projected occupancy grid without saying what unknown cells are. With
  // walk_unknown (the default) NF and A* pass through unknown cells, optimistically, and execute() walks the
  // path with a safety stop at the first cell the real room blocks; without it they keep to known free cells,
  // and a cell NF cannot reach is a configuration the robot cannot take this step. Walking only through known
  // space kept the robot in the half of the room it started in: a cell counts as known once half of its body
  // slice is, and the flanks of the large obstacle needed many views of their own before that (the target
  // behind it was found in 2 of 10 seeds within 15 views).
  const std::vector<double> nf = navigation_function(nav, *here, parameters_.walk_unknown);
  const double nav_s = seconds_since(start);

  start = std::chrono::steady_clock::now();
  // Reachability mask before the local maxima (a choice of ours; the paper extracts maxima over the whole
  // map). A configuration is kept when its x, y cell is reachable through known free cells and its camera
  // (the head centre) lies in a known free voxel. Without the mask most local maxima sat in unknown space: the
  // engine cannot rate a camera inside an unknown voxel (PoseStatus::inside_unknown), A* cannot walk to an
  // unknown cell, and those maxima suppressed their reachable neighbours, so only ~10-30% of ~190 candidates
  // were usable. Masked, the maxima lie on the frontier of known space and the cap keeps the best reachable
  // ones. The mask only zeroes votes of a copy; the visibility map itself stays the paper's.
  std::vector<std::int32_t> reachable_votes = visibility_.votes();
  const VisibilityGrid& g = visibility_.grid();
  const std::size_t per_xyz = std::size_t(g.n_pan) * g.tilts.size();
  std::vector<std::uint8_t> position_ok(std::size_t(g.nx) * g.ny * g.heights.size(), 0);  // by index / per_xyz
  for (int ix = 0; ix < g.nx; ++ix)
    for (int iy = 0; iy < g.ny; ++iy)
      for (int iz = 0; iz < int(g.heights.size()); ++iz) {
        const Eigen::Vector3d position = g.position(ix, iy, iz);
        const auto cell = nav.cell_of(position.head<2>());
        const auto voxel = belief_.voxel_at(position);
        const bool ok = cell && std::isfinite(nf[std::size_t(cell->y()) * nav.nx + cell->x()]) && voxel &&
                        (parameters_.walk_unknown ? !belief_.at(*voxel).is_solid() : belief_.at(*voxel).is_free());
        const std::size_t first = g.index(ix, iy, iz, 0, 0);
        position_ok[first / per_xyz] = ok;
        if (ok) continue;
        std::fill(reachable_votes.begin() + std::ptrdiff_t(first), reachable_votes.begin() + std::ptrdiff_t(first + per_xyz), 0);
      }
  CandidateSet set = extract_candidates(g, reachable_votes, parameters_.rotation_window,
                                        parameters_.translation_window, parameters_.max_candidates);
  add_probable_candidates(set, position_ok);
  plan.candidates = set.candidates.size();
  plan.local_maxima = set.local_maxima;
  plan.clusters = set.clusters;
  plan.times.candidates_s = seconds_since(start);

  start = std::chrono::steady_clock::now();
  struct Rated {
    const Candidate* candidate;
    Eigen::Vector2i cell;
    double mc;
    double dp = 0, ni = 0, rf = 0;
  };
  std::vector<Rated> rated;
  std::vector<Pose> poses;
  std::vector<Candidate> own;
  if (fallback) {
    const int cx = int(std::floor((configuration_.x - g.origin.x()) / g.xy_step));
    const int cy = int(std::floor((configuration_.y - g.origin.y()) / g.xy_step));
    for (int iz = 0; iz < int(g.heights.size()); ++iz)
      for (int ip = 0; ip < g.n_pan; ++ip)
        for (int it = 0; it < int(g.tilts.size()); ++it) {
          const std::size_t cell = g.index(cx, cy, iz, ip, it);
          own.push_back({cell, {configuration_.x, configuration_.y, g.heights[std::size_t(iz)]}, g.pan(ip),
                         g.tilts[std::size_t(it)], visibility_.votes()[cell]});
        }
  }
  for (const Candidate& c : fallback ? own : set.candidates) {
    const auto cell = nav.cell_of(c.position.head<2>());
    if (!cell || !std::isfinite(nf[std::size_t(cell->y()) * nav.nx + cell->x()])) continue;
    double mc;
    if (*cell == *here) {
      const double pan = robots::wrap_angle(c.pan - configuration_.waist);
      if (pan >= robot_.pan_min && pan <= robot_.pan_max)
        mc = std::sqrt(parameters_.alpha_pan * std::pow(pan - configuration_.pan, 2) +
                       parameters_.alpha_tilt * std::pow(c.tilt - configuration_.tilt, 2));
      else
        mc = parameters_.alpha_waist * std::abs(robots::wrap_angle(c.pan - configuration_.waist - configuration_.pan));
    } else {
      mc = parameters_.alpha_nf * nf[std::size_t(cell->y()) * nav.nx + cell->x()];
    }
    rated.push_back({&c, *cell, mc});
    const robots::HeadConfiguration q{c.position.x(), c.position.y(), c.position.z(), 0.0, c.tilt, c.pan};
    poses.push_back(robots::left_camera_pose(robot_, q));
  }
  const double path_prep_s = nav_s + seconds_since(start);

  start = std::chrono::steady_clock::now();
  const std::int64_t unknown = unknown_voxels(belief_);
  // A camera in an unknown voxel cannot be rated (PoseStatus::inside_unknown), yet with walk_unknown the robot
  // may plan to stand where its head is in unknown space: once there, that voxel holds its head and so is free.
  // The rating assumes exactly that: those camera voxels are free while the batch is rated, then unknown again.
  std::vector<Eigen::Vector3i> assumed_free;
  for (const Pose& pose : poses)
    if (const auto v = belief_.voxel_at(pose.translation()); v && belief_.at(*v).label == Label::unknown) {
      belief_.set(*v, Cell::free());
      assumed_free.push_back(*v);
    }
  const auto rf_of = [&](const ViewCounts& counts, Rated& r) {
    r.dp = probability_.total_weight() > 0 ? counts.weighted_sum / probability_.total_weight() : 0.0;
    r.ni = unknown > 0 ? double(counts.unknown_voxels) / double(unknown) : 0.0;
    r.rf = parameters_.lambda_dp * r.dp + parameters_.lambda_ni * r.ni - parameters_.lambda_mc * r.mc;
  };
  const EvaluateOptions exact{.volumetric = true, .range_weighting = RangeWeighting::gaussian, .pixel_counts = false};
  // Branch and bound (ours; the paper rates every candidate): DP and NI without occlusion are upper bounds of
  // the true ones, and cost only the enumeration of the voxels in view, not a visibility test per voxel (which
  // was ~60 % of the rating). So the whole batch is bounded first, then candidates are rated exactly in the
  // order of their bound until no unrated bound reaches the best exact RF: the chosen view is the one rating
  // every candidate would choose (rate_every_candidate does that, and the tests compare the two), usually after
  // a handful of exact ratings instead of ~1000.
  // The bound holds for λ_DP, λ_NI >= 0 (the CLI's range); a library caller with a negative one rates all.
  const bool rate_all = parameters_.rate_every_candidate || parameters_.lambda_dp < 0 || parameters_.lambda_ni < 0;
  EvaluateOptions bound_options = exact;
  bound_options.occlusion = rate_all;
  const std::vector<ViewCounts> bounds = rater_->evaluate(rating_camera_, poses, bound_options);
  std::vector<Rated> usable;    // rateable candidates, in candidate order (ties go to the earlier one)
  std::vector<double> bound;    // their RF bound
  std::vector<std::size_t> pose_of;
  for (std::size_t k = 0; k < rated.size(); ++k) {
    if (bounds[k].status != PoseStatus::ok) continue;
    Rated r = rated[k];
    rf_of(bounds[k], r);
    usable.push_back(r);
    bound.push_back(r.rf);
    pose_of.push_back(k);
  }
  std::vector<std::size_t> by_bound(usable.size());
  std::iota(by_bound.begin(), by_bound.end(), std::size_t(0));
  std::stable_sort(by_bound.begin(), by_bound.end(), [&](std::size_t a, std::size_t b) { return bound[a] > bound[b]; });
  std::vector<std::uint8_t> is_exact(usable.size(), rate_all ? 1 : 0);
  std::size_t next_unrated = rate_all ? usable.size() : 0;  // into by_bound
  std::vector<std::uint8_t> skipped(usable.size(), 0);  // the current view, or no path
  double rating_s = seconds_since(start), selection_s = 0;
  const std::size_t chunk = 8;  // exact ratings per engine call: enough to keep every thread busy

  // The best exactly rated candidate not skipped (ties to the earlier candidate, as a stable sort by RF gives).
  const auto best_exact = [&]() -> std::optional<std::size_t> {
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i < usable.size(); ++i)
      if (is_exact[i] && !skipped[i] && (!best || usable[i].rf > usable[*best].rf)) best = i;
    return best;
  };

  std::optional<Plan> chosen;
  for (;;) {
    start = std::chrono::steady_clock::now();
    std::optional<std::size_t> best = best_exact();
    // Rate on while an unrated candidate's bound reaches the best exact RF (>=, so that ties are rated too).
    while (next_unrated < by_bound.size() && (!best || bound[by_bound[next_unrated]] >= usable[*best].rf)) {
      std::vector<std::size_t> batch;
      std::vector<Pose> batch_poses;
      while (next_unrated < by_bound.size() && batch.size() < chunk) {
        batch.push_back(by_bound[next_unrated++]);
        batch_poses.push_back(poses[pose_of[batch.back()]]);
      }
      const std::vector<ViewCounts> counts = rater_->evaluate(rating_camera_, batch_poses, exact);
      for (std::size_t j = 0; j < batch.size(); ++j) {
        rf_of(counts[j], usable[batch[j]]);
        is_exact[batch[j]] = 1;
      }
      best = best_exact();
    }
    rating_s += seconds_since(start);
    if (!best) break;
    start = std::chrono::steady_clock::now();
    const Rated& r = usable[*best];
    // The current view again teaches nothing new but costs nothing: never pick it.
    const bool current = r.cell == *here &&
                         std::abs(robots::wrap_angle(r.candidate->pan - configuration_.waist - configuration_.pan)) < 1e-6 &&
                         std::abs(r.candidate->tilt - configuration_.tilt) < 1e-6 &&
                         std::abs(r.candidate->position.z() - configuration_.z) < 1e-6;
    const auto path = current ? std::nullopt : a_star(nav, *here, r.cell, parameters_.walk_unknown);
    selection_s += seconds_since(start);
    if (!path) {
      skipped[*best] = 1;
      continue;
    }
    plan.path = *path;
    plan.dp = r.dp;
    plan.ni = r.ni;
    plan.mc = r.mc;
    plan.rf = r.rf;
    robots::HeadConfiguration q{r.candidate->position.x(), r.candidate->position.y(), r.candidate->position.z(), 0.0,
                                r.candidate->tilt, r.candidate->pan};
    if (r.cell == *here) {
      const double pan = robots::wrap_angle(r.candidate->pan - configuration_.waist);
      if (pan >= robot_.pan_min && pan <= robot_.pan_max) {
        q.waist = configuration_.waist;
        q.pan = pan;
      }
    }
    plan.configuration = q;
    chosen = plan;
    break;
  }
  for (const Eigen::Vector3i& v : assumed_free) belief_.set(v, Cell::unknown());
  if (chosen) {
    chosen->rated = usable.size();
    chosen->rated_exactly = std::size_t(std::count(is_exact.begin(), is_exact.end(), 1));
    chosen->times.rating_s = rating_s;
  }
  const double path_s = path_prep_s + selection_s;
  if (!chosen && !fallback) {
    // Nothing the visibility map proposes can be reached through known space yet: look around from here (the
    // current cell's configurations), which always can.
    fallback_here_ = true;
    auto turned = ObjectSearch::plan();
    fallback_here_ = false;
    if (turned) turned->times.path_s += path_s;
    return turned;
  }
  if (chosen) chosen->times.path_s = path_s;
  return chosen;
}

bool ObjectSearch::execute(const Plan& plan) {
  configuration_ = plan.configuration;
  // The walk: a path through unknown cells may meet an obstacle the map does not hold yet. The simulated robot
  // stops in the last cell before the first one the real room blocks (its footprint would collide there), as a
  // robot walking with a safety stop would, with the planned head; the walked length counts.
  double walked = plan.path.length;
  const auto& cells = plan.path.cells;
  for (std::size_t k = 1; k < cells.size(); ++k) {
    if (truth_navigation_.at(cells[k]) != NavCell::blocked) continue;
    walked = 0;
    for (std::size_t j = 1; j < k; ++j) walked += (cells[j] - cells[j - 1]).cast<double>().norm() * truth_navigation_.step;
    const Eigen::Vector2d stop = truth_navigation_.centre(cells[k - 1]);
    bumped_cells_.push_back(cells[k]);
    configuration_.x = stop.x();
    configuration_.y = stop.y();
    distance_ += walked;
    trajectory_.push_back({configuration_.x, configuration_.y});
    last_plan_ = plan;
    return false;
  }
  distance_ += walked;
  trajectory_.push_back({configuration_.x, configuration_.y});
  last_plan_ = plan;
  return true;
}

std::vector<ViewRecord> ObjectSearch::run(const std::function<void(const ViewRecord&, const ObjectSearch&)>& on_view) {
  std::vector<ViewRecord> records;
  records.push_back(observe());
  if (on_view) on_view(records.back(), *this);
  while (!(found_ && parameters_.stop_when_found) && int(records.size()) < parameters_.max_views) {
    // A walk the safety stop cut short plans again from where it stopped (the blocked cell now known) before
    // looking: the planned view was rated from elsewhere, and from the stop it mostly looked at nothing new (we
    // saw three views in a row wasted beside the target, each facing away from it). At most
    // max_replans_per_view extra plans; their planning time counts towards the view's.
    PlanningTimes spent;
    std::optional<Plan> next;
    for (int attempt = 0; attempt <= parameters_.max_replans_per_view; ++attempt) {
      next = plan();
      if (!next) break;
      next->times.visibility_map_s += spent.visibility_map_s;
      next->times.candidates_s += spent.candidates_s;
      next->times.rating_s += spent.rating_s;
      next->times.path_s += spent.path_s;
      spent = next->times;
      if (execute(*next)) break;
    }
    if (!next) break;
    records.push_back(observe());
    if (on_view) on_view(records.back(), *this);
  }
  return records;
}

}  // namespace vantage::planners
