// `vantage search`: object search with the visibility map (paper 000), simulated: a simulated robot with a
// simulated stereo head and detector in a ground-truth scene, driven by the planner through one episode.
#include "cli/commands.h"

#include "cli/common.h"
#include "cli/progress.h"
#include "cli/parameter_flags.h"
#include "cli/planner_run.h"
#include "engine/error.h"
#include "engine/image_io.h"
#include "engine/octomap_io.h"
#include "engine/output_file.h"
#include "engine/scene.h"
#include "planners/episode.h"
#include "planners/visibility_map/search_images.h"
#include "planners/visibility_map/search_scenes.h"
#include "planners/visibility_map/simulated_search.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <sstream>

namespace vantage::cli {

namespace {

namespace vm = planners::visibility_map;

// `declared` binds references into `parameters`, and CLI11 into the rest: the command stays where it was made.
struct SearchCommand {
  SearchCommand() = default;
  SearchCommand(const SearchCommand&) = delete;
  SearchCommand& operator=(const SearchCommand&) = delete;
  std::string scene, robot, out;
  std::string robot_driver;  // empty: the simulated robot
  bool bench = false, progress = false;
  BackendChoice backend;
  vm::SearchParameters parameters;
  planners::ParameterSet declared = vm::declare_parameters(parameters);
  std::unique_ptr<ParameterFlags> flags;
};

// Where each view of the episode was taken (x, y).
std::vector<Eigen::Vector2d> view_positions(const planners::EpisodeResult& result) {
  std::vector<Eigen::Vector2d> views;
  for (const planners::EpisodeStep& step : result.steps) views.emplace_back(step.robot.head.x, step.robot.head.y);
  return views;
}

void run_search(SearchCommand& o) {
  const auto started = std::chrono::steady_clock::now();
  const std::string started_utc = planners::utc_now();
  o.flags->apply();
  const vm::SearchParameters& p = o.parameters;
  const robots::RobotDescription robot = robots::load_robot(o.robot);
  // A generated room (--scene generated:SEED) is written beside the results as scene.yaml.
  std::string generated_scene;
  const World truth = [&] {
    try {
      return vm::load_search_scene(o.scene, &generated_scene);
    } catch (const InputError& error) {
      if (error.file().empty()) throw InputError("--scene", 0, "scene", error.value(), error.expected());
      throw;
    }
  }();
  // Everything is set up and checked before the output folder is made, so bad input leaves nothing behind.
  std::unique_ptr<vm::SimulatedSearch> simulation;
  try {
    simulation = std::make_unique<vm::SimulatedSearch>(
        truth, robot, p, [&](const World& world) { return make_backend(o.backend, world); },
        robot_driver_factory(o.robot_driver, robot, p.stereo_stride));
  } catch (const InputError& error) {
    if (error.field() == "target_id" && error.file().empty())
      throw InputError(o.scene, 0, "target", error.value(), "a scene holding the target landmark (target_id)");
    throw o.declared.attribute(error);
  }
  vm::ObjectSearch* search = &simulation->planner();
  robots::BeliefMap* map = &simulation->map();
  const vm::SimulatedDetector& detector = simulation->detector();
  Evaluator* rater = &simulation->evaluator();
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error || !std::filesystem::is_directory(o.out)) throw InputError("--out", 0, "out", o.out, "a folder that can be created");
  const std::filesystem::path dir(o.out);

