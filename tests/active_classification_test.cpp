// Paper 004's active classification, the decision half: the view sphere against hand geometry, Bayes' rule and
// mutual information against values worked out by hand, the point-based solver against an exhaustive search of
// the belief tree, a "nonmyopic trap" where only planning ahead finds the decisive view, and the solver's own
// prediction of its cost against episodes simulated from the model.
#include "engine/error.h"
#include "planners/active_classification/classification_model.h"
#include "planners/active_classification/pomdp_solver.h"
#include "planners/active_classification/view_sphere.h"
#include "planners/active_classification/view_strategies.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>

namespace vantage::planners::active_classification {
namespace {

constexpr double pi = std::numbers::pi;

TEST(ViewSphere, SpreadsUnitDirectionsEvenlyAndKeepsThePlanningSetAboveTheTable) {
  const auto sphere = sphere_directions(128);
  ASSERT_EQ(sphere.size(), 128u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& d : sphere) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    mean += d / 128.0;
  }
  EXPECT_LT(mean.norm(), 0.02);  // an even spread has its centroid at the centre
  // Nearest neighbours of an even lattice of n points on the unit sphere lie about sqrt(4π/n) apart (0.31 rad).
  double closest = 10;
  for (std::size_t i = 0; i < sphere.size(); ++i)
    for (std::size_t j = i + 1; j < sphere.size(); ++j)
      closest = std::min(closest, great_circle_distance(sphere[i], sphere[j]));
  EXPECT_GT(closest, 0.5 * std::sqrt(4 * pi / 128));

