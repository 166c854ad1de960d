#include "planners/active_classification/pomdp_solver.h"

#include "engine/error.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace vantage::planners::active_classification {
namespace {

double decide_cost(const ClassificationModel& model, const Belief& belief) {
  return best_decision(model, belief).expected_cost;
}

// One viewpoint's α-vectors projected through each observation, h(z | v, ·) ∘ α, as one matrix per observation
// (a row per α): the inner loop of every backup is then a matrix-vector product with the belief.
struct ProjectedSet {
  std::vector<Eigen::MatrixXd> per_observation;  // [z]: |Γ_v| × M
};

std::vector<ProjectedSet> project(const ClassificationModel& model, const std::vector<std::vector<AlphaVector>>& alpha) {
  const int X = model.viewpoint_count(), M = model.hypothesis_count(), Z = model.observation_count();
  std::vector<ProjectedSet> projected(static_cast<std::size_t>(X));
  tbb::parallel_for(0, X, [&](int v) {
    const auto& set = alpha[v];
    projected[v].per_observation.assign(static_cast<std::size_t>(Z), Eigen::MatrixXd(set.size(), M));
    for (int z = 0; z < Z; ++z)
      for (std::size_t k = 0; k < set.size(); ++k)
        for (int m = 0; m < M; ++m) projected[v].per_observation[z](k, m) = model.p(v, m, z) * set[k].cost[m];
  });
  return projected;
}

// The best continuation after moving to v with belief b: Σ_z of the projected α that is least for b, per hypothesis
// (without the move's cost).
Eigen::VectorXd continuation(const ProjectedSet& set, const Belief& belief) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(belief.size());
  for (const Eigen::MatrixXd& projected : set.per_observation) {
    Eigen::Index best = 0;
    (projected * belief).minCoeff(&best);
    sum += projected.row(best).transpose();
  }
  return sum;
}

// The point-based backup of (x, b) against the projected sets of the previous iteration.
AlphaVector backup(const ClassificationModel& model, const std::vector<ProjectedSet>& projected, int x,
                   const Belief& belief) {
  const int M = model.hypothesis_count();
  AlphaVector best;
  const Decision decision = best_decision(model, belief);
  best.action = {Action::Kind::decide, decision.hypothesis};
  best.cost = Eigen::VectorXd::Constant(M, model.wrong_decision_cost);
  best.cost[decision.hypothesis] = 0;
  double best_value = decision.expected_cost;
  for (int v = 0; v < model.viewpoint_count(); ++v) {
    if (v == x) continue;  // a measurement needs a move (classification_model.h)
    Eigen::VectorXd cost = continuation(projected[v], belief).array() + model.move_cost(x, v);
    const double value = cost.dot(belief);
    if (value < best_value) {
      best_value = value;
      best.cost = std::move(cost);
      best.action = {Action::Kind::move, v};
    }
  }
  return best;
}

double least(const std::vector<AlphaVector>& set, const Belief& belief, std::size_t* which = nullptr) {
  double value = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < set.size(); ++k) {
    const double v = set[k].cost.dot(belief);
    if (v < value) {
      value = v;
      if (which) *which = k;
    }
  }
  return value;
}

double sawtooth(const std::vector<Policy::BoundPoint>& points, const Belief& belief) {
  double bound = 0;
  for (const Policy::BoundPoint& point : points) {
    if (point.value <= bound) continue;
    double ratio = std::numeric_limits<double>::infinity();
    for (Eigen::Index m = 0; m < belief.size(); ++m)
      if (point.belief[m] > 0) ratio = std::min(ratio, belief[m] / point.belief[m]);
    bound = std::max(bound, std::min(ratio, 1.0) * point.value);
  }
  return bound;
}

int sample_index(const Eigen::VectorXd& probabilities, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, probabilities.sum());
  double u = uniform(rng);
  for (Eigen::Index i = 0; i < probabilities.size(); ++i) {
    u -= probabilities[i];
    if (u <= 0) return static_cast<int>(i);
  }
  return static_cast<int>(probabilities.size() - 1);
}

