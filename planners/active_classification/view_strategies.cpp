#include "planners/active_classification/view_strategies.h"

#include "planners/active_classification/view_sphere.h"

#include <limits>
#include <stdexcept>

namespace vantage::planners::active_classification {

std::string to_string(Strategy strategy) {
  switch (strategy) {
    case Strategy::nvp: return "nvp";
    case Strategy::greedy_mi: return "greedy-mi";
    case Strategy::random: return "random";
    case Strategy::static_view: return "static";
  }
  return "?";
}

Strategy strategy_from_string(const std::string& name) {
  for (const Strategy s : {Strategy::nvp, Strategy::greedy_mi, Strategy::random, Strategy::static_view})
    if (to_string(s) == name) return s;
  throw std::invalid_argument("unknown strategy \"" + name + "\" (nvp, greedy-mi, random or static)");
}

Action next_action(Strategy strategy, const ClassificationModel& model, const Policy* policy,
                   const EpisodeState& state, const StrategyOptions& options, std::mt19937_64& rng) {
  const Action decide{Action::Kind::decide, best_decision(model, state.belief).hypothesis};
  if (state.measurements >= options.max_measurements) return decide;
  switch (strategy) {
    case Strategy::nvp: {
      if (!policy) throw std::logic_error("the nvp strategy needs a policy");
      // When the policy stops, it names the most probable hypothesis (never costlier than the one its α-vector
      // was made for, which pruning may have left in its place).
      const Action action = policy->action(state.viewpoint, state.belief);
      return action.kind == Action::Kind::decide ? decide : action;
    }
    case Strategy::static_view:
      if (state.measurements >= 1) return decide;
      return {Action::Kind::move, state.viewpoint};
    case Strategy::greedy_mi:
    case Strategy::random: break;
  }
  if (state.measurements >= 1 && state.belief.maxCoeff() >= options.stop_probability) return decide;
  std::vector<int> unvisited;
  for (int v = 0; v < model.viewpoint_count(); ++v)
    if (!state.visited[v]) unvisited.push_back(v);
  if (unvisited.empty()) return decide;
  if (strategy == Strategy::greedy_mi) {
    // Maximise the information per cost (not the conditional entropy: that would pick the least informative view).
    int best = unvisited.front();
    double best_ratio = -std::numeric_limits<double>::infinity();
    for (const int v : unvisited) {
      const double ratio = mutual_information(model, state.belief, v) / model.move_cost(state.viewpoint, v);
      if (ratio > best_ratio) best_ratio = ratio, best = v;
    }
    return {Action::Kind::move, best};
  }
  double nearest = std::numeric_limits<double>::infinity();
  for (const int v : unvisited)
    nearest = std::min(nearest, great_circle_distance(model.viewpoints[state.viewpoint], model.viewpoints[v]));
  std::vector<int> closest;
  for (const int v : unvisited)
    if (great_circle_distance(model.viewpoints[state.viewpoint], model.viewpoints[v]) <=
        nearest * options.nearest_slack + 1e-12)
      closest.push_back(v);
  return {Action::Kind::move, closest[std::uniform_int_distribution<std::size_t>(0, closest.size() - 1)(rng)]};
}

EpisodeRecord run_episode(Strategy strategy, const ClassificationModel& model, const Policy* policy, int start,
                          int truth, const std::function<Measurement(int viewpoint)>& measure,
                          const StrategyOptions& options, std::mt19937_64& rng, bool measure_at_start) {
  EpisodeState state;
  state.viewpoint = start;
  state.belief = uniform_belief(model.hypothesis_count());
  state.visited.assign(static_cast<std::size_t>(model.viewpoint_count()), 0);
  EpisodeRecord record;
  record.beliefs.push_back(state.belief);
  const auto measure_from = [&](int v) {
    record.movement += great_circle_distance(model.viewpoints[state.viewpoint], model.viewpoints[v], model.radius);
    record.measuring_cost += model.move_cost(state.viewpoint, v);
    state.viewpoint = v;
    state.visited[v] = 1;
    const Measurement measurement = measure(v);
    if (measurement.observation >= 0)
      state.belief = bayes_update(model, state.belief, v, measurement.observation, measurement.occlusion);
    ++state.measurements;
    record.path.push_back(v);
    record.measured.push_back(measurement);
    record.beliefs.push_back(state.belief);
  };
  if (measure_at_start) measure_from(start);
  for (;;) {
    const Action action = next_action(strategy, model, policy, state, options, rng);
    if (action.kind == Action::Kind::decide) {
      record.decision = action.index;
      break;
    }
    measure_from(action.index);
  }
  record.measurements = state.measurements;
  record.total_cost = record.measuring_cost + (record.decision == truth ? 0.0 : model.wrong_decision_cost);
  return record;
}

Measurement simulated_observation(const ClassificationModel& model, int viewpoint, int truth, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double u = uniform(rng);
  for (int z = 0; z < model.observation_count(); ++z) {
    u -= model.p(viewpoint, truth, z);
    if (u <= 0) return {z, 0};
  }
  return {model.observation_count() - 1, 0};
}

}  // namespace vantage::planners::active_classification