  std::ostringstream csv;
  csv << "view,x,y,z,pan_deg,tilt_deg,waist_deg,dp,ni,mc,rf,candidates,rated,rated_exactly,planning_s,visibility_map_s,"
         "candidates_s,rating_s,path_s,distance_m,unknown_pct,max_target_prob,detected,target_points,false_detections\n";
  std::vector<std::pair<std::string, std::string>> files;
  nlohmann::json views = nlohmann::json::array();
  const double deg = 180 / std::numbers::pi;
  ProgressLine progress("search", "views", std::size_t(p.max_views), o.progress);
  const planners::EpisodeResult result = simulation->run([&](const planners::EpisodeStep& step, const robots::StereoFrame& frame) {
    const vm::ViewRecord& r = search->record();
    // Simulation bookkeeping the planner never reads: did the detector see the target, and how many false alarms.
    const auto& detections = detector.detections();
    const int false_detections = int(std::count_if(detections.begin(), detections.end(), [](const vm::Detection& d) { return d.false_alarm; }));
    const bool detected = std::any_of(detections.begin(), detections.end(), [](const vm::Detection& d) { return !d.false_alarm; });
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d,%.3f,%.3f,%.3f,%.1f,%.1f,%.1f,%.6g,%.6g,%.6g,%.6g,%zu,%zu,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.2f,%.4f,%d,%d,%d\n",
                  r.view, r.configuration.x, r.configuration.y, r.configuration.z, r.configuration.pan * deg,
                  r.configuration.tilt * deg, r.configuration.waist * deg, r.dp, r.ni, r.mc, r.rf, r.candidates,
                  r.rated, r.rated_exactly, r.times.total(), r.times.visibility_map_s, r.times.candidates_s, r.times.rating_s,
                  r.times.path_s, r.distance, 100 * r.unknown_fraction, r.target_mass, int(detected), detector.target_points(),
                  false_detections);
    csv << line;
    views.push_back({{"view", r.view}, {"x", r.configuration.x}, {"y", r.configuration.y}, {"z", r.configuration.z},
                     {"pan_deg", r.configuration.pan * deg}, {"tilt_deg", r.configuration.tilt * deg},
                     {"waist_deg", r.configuration.waist * deg}, {"dp", r.dp}, {"ni", r.ni}, {"mc", r.mc}, {"rf", r.rf},
                     {"candidates", r.candidates}, {"rated", r.rated}, {"rated_exactly", r.rated_exactly},
                     {"plans", step.plans}, {"evaluations", step.evaluations}, {"planning_s", r.times.total()},
                     {"visibility_map_s", r.times.visibility_map_s}, {"candidates_s", r.times.candidates_s},
                     {"rating_s", r.times.rating_s}, {"path_s", r.times.path_s}, {"motion_s", step.motion_s},
                     {"observe_s", step.observe_s}, {"distance_m", r.distance}, {"unknown_pct", 100 * r.unknown_fraction},
                     {"target_mass", r.target_mass}, {"detected", detected}, {"target_points", detector.target_points()},
                     {"false_detections", false_detections}});
    char name[64];
    std::snprintf(name, sizeof name, "view_%03d.png", r.view);
    files.emplace_back((dir / name).string(), encode_label_png(frame.left, LabelShading{robot.stereo.camera, frame.left_pose}));
    if (o.bench && r.view > 1) progress.clear();
    if (o.bench && r.view > 1)
      std::printf("bench view %d: %zu candidates (%zu rated, %zu of them exactly): visibility map %.3f s, candidates %.3f s, rating %.3f s, "
                  "path %.3f s, total %.3f s\n",
                  r.view, r.candidates, r.rated, r.rated_exactly, r.times.visibility_map_s, r.times.candidates_s, r.times.rating_s,
                  r.times.path_s, r.times.total());
    char detail[64];
    std::snprintf(detail, sizeof detail, "target prob %.3f", r.target_mass);
    progress.update(std::size_t(r.view), detail);
  });
  progress.finish();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const vm::ViewRecord& last = search->record();
  const bool at_truth = result.truth.at("found_at_truth").get<bool>();

  planners::RunRecord record = planner_run_record(
      "search", *search, result, o.backend, *rater, o.declared,
      {{"scene", o.scene}, {"robot", o.robot}, {"parameters", o.flags->file()}}, p.seed, started_utc, elapsed);
  record.outcome["success"] = at_truth;
  record.outcome["distance_m"] = last.distance;
  record.outcome["unknown_pct"] = 100 * last.unknown_fraction;
  record.views = views;

  files.emplace_back((dir / "views.csv").string(), csv.str());
  if (!generated_scene.empty()) files.emplace_back((dir / "scene.yaml").string(), generated_scene);
  files.emplace_back((dir / "run.json").string(), run_json_text(record, o.backend, *rater));
  files.emplace_back((dir / "top_down.png").string(),
                     vm::encode_top_down_png(map->world(), search->probability(), result.trajectory, view_positions(result),
                                             simulation->scorer().targets()));
  files.emplace_back((dir / "visibility_slice.png").string(), vm::encode_visibility_slice_png(search->visibility_map(), 0));
  write_files_atomically(files);
  save_octomap(map->world(), (dir / "final_map.bt").string());
  if (search->found())
    std::printf("search: found after %zu views, distance %.2f m, time %.1f s, max target prob %.3f at (%.3f, %.3f, %.3f)%s\n",
                result.steps.size(), last.distance, elapsed, last.target_mass, last.estimate->x(), last.estimate->y(),
                last.estimate->z(), at_truth ? ", within one voxel of the truth" : ", NOT at the truth");
  else if (last.estimate)
    std::printf("search: not found after %zu views (%s), distance %.2f m, time %.1f s; most probable place (%.3f, "
                "%.3f, %.3f), target prob %.3f within one voxel of it\n",
                result.steps.size(), planners::to_string(result.end).c_str(), last.distance, elapsed, last.estimate->x(),
                last.estimate->y(), last.estimate->z(), last.target_mass);
  else
    std::printf("search: not found after %zu views (%s), distance %.2f m, time %.1f s; no place more probable than "
                "the rest\n", result.steps.size(), planners::to_string(result.end).c_str(), last.distance, elapsed);
}

}  // namespace

void add_search_command(CLI::App& app) {
  auto o = std::make_shared<SearchCommand>();
  CLI::App* cmd = app.add_subcommand("search", "Object search with the visibility map (paper 000), simulated stereo head");
  cmd->add_option("--scene", o->scene, "Ground-truth scene (.yaml) holding the target (a landmark, id target_id), or generated:SEED: a "
                  "room made from the seed (written to the output folder as scene.yaml; it keeps the default start "
                  "clear, not one moved by --start-x/--start-y)")->required();
  cmd->add_option("--robot", o->robot, "Robot description (robots/hrp2.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_flag("--bench", o->bench, "Print the planning time split of every view");
  add_progress_flag(*cmd, o->progress);
  cmd->add_option("--robot-driver", o->robot_driver,
                  "Drive a real robot: COMMAND (run by /bin/sh) speaks JSON lines on stdin/stdout (README: Driving a "
                  "real robot); the scene then only judges the outcome");
  add_backend_options(*cmd, o->backend);
  o->flags = std::make_unique<ParameterFlags>(*cmd, o->declared);
  cmd->callback([o] { run_search(*o); });
}

}  // namespace vantage::cli