// Beliefs the sensor can reach: trajectories from the uniform belief at every viewpoint, with a true hypothesis
// drawn uniformly, moving at random or (when a policy is given) as the policy says, half of the time each.
void sample_beliefs(const ClassificationModel& model, const Policy* policy, int per_viewpoint, int max_depth,
                    std::mt19937_64& rng, std::vector<std::vector<Belief>>& beliefs) {
  const int X = model.viewpoint_count(), M = model.hypothesis_count();
  std::uniform_int_distribution<int> any_viewpoint(0, X - 1), any_hypothesis(0, M - 1);
  std::bernoulli_distribution explore(0.5);
  const auto full = [&] {
    return std::all_of(beliefs.begin(), beliefs.end(),
                       [&](const auto& set) { return static_cast<int>(set.size()) >= per_viewpoint; });
  };
  const std::size_t limit = static_cast<std::size_t>(per_viewpoint) * X * 50;  // trajectories, not to loop forever
  for (std::size_t trajectory = 0; trajectory < limit && !full(); ++trajectory) {
    int x = static_cast<int>(trajectory % X);
    const int truth = any_hypothesis(rng);
    Belief belief = uniform_belief(M);
    for (int depth = 0; depth < max_depth; ++depth) {
      int next = any_viewpoint(rng);
      while (next == x && X > 1) next = any_viewpoint(rng);
      if (policy && !explore(rng)) {
        const Action action = policy->action(x, belief);
        if (action.kind == Action::Kind::decide) break;
        next = action.index;
      }
      const Eigen::VectorXd pz = [&] {
        Eigen::VectorXd row(model.observation_count());
        for (int z = 0; z < model.observation_count(); ++z) row[z] = model.p(next, truth, z);
        return row;
      }();
      belief = bayes_update(model, belief, next, sample_index(pz, rng));
      x = next;
      if (static_cast<int>(beliefs[x].size()) < per_viewpoint) beliefs[x].push_back(belief);
      if (belief.maxCoeff() > 0.999) break;
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Policy::Policy(std::string model_digest, std::vector<std::string> hypotheses,
               std::vector<std::vector<AlphaVector>> alpha)
    : model_digest_(std::move(model_digest)), hypotheses_(std::move(hypotheses)), alpha_(std::move(alpha)),
      lower_points_(alpha_.size()) {}

Action Policy::action(int viewpoint, const Belief& belief) const {
  std::size_t which = 0;
  least(alpha_.at(viewpoint), belief, &which);
  return alpha_[viewpoint][which].action;
}

double Policy::value(int viewpoint, const Belief& belief) const { return least(alpha_.at(viewpoint), belief); }

double Policy::lower_bound(int viewpoint, const Belief& belief) const {
  return lower_points_.empty() ? 0.0 : sawtooth(lower_points_.at(viewpoint), belief);
}

std::size_t Policy::alpha_count() const {
  return std::accumulate(alpha_.begin(), alpha_.end(), std::size_t{0},
                         [](std::size_t sum, const auto& set) { return sum + set.size(); });
}

Policy solve(const ClassificationModel& model, const SolverOptions& options, SolverReport* report,
             const std::function<void(const SolverProgress&)>& progress) {
  model.check();
  const auto started = std::chrono::steady_clock::now();
  const int X = model.viewpoint_count(), M = model.hypothesis_count();
  std::mt19937_64 rng(options.seed);

  // Start from the plans "decide for d now", exact and an upper bound on V.
  std::vector<std::vector<AlphaVector>> alpha(static_cast<std::size_t>(X));
  for (auto& set : alpha)
    for (int d = 0; d < M; ++d) {
      Eigen::VectorXd cost = Eigen::VectorXd::Constant(M, model.wrong_decision_cost);
      cost[d] = 0;
      set.push_back({cost, {Action::Kind::decide, d}});
    }
  Policy policy(model.digest(), model.hypotheses, alpha);

  std::vector<std::vector<Belief>> beliefs(static_cast<std::size_t>(X));
  for (auto& set : beliefs) set.push_back(uniform_belief(M));
  SolverReport local;
  bool converged = false;
  const int rounds = std::max(1, options.rounds);
  for (int round = 0; round < rounds; ++round) {
    const int target = options.beliefs_per_viewpoint * (round + 1) / rounds;
    sample_beliefs(model, round == 0 ? nullptr : &policy, target, options.max_depth, rng, beliefs);
    converged = false;
    // Perseus' rule skips a belief once some new vector is no worse there, which can stall where the first vectors
    // (decide now) tie with the backups at near-certain beliefs: an iteration that changes nothing is followed by a
    // full sweep backing up every belief, and only a full sweep that changes nothing ends the round.
    bool full_sweep = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      if (seconds_since(started) > options.max_seconds) break;
      const std::vector<ProjectedSet> projected = project(model, alpha);
      std::vector<std::vector<AlphaVector>> next(static_cast<std::size_t>(X));
      std::vector<double> change(static_cast<std::size_t>(X), 0.0);
      tbb::parallel_for(0, X, [&](int x) {
        const auto& set = beliefs[x];
        std::vector<double> old_value(set.size());
        for (std::size_t i = 0; i < set.size(); ++i) old_value[i] = least(alpha[x], set[i]);
        if (full_sweep) {
          next[x] = alpha[x];
          for (std::size_t i = 0; i < set.size(); ++i) {
            AlphaVector candidate = backup(model, projected, x, set[i]);
            if (candidate.cost.dot(set[i]) < old_value[i] - options.tolerance) next[x].push_back(std::move(candidate));
          }
        } else {
          // Perseus: back up random beliefs of x until every belief of x is no worse than before.
          std::vector<char> improved(set.size(), 0);
          std::vector<std::size_t> order(set.size());
          std::iota(order.begin(), order.end(), std::size_t{0});
          std::shuffle(order.begin(), order.end(), std::mt19937_64(options.seed + 7919u * (iteration + 1) + x));
          for (const std::size_t i : order) {
            if (improved[i]) continue;
            AlphaVector candidate = backup(model, projected, x, set[i]);
            if (candidate.cost.dot(set[i]) > old_value[i]) {
              std::size_t which = 0;
              least(alpha[x], set[i], &which);
              candidate = alpha[x][which];
            }
            for (std::size_t j = 0; j < set.size(); ++j)
              if (!improved[j] && candidate.cost.dot(set[j]) <= old_value[j] + 1e-12) improved[j] = 1;
            next[x].push_back(std::move(candidate));
          }
        }
        double largest = 0;
        for (std::size_t i = 0; i < set.size(); ++i) largest = std::max(largest, old_value[i] - least(next[x], set[i]));
        change[x] = largest;
      });
      alpha = std::move(next);
      ++local.iterations;
      const double largest_change = *std::max_element(change.begin(), change.end());
      if (progress) {
        double start = 0;
        for (int x = 0; x < X; ++x) start += least(alpha[x], uniform_belief(M)) / X;
        progress({round, iteration, largest_change, start});
      }
      if (largest_change <= options.tolerance) {
        if (full_sweep) {
          converged = true;
          break;
        }
        full_sweep = true;
      } else {
        full_sweep = false;
      }
    }
    policy = Policy(model.digest(), model.hypotheses, alpha);
  }

  local.upper_bound_seconds = seconds_since(started);
  // The lower bound: values at the first beliefs of each viewpoint, raised by backups until they settle.
  auto& points = policy.lower_points();
  for (int x = 0; x < X; ++x)
    for (int i = 0; i < std::min<int>(options.lower_bound_points, static_cast<int>(beliefs[x].size())); ++i)
      points[x].push_back({beliefs[x][i], 0.0});
  for (int sweep = 0; sweep < options.max_iterations && seconds_since(started) <= options.max_seconds; ++sweep) {
    // Every thread reads every viewpoint's points: the raised values go to a buffer and are copied in after.
    std::vector<double> raised(static_cast<std::size_t>(X), 0.0);
    std::vector<std::vector<double>> values(static_cast<std::size_t>(X));
    tbb::parallel_for(0, X, [&](int x) {
      for (const Policy::BoundPoint& point : points[x]) {
        double value = decide_cost(model, point.belief);
        for (int v = 0; v < X; ++v) {
          if (v == x) continue;
          const Eigen::VectorXd pz = observation_probabilities(model, point.belief, v);
          double expected = model.move_cost(x, v);
          for (int z = 0; z < model.observation_count() && expected < value; ++z)
            if (pz[z] > 0) expected += pz[z] * sawtooth(points[v], bayes_update(model, point.belief, v, z));
          value = std::min(value, expected);
        }
        raised[x] = std::max(raised[x], value - point.value);
        values[x].push_back(std::max(value, point.value));
      }
    });
    for (int x = 0; x < X; ++x)
      for (std::size_t i = 0; i < points[x].size(); ++i) points[x][i].value = values[x][i];
    ++local.lower_bound_sweeps;
    if (*std::max_element(raised.begin(), raised.end()) <= options.tolerance) break;
  }

  local.converged = converged;
  local.alpha_vectors = policy.alpha_count();
  for (const auto& set : beliefs) local.beliefs += set.size();
  for (int x = 0; x < X; ++x) {
    local.start_upper += policy.value(x, uniform_belief(M)) / X;
    local.start_lower += policy.lower_bound(x, uniform_belief(M)) / X;
  }
  local.seconds = seconds_since(started);
  if (report) *report = local;
  return policy;
}

// The tests' oracle: written out apart from the solver's lower-bound sweep (the same Bellman recursion) on purpose,
// so that a mistake in one is not repeated in the other and the comparison can catch it.
double exhaustive_value(const ClassificationModel& model, int viewpoint, const Belief& belief, int depth) {
  double value = decide_cost(model, belief);
  if (depth == 0) return value;
  for (int v = 0; v < model.viewpoint_count(); ++v) {
    if (v == viewpoint) continue;
    const Eigen::VectorXd pz = observation_probabilities(model, belief, v);
    double expected = model.move_cost(viewpoint, v);
    for (int z = 0; z < model.observation_count() && expected < value; ++z)
      if (pz[z] > 0) expected += pz[z] * exhaustive_value(model, v, bayes_update(model, belief, v, z), depth - 1);
    value = std::min(value, expected);
  }
  return value;
}

nlohmann::json to_json(const Policy& policy) {
  nlohmann::json alpha = nlohmann::json::array();
  for (const auto& set : policy.alpha()) {
    nlohmann::json vectors = nlohmann::json::array();
    for (const AlphaVector& a : set)
      vectors.push_back({{"action", a.action.kind == Action::Kind::move ? "move" : "decide"},
                         {"index", a.action.index},
                         {"cost", std::vector<double>(a.cost.data(), a.cost.data() + a.cost.size())}});
    alpha.push_back(vectors);
  }
  nlohmann::json lower = nlohmann::json::array();
  for (const auto& set : policy.lower_points()) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& point : set)
      points.push_back({{"belief", std::vector<double>(point.belief.data(), point.belief.data() + point.belief.size())},
                        {"value", point.value}});
    lower.push_back(points);
  }
  return {{"format", "vantage classify policy 1"},
          {"model_digest", policy.model_digest()},
          {"hypotheses", policy.hypotheses()},
          {"alpha", alpha},
          {"lower_bound_points", lower}};
}