  const auto planning = hemisphere_directions(42, 10 * pi / 180);
  ASSERT_EQ(planning.size(), 42u);
  for (const auto& d : planning) EXPECT_GE(d.z(), std::sin(10 * pi / 180) - 1e-12);
  EXPECT_THROW(hemisphere_directions(42, pi / 2), std::invalid_argument);
}

TEST(ViewSphere, GreatCircleDistancesAndTurnsMatchHandGeometry) {
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  EXPECT_NEAR(great_circle_distance(x, y), pi / 2, 1e-12);
  EXPECT_NEAR(great_circle_distance(x, -x, 2.0), 2 * pi, 1e-12);  // half the circumference of a 2 m sphere
  EXPECT_NEAR(great_circle_distance(x, x), 0.0, 1e-12);
  EXPECT_NEAR((turned_about_z(x, pi / 2) - y).norm(), 0.0, 1e-12);
  EXPECT_NEAR((turned_about_z(z, 1.0) - z).norm(), 0.0, 1e-12);
  EXPECT_EQ(nearest_direction({x, y, z}, Eigen::Vector3d(0.1, 0.9, 0.2).normalized()), 1);
}

// Two hypotheses, a sensor that reports the true one with probability `accuracy` from each viewpoint.
ClassificationModel binary_model(const std::vector<double>& accuracy, const std::vector<Eigen::Vector3d>& viewpoints,
                                 double K) {
  ClassificationModel model;
  model.hypotheses = {"a", "b"};
  model.observations = {"says_a", "says_b"};
  model.viewpoints = viewpoints;
  model.wrong_decision_cost = K;
  for (const double q : accuracy) model.likelihood.insert(model.likelihood.end(), {q, 1 - q, 1 - q, q});
  model.check();
  return model;
}

TEST(ClassificationModel, BayesRuleAndMutualInformationMatchHandValues) {
  const auto model = binary_model({0.8, 0.5, 1.0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 10);
  Belief prior(2);
  prior << 0.3, 0.7;
  // P(a | says_a) = 0.3·0.8 / (0.3·0.8 + 0.7·0.2) = 0.24 / 0.38.
  EXPECT_NEAR(bayes_update(model, prior, 0, 0)[0], 0.24 / 0.38, 1e-12);
  EXPECT_NEAR(bayes_update(model, prior, 1, 0)[0], 0.3, 1e-12);  // a coin teaches nothing
  const Belief half = uniform_belief(2);
  // A binary symmetric channel of accuracy q from a fair prior carries ln 2 − H(q) nats.
  const double h08 = -(0.8 * std::log(0.8) + 0.2 * std::log(0.2));
  EXPECT_NEAR(mutual_information(model, half, 0), std::log(2.0) - h08, 1e-12);
  EXPECT_NEAR(mutual_information(model, half, 1), 0.0, 1e-12);
  EXPECT_NEAR(mutual_information(model, half, 2), std::log(2.0), 1e-12);
  EXPECT_NEAR(best_decision(model, prior).expected_cost, 10 * 0.3, 1e-12);
  EXPECT_EQ(best_decision(model, prior).hypothesis, 1);
  // g = great-circle distance + g0.
  EXPECT_NEAR(model.move_cost(0, 1), pi / 2 + 1, 1e-12);
  EXPECT_NEAR(model.move_cost(2, 2), 1.0, 1e-12);
}

TEST(ClassificationModel, RefusesBrokenModelsAndPoliciesSolvedForAnotherModel) {
  auto model = binary_model({0.8, 0.6}, {{1, 0, 0}, {0, 1, 0}}, 10);
  auto broken = model;
  broken.likelihood[0] = 0.9;  // row sums to 1.1
  EXPECT_THROW(broken.check(), std::invalid_argument);
  broken = model;
  broken.wrong_decision_cost = 0;
  EXPECT_THROW(broken.check(), std::invalid_argument);
  EXPECT_THROW(model_from_json(nlohmann::json{{"hypotheses", {"a"}}}, "m.json"), InputError);
  // A model survives its JSON.
  const ClassificationModel again = model_from_json(to_json(model), "m.json");
  EXPECT_EQ(again.digest(), model.digest());

  SolverOptions options;
  options.beliefs_per_viewpoint = 40;
  const Policy policy = solve(model, options);
  const Policy read = policy_from_json(to_json(policy), "p.json");
  EXPECT_EQ(read.alpha_count(), policy.alpha_count());
  EXPECT_NO_THROW(check_policy_matches(read, "p.json", model, "m.json"));
  auto other = model;
  other.wrong_decision_cost = 20;
  EXPECT_THROW(check_policy_matches(read, "p.json", other, "m.json"), InputError);
  other = model;
  other.hypotheses = {"a", "c"};
  EXPECT_THROW(check_policy_matches(read, "p.json", other, "m.json"), InputError);
}

// A tiny instance: three viewpoints of different accuracy, two hypotheses. Its exact value comes from searching
// every sequence of moves and observations (the optimal policy stops within a few measurements, so the search
// truncated at depth d settles, and is checked to have settled).
TEST(PomdpSolver, ComesWithinOnePercentOfAnExhaustiveBeliefTreeSearchOnATinyInstance) {
  const auto model = binary_model({0.65, 0.8, 0.9}, {{1, 0, 0}, {0, 1, 0}, Eigen::Vector3d(1, 1, 1).normalized()}, 20);
  const Belief prior = uniform_belief(2);
  SolverOptions options;
  options.beliefs_per_viewpoint = 200;
  SolverReport report;
  const Policy policy = solve(model, options, &report);
  EXPECT_TRUE(report.converged);
  for (int x = 0; x < 3; ++x) {
    const double deep = exhaustive_value(model, x, prior, 9);
    const double deeper = exhaustive_value(model, x, prior, 10);
    ASSERT_NEAR(deep, deeper, 1e-3 * deeper) << "the exhaustive search has not settled at depth 9";
    EXPECT_NEAR(policy.value(x, prior), deeper, 0.01 * deeper) << "viewpoint " << x;
    EXPECT_LE(policy.lower_bound(x, prior), deeper + 1e-9) << "viewpoint " << x;
    EXPECT_GE(policy.lower_bound(x, prior), 0.5 * deeper) << "a lower bound of some use, viewpoint " << x;
    EXPECT_GE(policy.value(x, prior), policy.lower_bound(x, prior));
    // Not the trivial answers: deciding at once costs K/2 = 10, one measurement from the best view 1.x + 2.
    EXPECT_LT(deeper, 10.0);
  }
}

// The trap: from the start, five nearby views each tell the truth with probability 0.85 — worth most information
// per cost, and enough for the baselines' stopping rule (0.85 ≥ 0.6) — while one view across the sphere tells it
// for certain. With a mistake costing K = 75, only a planner that looks past the next view goes across.
ClassificationModel trap_model() {
  std::vector<Eigen::Vector3d> viewpoints = {{0, 0, 1}};  // the start: the pole
  std::vector<double> accuracy = {0.5};                   // which teaches nothing
  for (int i = 0; i < 5; ++i) {
    const double azimuth = 2 * pi * i / 5, polar = 0.3;
    viewpoints.emplace_back(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
    accuracy.push_back(0.85);
  }
  viewpoints.emplace_back(Eigen::Vector3d(0.1, 0, -1).normalized());  // nearly opposite: 3.04 m away
  accuracy.push_back(1.0);
  return binary_model(accuracy, viewpoints, 75);
}

TEST(PomdpSolver, GoesToTheDistantDecisiveViewOfTheNonmyopicTrapWhereGreedyMutualInformationDoesNot) {
  const ClassificationModel model = trap_model();
  const int decisive = 6;
  // The trap is built right: greedy's ratio I/g prefers a nearby view to the decisive one.
  const Belief prior = uniform_belief(2);
  EXPECT_GT(mutual_information(model, prior, 1) / model.move_cost(0, 1),
            mutual_information(model, prior, decisive) / model.move_cost(0, decisive));
  SolverOptions options;
  options.beliefs_per_viewpoint = 200;
  const Policy policy = solve(model, options);
  std::mt19937_64 rng(5);
  StrategyOptions strategy_options;
  int nvp_reached = 0, greedy_reached = 0;
  double nvp_cost = 0, greedy_cost = 0;
  const int episodes = 2000;
  for (int e = 0; e < episodes; ++e) {
    const int truth = e % 2;
    const auto measure = [&](int v) { return simulated_observation(model, v, truth, rng); };
    const auto nvp = run_episode(Strategy::nvp, model, &policy, 0, truth, measure, strategy_options, rng);
    const auto greedy = run_episode(Strategy::greedy_mi, model, nullptr, 0, truth, measure, strategy_options, rng);
    nvp_reached += std::count(nvp.path.begin(), nvp.path.end(), decisive) > 0;
    greedy_reached += std::count(greedy.path.begin(), greedy.path.end(), decisive) > 0;
    nvp_cost += nvp.total_cost / episodes;
    greedy_cost += greedy.total_cost / episodes;
  }
  EXPECT_EQ(nvp_reached, episodes);
  EXPECT_EQ(greedy_reached, 0);
  // Going across costs 1 + 3.04 + 1 (the start's measurement, the move, the measurement) and is never wrong;
  // greedy pays 1 + 1.3 and is wrong 15 % of the time: 2.3 + 0.15·75 = 13.55.
  EXPECT_NEAR(nvp_cost, 1 + model.move_cost(0, decisive), 1e-9);
  EXPECT_GT(greedy_cost, 10.0);  // 13.55 less 5 standard errors of the mean over 2000 episodes
}

// A model of the real problem's size: 7 hypotheses (an object at six yaws, or absent), 42 viewpoints on the upper
// hemisphere, 7 outputs (the yaw the detector reads off the object's side, or "absent"). The detector reads the
// yaw well from the side where the object's handle shows, and confuses yaws 180° apart from behind.
ClassificationModel mug_like_model(std::uint64_t seed, int viewpoints = 42) {
  ClassificationModel model;
  for (int r = 0; r < 6; ++r) model.hypotheses.push_back("yaw_" + std::to_string(60 * r));
  model.hypotheses.push_back("absent");
  for (int r = 0; r < 6; ++r) model.observations.push_back("reads_" + std::to_string(60 * r));
  model.observations.push_back("reads_absent");
  model.viewpoints = hemisphere_directions(viewpoints, 10 * pi / 180);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  for (int x = 0; x < viewpoints; ++x) {
    const double azimuth = std::atan2(model.viewpoints[x].y(), model.viewpoints[x].x());
    for (int m = 0; m < 7; ++m) {
      std::vector<double> row(7, 0.02);
      if (m == 6) {
        row[6] = 0.6;
      } else {
        const double handle_side = std::cos(azimuth - m * pi / 3);  // 1: facing the handle, −1: behind it
        const double sharp = 0.5 + 0.4 * (handle_side + 1) / 2;
        row[m] += sharp;
        row[(m + 3) % 6] += 0.95 - sharp;  // the yaw half a turn away looks alike from behind
        row[6] += 0.1;
      }
      double sum = 0;
      for (double& p : row) sum += p *= jitter(rng);
      for (const double p : row) model.likelihood.push_back(p / sum);
    }
  }
  model.check();
  return model;
}

// On 24 of the 42 viewpoints, with half the default beliefs, to keep the test short: the full problem is checked
// the same way by `vantage classify solve` (bench/classify_bench.sh: bench/results/classify/table.md).
TEST(PomdpSolver, PredictsTheMeanCostOfItsEpisodesWithinThreePercent) {
  const ClassificationModel model = mug_like_model(3, 24);
  SolverReport report;
  SolverOptions solver;
  solver.beliefs_per_viewpoint = 400;
  const Policy policy = solve(model, solver, &report);
  EXPECT_LE(report.start_lower, report.start_upper + 1e-9);
  std::cout << "solved in " << report.seconds << " s (upper bound " << report.upper_bound_seconds << " s, "
            << report.iterations << " iterations; lower bound " << report.lower_bound_sweeps << " sweeps), "
            << report.alpha_vectors << " alpha-vectors, bounds at the start " << report.start_lower << " .. "
            << report.start_upper << "\n";
  std::mt19937_64 rng(11);
  StrategyOptions options;
  const int start = 5, episodes = 10000;
  double mean = 0;
  for (int e = 0; e < episodes; ++e) {
    const int truth = e % 7;
    const auto measure = [&](int v) { return simulated_observation(model, v, truth, rng); };
    mean += run_episode(Strategy::nvp, model, &policy, start, truth, measure, options, rng, false).total_cost /
            episodes;
  }
  const double predicted = policy.value(start, uniform_belief(7));
  std::cout << "predicted " << predicted << ", simulated " << mean << "\n";
  EXPECT_NEAR(mean, predicted, 0.03 * predicted) << "the policy predicts " << predicted << ", its episodes cost "
                                                 << mean;
  EXPECT_LE(policy.lower_bound(start, uniform_belief(7)), mean * 1.01);
}

TEST(ViewStrategies, TheBaselinesStopAtTheStoppingProbabilityAndNeverRevisit) {
  const ClassificationModel model = mug_like_model(4);
  std::mt19937_64 rng(2);
  StrategyOptions options;
  for (const Strategy strategy : {Strategy::greedy_mi, Strategy::random}) {
    for (int e = 0; e < 50; ++e) {
      const int truth = e % 7;
      const auto measure = [&](int v) { return simulated_observation(model, v, truth, rng); };
      const auto record = run_episode(strategy, model, nullptr, e % 42, truth, measure, options, rng);
      std::vector<int> path = record.path;
      std::sort(path.begin(), path.end());
      EXPECT_EQ(std::adjacent_find(path.begin(), path.end()), path.end()) << to_string(strategy) << " revisited";
      // Every belief before the last is below the stopping probability; the last reaches it (or the views ran out).
      for (std::size_t i = 1; i + 1 < record.beliefs.size(); ++i) EXPECT_LT(record.beliefs[i].maxCoeff(), 0.6);
      if (record.measurements < 42) {
        EXPECT_GE(record.beliefs.back().maxCoeff(), 0.6);
      }
    }
  }
  const auto measure = [&](int v) { return simulated_observation(model, v, 0, rng); };
  EXPECT_EQ(run_episode(Strategy::static_view, model, nullptr, 3, 0, measure, options, rng).measurements, 1);
  EXPECT_THROW(strategy_from_string("greedy"), std::invalid_argument);
}

TEST(ClassificationModel, WritesPomdpxWithEveryTableAnOutsideSolverNeeds) {
  const auto model = trap_model();
  std::ostringstream out;
  write_pomdpx(model, 0, out);
  const std::string xml = out.str();
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = xml.find(what); at != std::string::npos; at = xml.find(what, at + 1)) ++n;
    return n;
  };
  // 7 viewpoints + done; 7 moves + 2 decisions; observation rows per viewpoint × hypothesis + the done row.
  EXPECT_EQ(count("<Entry>"), 2u /*initial*/ + 1u /*identity*/ + 9u * 8u /*view_1*/ + 7u * 2u + 1u /*obs*/ +
                                  7u * (7u + 2u * 2u) + 1u /*reward*/);
  EXPECT_NE(xml.find("<ValueTable>-75</ValueTable>"), std::string::npos);
  // In "done" the detector says z0 whatever the hypothesis: one row of Z numbers for every hypothesis (`*`).
  EXPECT_NE(xml.find("<Entry><Instance>done * -</Instance><ProbTable>1 0</ProbTable></Entry>"), std::string::npos);
  EXPECT_NE(xml.find("</pomdpx>"), std::string::npos);
}

}  // namespace
}  // namespace vantage::planners::active_classification
