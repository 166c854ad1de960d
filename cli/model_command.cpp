// `vantage model`: next-best-view object modelling (paper 001) on a simulated stereo head, with NEWUOA or one of
// the baselines (fixed rings, random feasible views), driven through one episode.
#include "cli/commands.h"

#include "cli/common.h"
#include "cli/parameter_flags.h"
#include "cli/planner_run.h"
#include "cli/progress.h"
#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/scene.h"
#include "planners/episode.h"
#include "planners/nbv_modelling/simulated_modelling.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>

namespace vantage::cli {

namespace {

namespace nbv = planners::nbv_modelling;

// `declared` binds references into `parameters`, and CLI11 into the rest: the command stays where it was made.
struct ModelCommand {
  ModelCommand() = default;
  ModelCommand(const ModelCommand&) = delete;
  ModelCommand& operator=(const ModelCommand&) = delete;
  std::string scene, robot, out;
  std::string robot_driver;  // empty: the simulated robot
  bool bench = false, progress = false;
  BackendChoice backend;
  nbv::ModellingParameters parameters;
  planners::ParameterSet declared = nbv::declare_parameters(parameters);
  std::unique_ptr<ParameterFlags> flags;
};

template <typename T>
T median(std::vector<T> values) {
  if (values.empty()) return T{};
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

std::string stop_reason(planners::EpisodeEnd end, const nbv::ModellingParameters& p, const nlohmann::json& outcome) {
  switch (end) {
    case planners::EpisodeEnd::done: {
      const nlohmann::json& visible = outcome.at("visible_unknown_surface");
      const std::int64_t left = visible.is_null() ? outcome.at("unknown_surface").get<std::int64_t>() : visible.get<std::int64_t>();
      return std::to_string(left) + " voxels of unknown surface a feasible view could still see, at most " +
             quote_number(100 * p.stop_fraction) + " % of the " +
             std::to_string(outcome.at("initial_unknown_surface").get<std::int64_t>()) + " at the start";
    }
    case planners::EpisodeEnd::no_progress:
      return "the last view made fewer than " + std::to_string(p.stop_min_change) + " voxels known";
    case planners::EpisodeEnd::max_views: return "max views reached";
    case planners::EpisodeEnd::no_reachable_view: return "no feasible view";
    case planners::EpisodeEnd::timeout: return "planning timed out";
  }
  return "?";
}

void run_model(ModelCommand& o) {
  const auto started = std::chrono::steady_clock::now();
  const std::string started_utc = planners::utc_now();
  // Every input is checked before the output folder is made, so bad input leaves nothing behind.
  o.flags->apply();
  const nbv::ModellingParameters& p = o.parameters;
  const robots::RobotDescription robot = robots::load_robot(o.robot);
  const World truth = load_scene(o.scene);
  std::unique_ptr<nbv::SimulatedModelling> simulation;
  try {
    simulation = std::make_unique<nbv::SimulatedModelling>(
        truth, robot, p, [&](const World& world) { return make_backend(o.backend, world); },
        robot_driver_factory(o.robot_driver, robot, p.stereo_stride));
  } catch (const InputError& error) {
    throw o.declared.attribute(error);
  }
  nbv::ObjectModelling* modelling = &simulation->planner();
  robots::BeliefMap* map = &simulation->map();
  Evaluator* rater = &simulation->evaluator();
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error || !std::filesystem::is_directory(o.out)) throw InputError("--out", 0, "out", o.out, "a folder that can be created");
  const std::filesystem::path dir(o.out);

  std::ostringstream csv;
  csv << "view,x,y,z,yaw_deg,tilt_deg,roll_deg,n_up_px,n_up,n_l,f_e,evaluations,optimisation_s,evaluations_per_s,"
         "starts,newuoa_runs,infeasible_skipped,unknown_surface,unknown_surface_pct,landmarks,observable_surface_pct,"
         "true_surface_pct,true_surface_exact_pct,false_surface_voxels\n";
  std::vector<std::pair<std::string, std::string>> files;
  nlohmann::json views = nlohmann::json::array();
  std::vector<double> minimum_seconds;
  std::vector<int> minimum_evaluations;
  double optimisation_s = 0;
  long long optimisation_evaluations = 0;
  const double deg = 180 / std::numbers::pi;
  const std::string strategy = nbv::to_string(p.strategy);
  std::fprintf(stderr, "model: %s, seed %llu, unknown surface %lld voxels at the start\n", strategy.c_str(),
               static_cast<unsigned long long>(p.seed), static_cast<long long>(modelling->initial_unknown_surface()));
  ProgressLine progress("model", "views", std::size_t(p.max_views), o.progress);
  const planners::EpisodeResult result = simulation->run([&](const planners::EpisodeStep& step, const robots::StereoFrame&) {
    const nbv::ModellingView& v = modelling->record();
    // The truth's judgement of this view's belief (simulation only; the planner never sees it).
    const nbv::TrueCoverage& truth_now = simulation->true_coverage().back();
    const double rate = v.optimisation_s > 0 ? v.evaluations / v.optimisation_s : 0;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d,%.4f,%.4f,%.4f,%.2f,%.2f,%.2f,%llu,%.5f,%d,%.6g,%d,%.4f,%.0f,%d,%d,%d,%lld,%.2f,%d,%.2f,%.2f,%.2f,%lld\n", v.view,
                  v.vector[0], v.vector[1], v.vector[2], v.vector[3] * deg, v.vector[4] * deg, v.vector[5] * deg,
                  static_cast<unsigned long long>(v.terms.n_up_px), v.terms.n_up, v.terms.n_l, v.terms.f_e,
                  v.evaluations, v.optimisation_s, rate, v.starts, v.newuoa_runs, v.infeasible_skipped,
                  static_cast<long long>(v.unknown_surface), 100 * v.unknown_surface_fraction, v.landmarks,
                  100 * truth_now.observable_fraction(), 100 * truth_now.fraction(), 100 * truth_now.exact_fraction(), static_cast<long long>(truth_now.false_surface));
    csv << line;
    views.push_back({{"view", v.view}, {"x", v.vector[0]}, {"y", v.vector[1]}, {"z", v.vector[2]},
                     {"yaw_deg", v.vector[3] * deg}, {"tilt_deg", v.vector[4] * deg}, {"roll_deg", v.vector[5] * deg},
                     {"n_up", v.terms.n_up}, {"n_l", v.terms.n_l}, {"f_e", v.terms.f_e}, {"evaluations", v.evaluations},
                     {"plans", step.plans}, {"planning_s", step.planning_s}, {"optimisation_s", v.optimisation_s},
                     {"motion_s", step.motion_s}, {"observe_s", step.observe_s}, {"starts", v.starts},
                     {"newuoa_runs", v.newuoa_runs}, {"unknown_surface", v.unknown_surface},
                     {"unknown_surface_pct", 100 * v.unknown_surface_fraction}, {"landmarks", v.landmarks},
                     {"observable_surface_pct", 100 * truth_now.observable_fraction()},
                     {"true_surface_pct", 100 * truth_now.fraction()},
                     {"true_surface_exact_pct", 100 * truth_now.exact_fraction()},
                     {"false_surface_voxels", truth_now.false_surface}});
    char name[64];
    std::snprintf(name, sizeof name, "view_%03d.png", v.view);
    files.emplace_back((dir / name).string(), encode_label_png(modelling->expected_view(), modelling->expected_view_shading()));
    for (const nbv::NewuoaRun& r : v.minima) {
      minimum_seconds.push_back(r.seconds);
      minimum_evaluations.push_back(r.evaluations);
    }
    if (v.view > 1) {
      optimisation_s += v.optimisation_s;
      optimisation_evaluations += v.evaluations;
    }
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "unknown surface %.1f %% of its start (observable true surface observed %.1f %%), f_e %.4g, %d evaluations in %.2f s",
                  100 * v.unknown_surface_fraction, 100 * truth_now.observable_fraction(), v.terms.f_e, v.evaluations, v.optimisation_s);
    progress.update(std::size_t(v.view), detail);
    if (o.bench && !v.minima.empty()) {
      std::vector<double> s;
      std::vector<int> e;
      for (const auto& r : v.minima) {
        s.push_back(r.seconds);
        e.push_back(r.evaluations);
      }
      progress.clear();
      std::printf("bench view %d: %zu minima from %d starts, median %.4f s and %d evaluations per minimum; %d evaluations "
                  "in %.4f s = %.0f evaluations/s, widest batch %d\n",
                  v.view, v.minima.size(), v.starts, median(s), median(e), v.evaluations, v.optimisation_s, rate,
                  v.widest_batch);
    }
  });
  // The landscape is made by the plan after the first view; a run that ended there makes it now (the belief is
  // still the one after the first view).
  std::vector<double> landscape = modelling->first_landscape();
  if (landscape.empty() && result.steps.size() == 1) landscape = modelling->landscape(*rater, map->world());
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const nbv::ModellingView& last = modelling->record();