Policy policy_from_json(const nlohmann::json& json, const std::string& source) {
  try {
    if (json.value("format", "") != "vantage classify policy 1")
      throw InputError(source, 0, "format", json.value("format", "(missing)"),
                       "\"vantage classify policy 1\" (a policy written by `vantage classify solve`)");
    const auto hypotheses = json.at("hypotheses").get<std::vector<std::string>>();
    const int M = static_cast<int>(hypotheses.size());
    std::vector<std::vector<AlphaVector>> alpha;
    for (const auto& set : json.at("alpha")) {
      auto& vectors = alpha.emplace_back();
      for (const auto& a : set) {
        const auto cost = a.at("cost").get<std::vector<double>>();
        const std::string kind = a.at("action").get<std::string>();
        const int index = a.at("index").get<int>();
        if (static_cast<int>(cost.size()) != M || (kind != "move" && kind != "decide") || index < 0 ||
            (kind == "decide" && index >= M))
          throw InputError(source, 0, "alpha", a.dump(), "an α-vector of the policy's hypotheses");
        vectors.push_back({Eigen::Map<const Eigen::VectorXd>(cost.data(), M),
                           {kind == "move" ? Action::Kind::move : Action::Kind::decide, index}});
      }
      if (vectors.empty()) throw InputError(source, 0, "alpha", "[]", "at least one α-vector per viewpoint");
    }
    for (std::size_t x = 0; x < alpha.size(); ++x)
      for (const auto& a : alpha[x])
        if (a.action.kind == Action::Kind::move &&
            (a.action.index >= static_cast<int>(alpha.size()) || a.action.index == static_cast<int>(x)))
          throw InputError(source, 0, "alpha", std::to_string(a.action.index),
                           "a move to another of the viewpoints (a measurement needs a move)");
    Policy policy(json.at("model_digest").get<std::string>(), hypotheses, std::move(alpha));
    const auto& lower = json.at("lower_bound_points");
    if (lower.size() != policy.lower_points().size())
      throw InputError(source, 0, "lower_bound_points", std::to_string(lower.size()) + " viewpoints",
                       "one list per viewpoint (" + std::to_string(policy.lower_points().size()) + ")");
    for (std::size_t x = 0; x < lower.size(); ++x)
      for (const auto& point : lower[x]) {
        const auto belief = point.at("belief").get<std::vector<double>>();
        double sum = 0;
        bool valid = static_cast<int>(belief.size()) == M;
        for (const double p : belief) valid = valid && p >= 0 && p <= 1, sum += p;
        if (!valid || std::abs(sum - 1) > 1e-6)
          throw InputError(source, 0, "lower_bound_points", point.dump(), "a belief over the policy's hypotheses");
        policy.lower_points()[x].push_back(
            {Eigen::Map<const Eigen::VectorXd>(belief.data(), M), point.at("value").get<double>()});
      }
    return policy;
  } catch (const nlohmann::json::exception& error) {
    throw InputError(source, 0, "policy", error.what(), "a policy as `vantage classify solve` writes it");
  }
}

void check_policy_matches(const Policy& policy, const std::string& policy_source, const ClassificationModel& model,
                          const std::string& model_source) {
  if (policy.hypotheses() != model.hypotheses) {
    std::string names;
    for (const auto& name : policy.hypotheses()) names += (names.empty() ? "" : ",") + name;
    std::string expected;
    for (const auto& name : model.hypotheses) expected += (expected.empty() ? "" : ",") + name;
    throw InputError(policy_source, 0, "hypotheses", names, "the hypotheses of the model " + model_source + " (" +
                                                                expected + "): solve the policy for this model");
  }
  if (policy.viewpoint_count() != model.viewpoint_count() || policy.model_digest() != model.digest())
    throw InputError(policy_source, 0, "model_digest", policy.model_digest(),
                     "the digest of the model " + model_source + " (" + model.digest() +
                         "): the policy was solved for another model");
}

}  // namespace vantage::planners::active_classification
