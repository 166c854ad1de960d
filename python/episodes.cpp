// The planners' episodes from Python: vantage.run_episode("search" | "model" | "explore", scene, robot, ...) runs
// one simulated episode as `vantage search|model|explore` does and returns its results as a dict (the planner's
// own outcome, the simulation's verdict against the ground truth, one entry per view, the base's trajectory).
#include "python/episodes.h"

#include "engine/error.h"
#include "engine/evaluator.h"
#include "engine/scene.h"
#include "planners/episode.h"
#include "planners/mpc_exploration/exploration_parameters.h"
#include "planners/mpc_exploration/simulated_exploration.h"
#include "planners/nbv_modelling/modelling_parameters.h"
#include "planners/nbv_modelling/simulated_modelling.h"
#include "planners/parameters.h"
#include "planners/visibility_map/search_parameters.h"
#include "planners/visibility_map/search_scenes.h"
#include "planners/visibility_map/simulated_search.h"
#include "robots/robot_description.h"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <string>

namespace vantage::python {

namespace py = pybind11;

namespace {

// nlohmann::json → the same value as Python objects (through the json module: exact for every JSON value).
py::object to_python(const nlohmann::json& value) { return py::module_::import("json").attr("loads")(value.dump()); }

// A parameter value as a user writes it in a parameter file: true/false, a number, a list of them, a name.
std::string as_yaml_text(const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))
    return py::str(py::module_::import("builtins").attr("repr")(value)).cast<std::string>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value) || py::isinstance<py::array>(value)) {
    std::string text = "[";
    for (const py::handle item : value) text += (text.size() > 1 ? ", " : "") + as_yaml_text(item);
    return text + "]";
  }
  throw InputError("parameters", 0, "parameters", py::str(value).cast<std::string>(),
                   "numbers, booleans, names or lists of them");
}

// Sets `declared`'s parameters from a dict {name: value}; each error names the parameter.
void apply(planners::ParameterSet& declared, const py::dict& parameters) {
  for (const auto& [key, value] : parameters) {
    const std::string name = py::str(key).cast<std::string>();
    if (!declared.find(name)) {
      std::string names;
      for (const auto& parameter : declared.parameters()) names += (names.empty() ? "" : ", ") + parameter.name;
      throw InputError("parameters", 0, name, as_yaml_text(value), "one of the planner's parameters: " + names);
    }
    declared.set_text(name, as_yaml_text(value), "parameters[\"" + name + "\"]");
  }
  declared.check();
}

py::dict step_dict(const planners::EpisodeStep& step) {
  const robots::HeadConfiguration& head = step.robot.head;
  py::dict entry;
  entry["view"] = step.view;
  entry["x"] = head.x, entry["y"] = head.y, entry["z"] = head.z;
  entry["pan"] = head.pan, entry["tilt"] = head.tilt, entry["waist"] = head.waist;
  entry["walked_m"] = step.robot.walked;
  entry["localised"] = step.robot.localised;
  entry["plans"] = step.plans;
  entry["evaluations"] = step.evaluations;
  entry["planning_s"] = step.planning_s, entry["motion_s"] = step.motion_s, entry["observe_s"] = step.observe_s;
  return entry;
}

// The dict every episode returns.
py::dict result_dict(const std::string& task, const planners::ViewPlanner& planner,
                     const planners::EpisodeResult& result, const planners::ParameterSet& declared,
                     const std::string& backend, double wall_s) {
  py::dict out;
  out["task"] = task;
  out["planner"] = planner.name();
  out["backend"] = backend;
  out["end"] = planners::to_string(result.end);
  out["outcome"] = to_python(planner.outcome());
  out["truth"] = to_python(result.truth);
  out["parameters"] = to_python(declared.to_json());
  py::list steps;
  for (const auto& step : result.steps) steps.append(step_dict(step));
  out["steps"] = steps;
  py::array_t<double> trajectory({py::ssize_t(result.trajectory.size()), py::ssize_t(2)});
  auto t = trajectory.mutable_unchecked<2>();
  for (std::size_t k = 0; k < result.trajectory.size(); ++k) t(k, 0) = result.trajectory[k].x(), t(k, 1) = result.trajectory[k].y();
  out["trajectory"] = trajectory;
  out["wall_s"] = wall_s;
  return out;
}

