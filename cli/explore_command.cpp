// `vantage explore`: paper 003's localisation-aware MPC exploration of a room by a rover whose only localisation
// is stereo visual odometry on rendered textured images; the truth only scores. Writes steps.csv, run.json,
// trajectory.png (the robot's map, the estimated and the true trajectories) and prediction.png (predicted vs
// tracked points).
#include "cli/commands.h"

#include "cli/common.h"
#include "cli/parameter_flags.h"
#include "cli/planner_run.h"
#include "cli/progress.h"
#include "engine/figure.h"
#include "engine/error.h"
#include "engine/output_file.h"
#include "engine/scene.h"
#include "planners/mpc_exploration/simulated_exploration.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <iomanip>
#include <sstream>

namespace vantage::cli {

namespace {

namespace mpc = planners::mpc_exploration;

struct ExploreCommand {
  ExploreCommand() = default;
  ExploreCommand(const ExploreCommand&) = delete;
  ExploreCommand& operator=(const ExploreCommand&) = delete;
  std::string scene, robot, out;
  bool progress = false;
  BackendChoice backend;
  mpc::ExplorationParameters parameters;
  planners::ParameterSet declared = mpc::declare_parameters(parameters);
  std::unique_ptr<ParameterFlags> flags;
};

void put_text(cv::Mat& image, const std::string& text, cv::Point at, double scale = 0.45,
              cv::Scalar colour = cv::Scalar(0, 0, 0)) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

// Top-down (engine/figure.h: axes in metres, a scale bar, a legend of every mark): the true room (grey obstacles),
// the cells the robot explored, what its map holds as obstacles, the true trajectory and the estimated one.
cv::Mat trajectory_picture(mpc::SimulatedExploration& run, const std::string& title) {
  namespace colour = figure::colour;
  using Mark = figure::LegendItem::Mark;
  const mpc::PlanarGrid& grid = run.grid();
  figure::MapFigure map("MPC exploration: the robot's map and its two trajectories", grid.origin, grid.cell, grid.nx,
                        grid.ny, std::max(2, int(std::lround(60 * grid.cell))));
  map.set_subtitle(title);
  const cv::Scalar explored_colour(245, 215, 170), true_obstacle(170, 170, 170), believed_obstacle(40, 40, 40);
  const auto& explored = run.planner().explored();
  const auto& believed = run.planner().obstacles();
  for (std::size_t c = 0; c < grid.size(); ++c) {
    const Eigen::Vector2d cell = (grid.centre(c) - grid.origin) / grid.cell;
    cv::Scalar fill = colour::white;
    if (explored[c]) fill = explored_colour;
    if (run.true_obstacles()[c]) fill = true_obstacle;
    if (believed[c]) fill = believed_obstacle;
    map.fill_cell(int(std::floor(cell.x())), int(std::floor(cell.y())), fill);
  }
  std::vector<cv::Point> truth, estimate;
  for (const mpc::ExplorationRow& row : run.rows()) {
    truth.push_back(map.pixel({row.truth.x, row.truth.y}));
    estimate.push_back(map.pixel({row.planner.pose.x, row.planner.pose.y}));
  }
  if (truth.size() > 1) {
    cv::polylines(map.plot(), truth, false, colour::vermillion, 2, cv::LINE_AA);
    cv::polylines(map.plot(), estimate, false, colour::blue, 2, cv::LINE_AA);
  }
  if (!truth.empty()) {
    cv::circle(map.plot(), truth.front(), 6, colour::yellow, cv::FILLED, cv::LINE_AA);
    cv::circle(map.plot(), truth.front(), 6, colour::black, 1, cv::LINE_AA);
    cv::circle(map.plot(), truth.back(), 4, colour::black, cv::FILLED, cv::LINE_AA);
  }
  map.add_legend({Mark::line, colour::vermillion, "true trajectory"});
  map.add_legend({Mark::line, colour::blue, "visual odometry (what the robot believes)"});
  map.add_legend({Mark::dot, colour::yellow, "start"});
  map.add_legend({Mark::dot, colour::black, "end (true)"});
  map.add_legend({Mark::swatch, explored_colour, "explored by the robot (its own map)"});
  map.add_legend({Mark::swatch, believed_obstacle, "obstacle in the robot's map"});
  map.add_legend({Mark::swatch, true_obstacle, "true obstacle (not in the robot's map)"});
  return map.compose();
}

// Points predicted at the next step (the chosen control's N(X_{n+1})) against those the odometry really followed
// into it, with N_max (tracked now), per step.
cv::Mat prediction_picture(const std::vector<mpc::ExplorationRow>& rows, const std::string& title) {
  const int w = 900, h = 374, left = 60, right = 20, top = 44, bottom = 60;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  int top_value = 10;
  for (const auto& row : rows) top_value = std::max({top_value, row.planner.tracked_points, row.planner.costs.predicted_next});
  const double sx = double(w - left - right) / std::max<std::size_t>(1, rows.size());
  const double sy = double(h - top - bottom) / top_value;
  const auto at = [&](double step, double value) {
    return cv::Point(left + int(std::lround(step * sx)), h - bottom - int(std::lround(value * sy)));
  };
  cv::rectangle(image, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 4; ++k) {
    const int value = top_value * k / 4;
    put_text(image, std::to_string(value), {5, at(0, value).y + 4}, 0.4);
  }
  put_text(image, "step", {w / 2, h - 20}, 0.45);
  put_text(image, "0", {left - 4, h - bottom + 15}, 0.4);
  put_text(image, std::to_string(rows.size()), {w - right - 30, h - bottom + 15}, 0.4);
  std::vector<cv::Point> tracked_now, predicted, followed;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    tracked_now.push_back(at(double(k), rows[k].planner.tracked_points));
    if (k + 1 < rows.size()) {
      predicted.push_back(at(double(k), rows[k].planner.costs.predicted_next));
      followed.push_back(at(double(k), rows[k + 1].tracked_from_previous));
    }
  }
  namespace colour = figure::colour;
  using Mark = figure::LegendItem::Mark;
  if (tracked_now.size() > 1) cv::polylines(image, tracked_now, false, colour::grey, 2, cv::LINE_AA);
  if (predicted.size() > 1) {
    cv::polylines(image, predicted, false, colour::blue, 1, cv::LINE_AA);
    cv::polylines(image, followed, false, colour::vermillion, 1, cv::LINE_AA);
  }
  put_text(image, title, {left, 20});
  put_text(image, "points", {5, top - 14}, 0.4);
  cv::Mat legend = figure::legend_strip({{Mark::line, colour::grey, "tracked now (N_max)"},
                                         {Mark::line, colour::blue, "predicted to stay in the next image"},
                                         {Mark::line, colour::vermillion, "followed into it (PnP inliers)"}},
                                        image.cols),
          out;
  cv::vconcat(image(cv::Rect(0, 0, image.cols, h - 18)), legend, out);
  return out;
}

void run_explore(ExploreCommand& o) {
  const auto started = std::chrono::steady_clock::now();
  const std::string started_utc = planners::utc_now();
  o.flags->apply();
  const mpc::ExplorationParameters& p = o.parameters;
  const robots::RobotDescription robot = robots::load_robot(o.robot);
  const World truth = load_scene(o.scene);
  std::unique_ptr<mpc::SimulatedExploration> run;
  try {
    run = std::make_unique<mpc::SimulatedExploration>(truth, robot, o.robot, p,
                                                      [&](const World& world) { return make_backend(o.backend, world); });
  } catch (const InputError& error) {
    throw o.declared.attribute(error);
  }
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error || !std::filesystem::is_directory(o.out)) throw InputError("--out", 0, "out", o.out, "a folder that can be created");
  const std::filesystem::path dir(o.out);
  const double deg = 180 / std::numbers::pi;
  std::fprintf(stderr, "explore: w_loc %g, H_loc %d, predict %s, seed %llu, start (%.2f, %.2f) heading %.1f deg\n",
               p.w_loc, p.h_loc, mpc::to_string(p.predict).c_str(), static_cast<unsigned long long>(p.seed),
               run->start().x, run->start().y, run->start().waist * deg);
  ProgressLine progress("explore", "steps", std::size_t(p.max_steps), o.progress);
  const planners::EpisodeResult result = run->run([&](const mpc::ExplorationRow& row) {
    char detail[160];
    std::snprintf(detail, sizeof detail, "coverage %.1f %% (truly swept %.1f %%), %d points tracked, step error %.3f m",
                  100 * row.coverage, 100 * row.true_coverage, row.planner.tracked_points, row.step_error);
    progress.update(std::size_t(row.planner.step), detail);
  });
  progress.finish();
  const auto& rows = run->rows();
  std::ostringstream csv;
  csv << "step,true_x,true_y,true_heading_deg,vo_x,vo_y,vo_heading_deg,v,omega_deg_s,j_loc,j_expl,j_obs,j,"
         "tracked_now,predicted_h_loc,predicted_next,matched_next,tracked_next,odometry_ok,step_error_m,coverage,"
         "true_coverage,planning_ms\n";
  std::vector<double> planning_ms;
  // Per row: the state at the step, what was planned there and what the next step made of it (matched_next,
  // tracked_next); odometry_ok and step_error_m are about the motion into the step. The last step is not
  // planned: its planning fields are empty.
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const mpc::ExplorationRow& r = rows[k];
    const mpc::ExplorationStep& s = r.planner;
    const bool planned = k + 1 < rows.size();
    char head[256], plan[256], tail[160];
    std::snprintf(head, sizeof head, "%d,%.4f,%.4f,%.2f,%.4f,%.4f,%.2f,", s.step, r.truth.x, r.truth.y,
                  r.truth.heading * deg, s.pose.x, s.pose.y, s.pose.heading * deg);
    if (planned)
      std::snprintf(plan, sizeof plan, "%.3f,%.2f,%.5f,%.5f,%.5f,%.5f,%d,%d,%d,%d,%d,", s.control.v, s.control.omega * deg,
                    s.costs.j_loc, s.costs.j_expl, s.costs.j_obs, s.costs.j, s.tracked_points, s.costs.predicted,
                    s.costs.predicted_next, rows[k + 1].matched_from_previous, rows[k + 1].tracked_from_previous);
    else
      std::snprintf(plan, sizeof plan, ",,,,,,%d,,,,,", s.tracked_points);
    std::snprintf(tail, sizeof tail, "%d,%.5f,%.4f,%.4f,", r.odometry_ok ? 1 : 0, r.step_error, r.coverage,
                  r.true_coverage);
    csv << head << plan << tail;
    if (planned) {
      csv << std::fixed << std::setprecision(3) << s.planning_ms << std::defaultfloat;
      planning_ms.push_back(s.planning_ms);
    }
    csv << "\n";
  }
  std::sort(planning_ms.begin(), planning_ms.end());
  const double median_planning_ms = planning_ms.empty() ? 0.0 : planning_ms[planning_ms.size() / 2];
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  planners::RunRecord record = planner_run_record(
      "explore", run->planner(), result, o.backend, run->evaluator(), o.declared,
      {{"scene", o.scene}, {"robot", o.robot}, {"parameters", o.flags->file()}}, p.seed, started_utc, elapsed);
  record.outcome["median_planning_ms"] = median_planning_ms;
  record.outcome["library_sequences"] = run->planner().library().size();
  char title[256];
  std::snprintf(title, sizeof title, "w_loc %g, H_loc %d, predict %s, seed %llu: coverage %.1f %%, max step error %.3f m%s",
                p.w_loc, p.h_loc, mpc::to_string(p.predict).c_str(), static_cast<unsigned long long>(p.seed),
                rows.empty() ? 0.0 : 100 * rows.back().coverage, run->max_step_error(),
                run->odometry_lost() ? ", odometry lost" : "");
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back((dir / "steps.csv").string(), csv.str());
  files.emplace_back((dir / "run.json").string(), run_json_text(record, o.backend, run->evaluator()));
  files.emplace_back((dir / "trajectory.png").string(), figure::encode_png(trajectory_picture(*run, title)));
  files.emplace_back((dir / "prediction.png").string(), figure::encode_png(prediction_picture(rows, title)));
  write_files_atomically(files);
  std::printf("explore: %zu steps (%s), coverage %.1f %% (truly swept %.1f %%), max step error %.3f m, %s, median "
              "planning %.2f ms, total %.1f s\n",
              rows.size(), planners::to_string(result.end).c_str(), rows.empty() ? 0.0 : 100 * rows.back().coverage,
              rows.empty() ? 0.0 : 100 * rows.back().true_coverage, run->max_step_error(),
              run->odometry_lost() ? "odometry lost" : "odometry kept", median_planning_ms, elapsed);
}

}  // namespace

void add_explore_command(CLI::App& app) {
  auto o = std::make_shared<ExploreCommand>();
  CLI::App* cmd = app.add_subcommand(
      "explore", "Localisation-aware MPC exploration (paper 003): a rover with stereo visual odometry explores a room");
  cmd->add_option("--scene", o->scene, "Ground-truth scene (.yaml), e.g. assets/scenes/vo_room.yaml")->required();
  cmd->add_option("--robot", o->robot, "Robot description (robots/rover.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  add_progress_flag(*cmd, o->progress);
  add_backend_options(*cmd, o->backend);
  o->flags = std::make_unique<ParameterFlags>(*cmd, o->declared, "exploration/default.yaml");
  cmd->callback([o] { run_explore(*o); });
}

}  // namespace vantage::cli
