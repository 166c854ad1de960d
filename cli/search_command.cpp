// `vantage search`: object search with the visibility map (paper 000) on a simulated stereo head.
#include "cli/commands.h"

#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/scene.h"
#include "planners/visibility_map/object_search.h"
#include "planners/visibility_map/search_images.h"
#include "robots/robot_description.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

namespace vantage::cli {

namespace {

struct SearchOptions {
  std::string scene, robot, out, start = "0.8,2.0,0";
  double lambda_dp = 1000, lambda_ni = 1000, lambda_mc = 1.0;
  int max_views = 15;
  std::uint64_t seed = 1;
  double xy_step = 0.1;
  std::size_t max_candidates = 1000;
  int translation_window = 3, rotation_window = 3;
  double prior_layer_height = 0.3, prior_layer_weight = 100;
  std::size_t probable_draws = planners::SearchParameters{}.probable_voxels;
  std::size_t probable_candidates = planners::SearchParameters{}.probable_candidates;
  double false_rate = planners::DetectorModel{}.false_rate;
  bool bench = false, keep_going = false, rate_all = false, detector_misses = false;
};

void parse_start(const std::string& text, planners::SearchParameters& p) {
  double x, y, yaw_deg;
  char c1, c2;
  std::istringstream in(text);
  if (!(in >> x >> c1 >> y >> c2 >> yaw_deg) || c1 != ',' || c2 != ',' || !(in >> std::ws).eof() ||
      !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw_deg))
    throw InputError("--start", 0, "start", text, "x,y,yaw_deg");
  p.start_x = x;
  p.start_y = y;
  p.start_yaw = yaw_deg * std::numbers::pi / 180;
}

void run_search(const SearchOptions& o) {
  const auto positive = [](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v)) throw InputError(name, 0, std::string(name).substr(2), quote_number(v), "a finite number >= 0");
  };
  positive(o.lambda_dp, "--lambda-dp");
  positive(o.lambda_ni, "--lambda-ni");
  positive(o.lambda_mc, "--lambda-mc");
  if (o.max_views < 1) throw InputError("--max-views", 0, "max-views", std::to_string(o.max_views), "at least 1");
  if (!(o.xy_step > 0)) throw InputError("--xy-step", 0, "xy-step", quote_number(o.xy_step), "a positive step (m)");
  if (!(o.prior_layer_height >= 0) || !std::isfinite(o.prior_layer_height))
    throw InputError("--prior-layer-height", 0, "prior-layer-height", quote_number(o.prior_layer_height), "a height >= 0 (m)");
  if (!(o.prior_layer_weight > 0) || !std::isfinite(o.prior_layer_weight))
    throw InputError("--prior-layer-weight", 0, "prior-layer-weight", quote_number(o.prior_layer_weight), "a finite weight > 0");
  if (!(o.false_rate >= 0 && o.false_rate <= 1))
    throw InputError("--false-rate", 0, "false-rate", quote_number(o.false_rate), "a probability in [0, 1]");
  for (const auto& [value, name] : {std::pair{o.translation_window, "translation-window"},
                                    std::pair{o.rotation_window, "rotation-window"}})
    if (value < 1 || value % 2 == 0)
      throw InputError(std::string("--") + name, 0, name, std::to_string(value), "an odd window size >= 1");
  if (o.max_candidates < 1) throw InputError("--max-candidates", 0, "max-candidates", "0", "at least 1");
  planners::SearchParameters p;
  p.lambda_dp = o.lambda_dp;
  p.lambda_ni = o.lambda_ni;
  p.lambda_mc = o.lambda_mc;
  p.max_views = o.max_views;
  p.stop_when_found = !o.keep_going;
  p.seed = o.seed;
  p.xy_step = o.xy_step;
  p.max_candidates = o.max_candidates;
  p.translation_window = o.translation_window;
  p.rotation_window = o.rotation_window;
  p.prior_layer_height = o.prior_layer_height;
  p.prior_layer_weight = o.prior_layer_weight;
  p.probable_voxels = o.probable_draws;
  p.probable_candidates = o.probable_candidates;
  p.rate_every_candidate = o.rate_all;
  p.detector.simulate_misses = o.detector_misses;
  p.detector.false_rate = o.false_rate;
  parse_start(o.start, p);
  const robots::RobotDescription robot = robots::load_robot(o.robot);
  const World truth = load_scene(o.scene);
  const auto started = std::chrono::steady_clock::now();
  planners::ObjectSearch search(truth, robot, p);  // checks the start and the target before any output
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error || !std::filesystem::is_directory(o.out)) throw InputError("--out", 0, "out", o.out, "a folder that can be created");

  std::ostringstream csv;
  csv << "view,x,y,z,pan_deg,tilt_deg,waist_deg,dp,ni,mc,rf,candidates,rated,rated_exactly,planning_s,visibility_map_s,"
         "candidates_s,rating_s,path_s,distance_m,unknown_pct,max_target_prob,detected,target_points,false_detections\n";
  std::vector<std::pair<std::string, std::string>> files;
  const double deg = 180 / std::numbers::pi;
  const auto records = search.run([&](const planners::ViewRecord& r, const planners::ObjectSearch& s) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d,%.3f,%.3f,%.3f,%.1f,%.1f,%.1f,%.6g,%.6g,%.6g,%.6g,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.2f,%.4f,%d,%d,%d\n",
                  r.view, r.configuration.x, r.configuration.y, r.configuration.z, r.configuration.pan * deg,
                  r.configuration.tilt * deg, r.configuration.waist * deg, r.dp, r.ni, r.mc, r.rf, r.candidates,
                  r.rated, r.rated_exactly, r.times.total(), r.times.visibility_map_s, r.times.candidates_s, r.times.rating_s,
                  r.times.path_s, r.distance, 100 * r.unknown_fraction, r.target_mass, int(r.detected), r.target_points, r.false_detections);
    csv << line;
    char name[64];
    std::snprintf(name, sizeof name, "view_%03d.png", r.view);
    files.emplace_back((std::filesystem::path(o.out) / name).string(), encode_label_png(s.last_view()));
    if (o.bench && r.view > 1)
      std::printf("bench view %d: %zu candidates (%zu rated, %zu of them exactly): visibility map %.3f s, candidates %.3f s, rating %.3f s, "
                  "path %.3f s, total %.3f s\n",
                  r.view, r.candidates, r.rated, r.rated_exactly, r.times.visibility_map_s, r.times.candidates_s, r.times.rating_s,
                  r.times.path_s, r.times.total());
  });
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const std::filesystem::path dir(o.out);
  files.emplace_back((dir / "views.csv").string(), csv.str());
  files.emplace_back((dir / "top_down.png").string(), planners::encode_top_down_png(search));
  files.emplace_back((dir / "visibility_slice.png").string(), planners::encode_visibility_slice_png(search.visibility_map(), 0));
  write_files_atomically(files);
  save_octomap(search.belief(), (dir / "final_map.bt").string());
  const planners::ViewRecord& last = records.back();
  std::printf("search: %s after %zu views, distance %.2f m, time %.1f s, max target prob %.3f at (%.3f, %.3f, %.3f)%s\n",
              search.found() ? "found" : "not found", records.size(), search.distance(), elapsed, last.target_mass,
              last.estimate.x(), last.estimate.y(), last.estimate.z(),
              search.found() ? (search.found_truth() ? ", within one voxel of the truth" : ", NOT at the truth") : "");
}

}  // namespace