// The whole episode with the GIL released: other Python threads run meanwhile.
template <typename Simulation>
planners::EpisodeResult run_without_gil(Simulation& simulation) {
  py::gil_scoped_release release;
  return simulation.run();
}

py::dict run_episode(const std::string& task, const std::string& scene, const std::string& robot_file,
                     const py::dict& parameters, const std::string& backend, int threads) {
  const auto started = std::chrono::steady_clock::now();
  const robots::RobotDescription robot = robots::load_robot(robot_file);
  const World truth = planners::visibility_map::load_search_scene(scene);  // a file, or generated:SEED
  BackendOptions options;
  options.threads = threads;
  const planners::EvaluatorFactory factory = [&](const World& world) { return make_evaluator(backend, world, options); };
  const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };

  if (task == "search") {
    planners::visibility_map::SearchParameters p;
    planners::ParameterSet declared = planners::visibility_map::declare_parameters(p);
    apply(declared, parameters);
    planners::visibility_map::SimulatedSearch simulation(truth, robot, p, factory);
    return result_dict(task, simulation.planner(), run_without_gil(simulation), declared, backend, seconds());
  }
  if (task == "model") {
    planners::nbv_modelling::ModellingParameters p;
    planners::ParameterSet declared = planners::nbv_modelling::declare_parameters(p);
    apply(declared, parameters);
    planners::nbv_modelling::SimulatedModelling simulation(truth, robot, p, factory);
    return result_dict(task, simulation.planner(), run_without_gil(simulation), declared, backend, seconds());
  }
  if (task == "explore") {
    planners::mpc_exploration::ExplorationParameters p;
    planners::ParameterSet declared = planners::mpc_exploration::declare_parameters(p);
    apply(declared, parameters);
    planners::mpc_exploration::SimulatedExploration simulation(truth, robot, robot_file, p, factory);
    py::dict out = result_dict(task, simulation.planner(), run_without_gil(simulation), declared, backend, seconds());
    // The per-step record of the exploration (the planner's belief beside the truth), as explore's steps.csv.
    py::list rows;
    for (const auto& row : simulation.rows()) {
      py::dict entry;
      entry["step"] = row.planner.step;
      entry["true_x"] = row.truth.x, entry["true_y"] = row.truth.y, entry["true_heading"] = row.truth.heading;
      entry["tracked_points"] = row.planner.tracked_points;
      entry["odometry_ok"] = row.odometry_ok;
      entry["step_error_m"] = row.step_error;
      entry["coverage"] = row.coverage, entry["true_coverage"] = row.true_coverage;
      entry["planning_ms"] = row.planner.planning_ms;
      rows.append(entry);
    }
    out["rows"] = rows;
    return out;
  }
  throw InputError("task", 0, "task", task, "search (object search, 000), model (object modelling, 001) or explore "
                                            "(MPC exploration, 003)");
}

}  // namespace

void add_episodes(py::module_& m) {
  m.def("run_episode", &run_episode, py::arg("task"), py::arg("scene"), py::arg("robot"),
        py::arg("parameters") = py::dict(), py::arg("backend") = "embree", py::arg("threads") = 0,
        "One simulated episode of a planner, as `vantage search|model|explore` runs it: task 'search' (object "
        "search), 'model' (object modelling) or 'explore' (MPC exploration) in a scene (.yaml) with a robot "
        "description; parameters by name as in the planner's parameter file ({'max_views': 5, 'seed': 3}). "
        "Returns a dict: end, outcome (the planner's own account), truth (the verdict against the ground truth), "
        "parameters (every value used), steps (one dict per view), trajectory ((N, 2) base x, y), wall_s");
}

}  // namespace vantage::python
