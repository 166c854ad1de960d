// How the sensor picks its next view in an episode of active classification (paper 004, section VIII-A): the
// nonmyopic planner (the solved POMDP policy, a look-up) and the paper's three baselines, all with the same
// observation model h and costs g:
//   nvp        the policy (which never measures twice in a row from one viewpoint: classification_model.h);
//   static     one measurement from the start, then the most probable hypothesis;
//   random     a random walk that never revisits: a random one among the nearest unvisited viewpoints;
//   greedy-mi  the unvisited viewpoint of most information per cost, argmax I(H; Z | x') / g(x, x');
// the baselines stop as soon as one hypothesis reaches the stopping probability (0.6 in the paper).
#pragma once

#include "planners/active_classification/classification_model.h"
#include "planners/active_classification/pomdp_solver.h"

#include <functional>
#include <random>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

enum class Strategy { nvp, greedy_mi, random, static_view };
std::string to_string(Strategy strategy);  // "nvp", "greedy-mi", "random", "static"
// Throws std::invalid_argument naming the value and the choices.
Strategy strategy_from_string(const std::string& name);

struct StrategyOptions {
  double stop_probability = 0.6;  // the baselines decide once a hypothesis is this probable
  double nearest_slack = 1.25;    // random: the "nearest" are those within this factor of the nearest distance
  int max_measurements = 42;      // every strategy decides after this many (the policy would rather, in practice)
};

struct EpisodeState {
  int viewpoint = 0;
  Belief belief;
  std::vector<char> visited;  // per viewpoint
  int measurements = 0;
};

// The next action of `strategy` (policy is needed for nvp only).
Action next_action(Strategy strategy, const ClassificationModel& model, const Policy* policy,
                   const EpisodeState& state, const StrategyOptions& options, std::mt19937_64& rng);

// What one measurement gave: the detector's output z (−1 when the object showed too few points to run it, which
// teaches nothing) and the occlusion state ζ of its point cloud.
struct Measurement {
  int observation = -1;
  int occlusion = 0;
};

struct EpisodeRecord {
  int decision = 0;
  int measurements = 0;
  double movement = 0;       // great-circle distance travelled (m)
  double measuring_cost = 0;  // Σ g over the measurements: movement + g0 per measurement
  double total_cost = 0;      // measuring_cost + K if the decision is wrong
  std::vector<int> path;      // viewpoints measured from, in order
  std::vector<Measurement> measured;
  std::vector<Belief> beliefs;  // after each measurement (beliefs[0] is the prior)
};

// One episode from viewpoint `start` with the uniform prior. `measure(x)` returns what the detector made of the
// view from viewpoint x (drawn from the model in simulation, or rendered and detected). With `measure_at_start` the first
// measurement is taken where the sensor stands (costing g0), before the strategy is asked anything.
EpisodeRecord run_episode(Strategy strategy, const ClassificationModel& model, const Policy* policy, int start,
                          int truth, const std::function<Measurement(int viewpoint)>& measure,
                          const StrategyOptions& options, std::mt19937_64& rng, bool measure_at_start = true);

// A detector output drawn from the model: z ~ h(· | x, truth), unoccluded.
Measurement simulated_observation(const ClassificationModel& model, int viewpoint, int truth, std::mt19937_64& rng);

}  // namespace vantage::planners::active_classification
