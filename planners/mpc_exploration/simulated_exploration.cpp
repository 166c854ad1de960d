#include "planners/mpc_exploration/simulated_exploration.h"

#include "engine/error.h"
#include "robots/depth_camera.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace vantage::planners::mpc_exploration {

class SimulatedExploration::Scorer : public OutcomeScorer {
 public:
  explicit Scorer(const SimulatedExploration& run) : run_(run) {}
  nlohmann::json score(const nlohmann::json&, const robots::BeliefMap&) const override {
    const auto& rows = run_.rows();
    const double area = double(run_.true_free_cells()) * run_.p_.cell * run_.p_.cell;
    return {{"true_free_area_m2", area},
            {"coverage", rows.empty() ? 0.0 : rows.back().coverage},
            {"true_coverage", rows.empty() ? 0.0 : rows.back().true_coverage},
            {"max_step_error_m", run_.max_step_error()},
            {"odometry_lost", run_.odometry_lost()}};
  }

 private:
  const SimulatedExploration& run_;
};

namespace {

World unknown_like(const World& truth) {
  return World(truth.origin(), truth.resolution(), truth.dims(), Cell::unknown());
}

}  // namespace

SimulatedExploration::SimulatedExploration(const World& truth, const robots::RobotDescription& robot,
                                           const std::string& robot_file, const ExplorationParameters& parameters,
                                           const EvaluatorFactory& make_backend)
    : p_(parameters) {
  if (robot.stereo.simulation != robots::StereoSimulation::rendered_images)
    throw InputError(robot_file, 0, "stereo.simulation", "truth_depth",
                     "rendered_images: visual odometry tracks features in the stereo images");
  // The seed moves the start within a disc and turns it a little, so that five seeds are five runs.
  std::mt19937_64 rng(p_.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double dx = 0, dy = 0;
  do {
    dx = unit(rng);
    dy = unit(rng);
  } while (dx * dx + dy * dy > 1);
  start_.x = p_.start_x + p_.start_jitter * dx;
  start_.y = p_.start_y + p_.start_jitter * dy;
  start_.waist = robots::wrap_angle(p_.start_heading + p_.start_heading_jitter * unit(rng));
  start_.z = robot.camera_heights.front();
  start_.tilt = robot.tilt_min;
  start_.pan = robot.pan_min;

  const PlanarGrid grid = PlanarGrid::covering(truth, p_.cell);
  true_obstacles_ = obstacle_cells(truth, grid, p_.obstacle_min_z, robot.body_height);
  truly_swept_.assign(grid.size(), 0);
  const robots::NavigationGrid footprint = robots::footprint_map(truth, robot, 0.05);
  const auto start_cell = footprint.cell_of({start_.x, start_.y});
  if (!start_cell || footprint.at(*start_cell) == robots::NavCell::blocked)
    throw InputError("", 0, "start.x", quote_number(start_.x) + ", " + quote_number(start_.y),
                     "a start (with seed " + std::to_string(p_.seed) + "'s jitter) where the body fits in the room");

  // The map is made from the depth camera where the robot has one (paper 003's Kinect), else from the stereo
  // points; the stereo images always feed the odometry.
  const double map_range = robot.depth_sensor ? robot.depth_sensor->max_range : robot.stereo.max_depth;
  // The true free area: the obstacle-free cells connected to the start's.
  {
    std::vector<std::uint8_t> start_cell_only(grid.size(), 0), free_cells(grid.size());
    for (std::size_t c = 0; c < grid.size(); ++c) free_cells[c] = !true_obstacles_[c];
    if (const auto cell = grid.index(start_.x, start_.y)) start_cell_only[*cell] = 1;
    const std::vector<float> reach = distance_to_targets(grid, start_cell_only, free_cells);
    true_free_cells_ = std::size_t(std::count_if(reach.begin(), reach.end(), [](float d) { return std::isfinite(d); }));
  }
  map_ = std::make_unique<robots::BeliefMap>(unknown_like(truth), robots::SensorModel::log_odds, map_range);
  truth_renderer_ = make_backend(truth);
  rater_ = make_backend(map_->world());
  if (robot.depth_sensor)
    stereo_ = std::make_unique<robots::StereoWithDepth>(*truth_renderer_, truth, robot, p_.seed, p_.stereo_stride);
  else
    stereo_ = robots::make_simulated_head(*truth_renderer_, truth, robot, p_.seed, p_.stereo_stride);
  body_ = std::make_unique<robots::SimulatedRobot>(truth, robot, *stereo_, start_, 0.05);
  odometry_ = std::make_unique<robots::VisualOdometryRobot>(*body_);
  explorer_ = std::make_unique<MpcExplorer>(p_, robot, map_->world());
  scorer_ = std::make_unique<Scorer>(*this);
}

SimulatedExploration::~SimulatedExploration() = default;

double SimulatedExploration::max_step_error() const {
  double worst = 0;
  for (const ExplorationRow& row : rows_) worst = std::max(worst, row.step_error);
  return worst;
}

void SimulatedExploration::record_step() {
  ExplorationRow row;
  const robots::RobotState truth = odometry_->body_state();
  row.truth = {truth.head.x, truth.head.y, truth.head.waist};
  const robots::OdometryStep& odometry = odometry_->last_step();
  row.odometry_ok = odometry.ok;
  row.matched_from_previous = odometry.tracked;
  row.tracked_from_previous = odometry.inliers;
  if (previous_true_camera_ && odometry.ok) {
    const Pose true_motion = previous_true_camera_->inverse() * truth.left_camera;
    row.step_error = (odometry.motion.translation() - true_motion.translation()).norm();
  }
  previous_true_camera_ = truth.left_camera;
  const PlanarGrid& grid = explorer_->grid();
  for_each_swept_cell(grid, true_obstacles_, row.truth, p_.sensor_range, p_.sensor_opening,
                      [&](std::size_t cell) { truly_swept_[cell] = 1; });
  std::size_t swept = 0;
  for (std::size_t c = 0; c < grid.size(); ++c) swept += truly_swept_[c] && !true_obstacles_[c];
  row.coverage = double(explorer_->explored_free_cells()) / double(std::max<std::size_t>(1, true_free_cells_));
  row.true_coverage = double(swept) / double(std::max<std::size_t>(1, true_free_cells_));
  rows_.push_back(row);
}

EpisodeResult SimulatedExploration::run(const std::function<void(const ExplorationRow&)>& on_step) {
  EpisodeSettings settings;
  settings.max_views = p_.max_steps;
  Episode episode(*explorer_, *odometry_, *map_, *rater_, settings, scorer_.get());
  // A row is complete once its step has been planned, that is when the next step is observed (or the run ends).
  const auto complete = [&](std::size_t k) {
    rows_[k].planner = explorer_->history()[k];
    if (on_step) on_step(rows_[k]);
  };
  EpisodeResult result = episode.run([&](const EpisodeStep&, const robots::StereoFrame&) {
    record_step();
    if (rows_.size() > 1) complete(rows_.size() - 2);
  });
  if (!rows_.empty()) complete(rows_.size() - 1);
  return result;
}

}  // namespace vantage::planners::mpc_exploration