  planners::RunRecord record = planner_run_record(
      "model", *modelling, result, o.backend, *rater, o.declared,
      {{"scene", o.scene}, {"robot", o.robot}, {"parameters", o.flags->file()}}, p.seed, started_utc, elapsed);
  record.outcome["success"] = modelling->modelled();
  record.outcome["optimisation_s"] = optimisation_s;
  record.outcome["optimisation_evaluations"] = optimisation_evaluations;
  if (!minimum_seconds.empty()) record.outcome["median_minimum_s"] = median(minimum_seconds);
  record.views = views;

  files.emplace_back((dir / "views.csv").string(), csv.str());
  files.emplace_back((dir / "run.json").string(), run_json_text(record, o.backend, *rater));
  if (!landscape.empty())
    files.emplace_back((dir / "landscape.png").string(), modelling->encode_landscape_png(map->world(), landscape));
  write_files_atomically(files);
  save_octomap(map->world(), (dir / "final_map.bt").string());
  // The unknown surface can grow past its start (a view uncovers surface no earlier view reached), so it is
  // reported as a ratio to the start, not as a share of it.
  std::printf("model: %s after %zu views (%s, seed %llu): %s; unknown surface %lld voxels, %.1f %% of the %lld at "
              "the start; "
              "%lld evaluations in %.2f s of optimisation (%.0f evaluations/s)",
              modelling->modelled() ? "modelled" : "not modelled", result.steps.size(), strategy.c_str(),
              static_cast<unsigned long long>(p.seed), stop_reason(result.end, p, modelling->outcome()).c_str(),
              static_cast<long long>(last.unknown_surface), 100 * last.unknown_surface_fraction,
              static_cast<long long>(modelling->initial_unknown_surface()), optimisation_evaluations, optimisation_s,
              optimisation_s > 0 ? optimisation_evaluations / optimisation_s : 0.0);
  if (!minimum_seconds.empty())
    std::printf(", %zu NEWUOA minima: median %.4f s, %d evaluations", minimum_seconds.size(), median(minimum_seconds),
                median(minimum_evaluations));
  const nlohmann::json& to_95 = result.truth.at("views_to_observable_coverage_95");
  std::printf(", observable true surface observed %.1f %% (95 %% %s; all true surface %.1f %%, %.1f %% at the exact "
              "voxel), total %.1f s\n",
              100 * result.truth.at("observed_observable_surface").get<double>(),
              to_95.is_null() ? "never reached" : ("reached after " + std::to_string(to_95.get<int>()) + " views").c_str(),
              100 * result.truth.at("observed_true_surface").get<double>(),
              100 * result.truth.at("observed_true_surface_exact").get<double>(), elapsed);
}

}  // namespace

void add_model_command(CLI::App& app) {
  auto o = std::make_shared<ModelCommand>();
  CLI::App* cmd = app.add_subcommand("model", "Next-best-view object modelling (paper 001), simulated stereo head");
  cmd->add_option("--scene", o->scene, "Ground-truth scene (.yaml) holding the object")->required();
  cmd->add_option("--robot", o->robot, "Robot description (robots/hrp2.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_flag("--bench", o->bench, "Print per view the NEWUOA minima's median time and evaluations");
  add_progress_flag(*cmd, o->progress);
  cmd->add_option("--robot-driver", o->robot_driver,
                  "Drive a real robot: COMMAND (run by /bin/sh) speaks JSON lines on stdin/stdout (README: Driving a "
                  "real robot); the scene then only judges the outcome");
  add_backend_options(*cmd, o->backend);
  o->flags = std::make_unique<ParameterFlags>(*cmd, o->declared, "modelling/default.yaml");
  cmd->callback([o] { run_model(*o); });
}

}  // namespace vantage::cli
