// A point-based POMDP solver for the classification problem (classification_model.h), written here because Debian
// packages none: Perseus (Spaan & Vlassis 2005) over beliefs sampled where the sensor can get to, for costs.
//
// The value function V(x, b), the least expected cost to go from viewpoint x with belief b (the paper's eq. 2),
// is concave in b. Two bounds are kept:
//   - the upper bound is a set of α-vectors per viewpoint, V(x, b) ≤ min_α α·b: each α is the exact expected cost,
//     per hypothesis, of one conditional plan (decide now, or move and then follow the plan stored for each
//     observation), so it is a cost some policy really achieves; online the policy re-chooses the minimising α
//     after every observation (not the stored plan), and how its cost compares with value() is measured by
//     episodes simulated from the model (`vantage classify solve`);
//   - the lower bound holds values at sampled beliefs and extends them by concavity (the sawtooth of HSVI,
//     turned over for costs): b = φ·b_i + (1 − φ)·r for φ = min_m b(m)/b_i(m), so V(b) ≥ φ·V(b_i) as V ≥ 0.
// The gap between them at the start says how far the solved policy can be from optimal.
#pragma once

#include "planners/active_classification/classification_model.h"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

// What to do from (x, b): move to a viewpoint and measure there, or decide for a hypothesis (and stop).
struct Action {
  enum class Kind { move, decide };
  Kind kind = Kind::decide;
  int index = 0;  // the viewpoint or the hypothesis
  bool operator==(const Action&) const = default;
};

struct AlphaVector {
  Eigen::VectorXd cost;  // expected cost to go per hypothesis, following this vector's plan
  Action action;         // the plan's first step
};

class Policy {
 public:
  Policy() = default;
  Policy(std::string model_digest, std::vector<std::string> hypotheses, std::vector<std::vector<AlphaVector>> alpha);

  // The solved policy's action from viewpoint x with belief b (a look-up: the minimising α-vector).
  Action action(int viewpoint, const Belief& belief) const;
  // Upper bound on the optimal expected cost (the plan of the minimising α-vector costs this much in expectation).
  double value(int viewpoint, const Belief& belief) const;
  // Lower bound on the optimal expected cost (0 where none was computed).
  double lower_bound(int viewpoint, const Belief& belief) const;

  const std::string& model_digest() const { return model_digest_; }
  const std::vector<std::string>& hypotheses() const { return hypotheses_; }
  int viewpoint_count() const { return static_cast<int>(alpha_.size()); }
  std::size_t alpha_count() const;
  const std::vector<std::vector<AlphaVector>>& alpha() const { return alpha_; }

  struct BoundPoint {
    Belief belief;
    double value = 0;
  };
  std::vector<std::vector<BoundPoint>>& lower_points() { return lower_points_; }
  const std::vector<std::vector<BoundPoint>>& lower_points() const { return lower_points_; }

 private:
  std::string model_digest_;
  std::vector<std::string> hypotheses_;
  std::vector<std::vector<AlphaVector>> alpha_;         // per viewpoint
  std::vector<std::vector<BoundPoint>> lower_points_;  // per viewpoint
};

nlohmann::json to_json(const Policy& policy);
// Throws InputError naming `source` and the field.
Policy policy_from_json(const nlohmann::json& json, const std::string& source);
// Throws InputError (naming both sources) when the policy was solved for another model than this one.
void check_policy_matches(const Policy& policy, const std::string& policy_source, const ClassificationModel& model,
                          const std::string& model_source);

struct SolverOptions {
  int beliefs_per_viewpoint = 800;  // reachable beliefs sampled per viewpoint, in equal parts per round
  int rounds = 4;                   // of sampling then solving: the first samples by random moves, each later one
                                    // along the policy solved so far (half of its moves at random)
  int lower_bound_points = 60;      // of them, per viewpoint, carry the lower bound
  int max_iterations = 300;         // Perseus iterations per round
  double tolerance = 1e-4;          // stop when no sampled belief's value falls by more than this (cost units)
  int max_depth = 30;               // of a sampled trajectory
  std::uint64_t seed = 1;
  double max_seconds = std::numeric_limits<double>::infinity();
};

struct SolverReport {
  int iterations = 0;        // Perseus iterations and full sweeps, over all rounds
  int lower_bound_sweeps = 0;
  std::size_t beliefs = 0, alpha_vectors = 0;
  double seconds = 0, upper_bound_seconds = 0;
  double start_upper = 0, start_lower = 0;  // bounds at the start (uniform belief, averaged over the viewpoints)
  bool converged = false;
};

struct SolverProgress {
  int round = 0, iteration = 0;
  double largest_change = 0;  // of a sampled belief's value in the iteration
  double start_upper = 0;
};

// Solves the model from the uniform belief at every viewpoint (an episode may start anywhere).
Policy solve(const ClassificationModel& model, const SolverOptions& options, SolverReport* report = nullptr,
             const std::function<void(const SolverProgress&)>& progress = {});

// The exact value of the problem truncated after `depth` more measurements (the decision forced then), by
// searching the whole tree of actions and observations: an upper bound on V that reaches it as depth grows. For
// checking the solver on tiny models only: it costs (X·Z)^depth.
double exhaustive_value(const ClassificationModel& model, int viewpoint, const Belief& belief, int depth);

}  // namespace vantage::planners::active_classification