void add_search_command(CLI::App& app) {
  auto o = std::make_shared<SearchOptions>();
  CLI::App* cmd = app.add_subcommand("search", "Object search with the visibility map (paper 000), simulated stereo head");
  cmd->add_option("--scene", o->scene, "Ground-truth scene (.yaml) holding the target (landmark id 1)")->required();
  cmd->add_option("--robot", o->robot, "Robot description (robots/hrp2.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--lambda-dp", o->lambda_dp, "Weight of the detection probability DP")->capture_default_str();
  cmd->add_option("--lambda-ni", o->lambda_ni, "Weight of the new information NI")->capture_default_str();
  cmd->add_option("--lambda-mc", o->lambda_mc, "Weight of the movement cost MC")->capture_default_str();
  cmd->add_option("--max-views", o->max_views, "Views before giving up")->capture_default_str();
  cmd->add_flag("--keep-going", o->keep_going, "Go on exploring after the target is found, up to --max-views");
  cmd->add_option("--seed", o->seed, "Seed of the stereo noise and the detector")->capture_default_str();
  cmd->add_option("--start", o->start, "Start x,y,yaw_deg")->capture_default_str();
  cmd->add_option("--xy-step", o->xy_step, "Visibility map x, y step (m)")->capture_default_str();
  cmd->add_option("--max-candidates", o->max_candidates, "Candidate cap by votes")->capture_default_str();
  // Window sizes of the local-maxima extraction (odd, in cells/bins); 1 keeps every non-zero configuration,
  // which with --max-candidates gives a candidate set of exactly that size for timing.
  cmd->add_option("--prior-layer-height", o->prior_layer_height,
                  "Presence prior: height of the layer above the floor where the target more likely rests (m)")
      ->capture_default_str();
  cmd->add_option("--prior-layer-weight", o->prior_layer_weight,
                  "Presence prior: weight of that layer's voxels against any other non-free voxel (1 = uniform)")
      ->capture_default_str();
  cmd->add_option("--probable-draws", o->probable_draws,
                  "Draws from the target probability that vote for candidates aimed at it (0: none)")
      ->capture_default_str();
  cmd->add_option("--probable-candidates", o->probable_candidates,
                  "Candidates aimed at the target probability added to the visibility-map ones (0: none)")
      ->capture_default_str();
  cmd->add_option("--translation-window", o->translation_window, "Local-maxima window in x, y, z cells (odd)")->capture_default_str();
  cmd->add_option("--rotation-window", o->rotation_window, "Local-maxima window in pan, tilt bins (odd)")->capture_default_str();
  cmd->add_flag("--bench", o->bench, "Print the planning time split of every view");
  cmd->add_option("--false-rate", o->false_rate, "False detections per view of the simulated detector")
      ->capture_default_str();
  cmd->add_flag("--detector-misses", o->detector_misses,
                "The simulated detector also misses a target it sees, with probability 1 - P_d*eq1(range)");
  cmd->add_flag("--rate-all", o->rate_all,
                "Rate every candidate with occlusion instead of bounding first (same choice, slower; for comparison)");
  cmd->callback([o] { run_search(*o); });
}

}  // namespace vantage::cli
