// `vantage model`: next-best-view object modelling (paper 001) on a simulated stereo head, with NEWUOA or one of
// the baselines (a fixed circle, random feasible views).
#include "cli/commands.h"

#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/scene.h"
#include "planners/nbv_modelling/object_modelling.h"
#include "robots/robot_description.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

namespace vantage::cli {

namespace {

struct ModelOptions {
  std::string scene, robot, out, backend = "embree", strategy = "newuoa";
  std::string parameters = std::string(VANTAGE_ASSETS_DIR) + "/modelling/default.yaml";
  std::uint64_t seed = 1;
  int max_views = 0;
  CLI::Option* max_views_option = nullptr;  // given or not: without it the parameter file's stop.max_views holds
  bool bench = false;
};

template <typename T>
T median(std::vector<T> values) {
  if (values.empty()) return T{};
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

void run_model(const ModelOptions& o) {
  // Every input is checked before the output folder is made, so bad input leaves nothing behind.
  const planners::ViewStrategy strategy = planners::view_strategy_from_name(o.strategy);
  const auto names = backend_names();
  if (std::find(names.begin(), names.end(), o.backend) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : " | ") + n;
    throw InputError("--backend", 0, "backend", o.backend, list);
  }
  const bool max_views_given = o.max_views_option->count() > 0;
  if (max_views_given && o.max_views < 1)
    throw InputError("--max-views", 0, "max-views", std::to_string(o.max_views), "at least 1");
  planners::ModellingParameters p = planners::load_modelling_parameters(o.parameters);
  if (max_views_given) p.max_views = o.max_views;
  const robots::RobotDescription robot = robots::load_robot(o.robot);
  const World truth = load_scene(o.scene);
  const auto started = std::chrono::steady_clock::now();
  planners::ObjectModelling modelling(truth, robot, p, strategy, o.seed, o.backend);
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error || !std::filesystem::is_directory(o.out)) throw InputError("--out", 0, "out", o.out, "a folder that can be created");
  const std::filesystem::path dir(o.out);

  std::ostringstream csv;
  csv << "view,x,y,z,yaw_deg,tilt_deg,roll_deg,n_up_px,n_up,n_l,f_e,evaluations,optimisation_s,evaluations_per_s,"
         "starts,newuoa_runs,infeasible_skipped,unknown_surface,unknown_surface_pct,landmarks\n";
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<double> minimum_seconds;
  std::vector<int> minimum_evaluations;
  double optimisation_s = 0;
  long long optimisation_evaluations = 0;
  const double deg = 180 / std::numbers::pi;
  std::fprintf(stderr, "model: %s, seed %llu, unknown surface %lld voxels at the start\n", o.strategy.c_str(),
               static_cast<unsigned long long>(o.seed), static_cast<long long>(modelling.initial_unknown_surface()));
  const auto views = modelling.run([&](const planners::ModellingView& v, const planners::ObjectModelling& m) {
    const double rate = v.optimisation_s > 0 ? v.evaluations / v.optimisation_s : 0;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d,%.4f,%.4f,%.4f,%.2f,%.2f,%.2f,%llu,%.5f,%d,%.6g,%d,%.4f,%.0f,%d,%d,%d,%lld,%.2f,%d\n", v.view,
                  v.vector[0], v.vector[1], v.vector[2], v.vector[3] * deg, v.vector[4] * deg, v.vector[5] * deg,
                  static_cast<unsigned long long>(v.terms.n_up_px), v.terms.n_up, v.terms.n_l, v.terms.f_e,
                  v.evaluations, v.optimisation_s, rate, v.starts, v.newuoa_runs, v.infeasible_skipped,
                  static_cast<long long>(v.unknown_surface), 100 * v.unknown_surface_fraction, v.landmarks);
    csv << line;
    char name[64];
    std::snprintf(name, sizeof name, "view_%03d.png", v.view);
    files.emplace_back((dir / name).string(), encode_label_png(m.last_view()));
    for (const planners::NewuoaRun& r : v.minima) {
      minimum_seconds.push_back(r.seconds);
      minimum_evaluations.push_back(r.evaluations);
    }
    if (v.view > 1) {
      optimisation_s += v.optimisation_s;
      optimisation_evaluations += v.evaluations;
    }
    std::fprintf(stderr, "model: view %d at (%.2f, %.2f, %.2f) f_e %.4g, N_up %.3f, N_l %d, %d evaluations in %.3f s, "
                 "unknown surface %.1f %%\n", v.view, v.vector[0], v.vector[1], v.vector[2], v.terms.f_e, v.terms.n_up,
                 v.terms.n_l, v.evaluations, v.optimisation_s, 100 * v.unknown_surface_fraction);
    if (o.bench && !v.minima.empty()) {
      std::vector<double> s;
      std::vector<int> e;
      for (const auto& r : v.minima) {
        s.push_back(r.seconds);
        e.push_back(r.evaluations);
      }
      std::printf("bench view %d: %zu minima from %d starts, median %.4f s and %d evaluations per minimum; %d evaluations "
                  "in %.4f s = %.0f evaluations/s, widest batch %d\n",
                  v.view, v.minima.size(), v.starts, median(s), median(e), v.evaluations, v.optimisation_s, rate,
                  v.widest_batch);
    }
  });
  files.emplace_back((dir / "views.csv").string(), csv.str());
  if (!modelling.first_landscape().empty())
    files.emplace_back((dir / "landscape.png").string(), modelling.encode_landscape_png(modelling.first_landscape()));
  write_files_atomically(files);
  save_octomap(modelling.belief(), (dir / "final_map.bt").string());
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto& last = views.back();
  std::printf("model: %s after %zu views (%s, seed %llu): %s; unknown surface %lld of %lld voxels (%.1f %%), "
              "%lld evaluations in %.2f s of optimisation (%.0f evaluations/s)",
              modelling.modelled() ? "modelled" : "not modelled", views.size(), o.strategy.c_str(),
              static_cast<unsigned long long>(o.seed), modelling.stop_reason().c_str(),
              static_cast<long long>(last.unknown_surface), static_cast<long long>(modelling.initial_unknown_surface()),
              100 * last.unknown_surface_fraction, optimisation_evaluations, optimisation_s,
              optimisation_s > 0 ? optimisation_evaluations / optimisation_s : 0.0);
  if (!minimum_seconds.empty())
    std::printf(", %zu NEWUOA minima: median %.4f s, %d evaluations", minimum_seconds.size(), median(minimum_seconds),
                median(minimum_evaluations));
  std::printf(", total %.1f s\n", elapsed);
}

}  // namespace

void add_model_command(CLI::App& app) {
  auto o = std::make_shared<ModelOptions>();
  CLI::App* cmd = app.add_subcommand("model", "Next-best-view object modelling (paper 001), simulated stereo head");
  cmd->add_option("--scene", o->scene, "Ground-truth scene (.yaml) holding the object")->required();
  cmd->add_option("--robot", o->robot, "Robot description (robots/hrp2.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--backend", o->backend, "Engine backend rating the candidate poses")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the stereo noise, the landmarks and the random baseline")->capture_default_str();
  cmd->add_option("--strategy", o->strategy, "newuoa | circle | random")->capture_default_str();
  o->max_views_option = cmd->add_option("--max-views", o->max_views, "Views at most (default: the parameter file's stop.max_views)");
  cmd->add_option("--parameters", o->parameters, "Modelling parameters (.yaml)")->capture_default_str();
  cmd->add_flag("--bench", o->bench, "Print per view the NEWUOA minima's median time and evaluations");
  cmd->callback([o] { run_model(*o); });
}

}  // namespace vantage::cli
