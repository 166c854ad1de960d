// The NEWUOA wrapper of paper 001's planner on functions whose minimum is known in closed form, through the
// batched (concurrent) path the planner uses.
#include "planners/nbv_modelling/batched_newuoa.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace vantage::planners::nbv_modelling {
namespace {

// f = Σ w_i (x_i − c_i)² + 3: minimum 3 at c.
const std::vector<double> kCentre{0.3, -0.2, 1.1, 0.5, -0.7, 0.05};
double shifted_quadratic(const std::vector<double>& x) {
  double f = 3;
  for (std::size_t i = 0; i < x.size(); ++i) f += double(i + 1) * (x[i] - kCentre[i]) * (x[i] - kCentre[i]);
  return f;
}

// Rosenbrock in 6-D: minimum 0 at (1, …, 1).
double rosenbrock(const std::vector<double>& x) {
  double f = 0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i)
    f += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
  return f;
}

BatchObjective batched(double (*f)(const std::vector<double>&), std::vector<std::size_t>* sizes = nullptr) {
  return [f, sizes](const std::vector<std::vector<double>>& points) {
    if (sizes) sizes->push_back(points.size());
    std::vector<double> values;
    for (const auto& x : points) values.push_back(f(x));
    return values;
  };
}

TEST(NbvNewuoa, FindsTheCentreOfAShiftedQuadraticFromEveryStartInBatches) {
  const std::vector<std::vector<double>> starts{
      {0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1}, {-0.5, 0.4, 0.8, 0, -1, 0.3}, {0.3, -0.2, 1.0, 0.6, -0.6, 0.0}};
  NewuoaOptions options;
  options.rho_beg = 0.5;
  options.rho_end = 1e-7;
  options.max_evaluations = 2000;
  std::vector<std::size_t> sizes;
  BatchStatistics stats;
  const auto results = minimise_from_starts(starts, batched(shifted_quadratic, &sizes), options, &stats);
  ASSERT_EQ(results.size(), starts.size());
  int evaluations = 0;
  for (const StartResult& r : results) {
    for (std::size_t i = 0; i < kCentre.size(); ++i) EXPECT_NEAR(r.x[i], kCentre[i], 1e-5);
    EXPECT_NEAR(r.f, 3.0, 1e-9);
    EXPECT_NEAR(shifted_quadratic(r.x), r.f, 1e-12);  // the reported value is the value at the reported point
    EXPECT_LE(r.f, r.f_start);
    EXPECT_GE(r.runs.size(), 1u);
    EXPECT_LE(int(r.runs.size()), options.restart_cap);
    evaluations += r.evaluations;
  }
  // The barrier: the first round holds every start's own evaluation, and no round holds more than one per start.
  ASSERT_FALSE(sizes.empty());
  EXPECT_EQ(sizes.front(), starts.size());
  EXPECT_EQ(stats.widest_batch, int(starts.size()));
  EXPECT_EQ(stats.evaluations, evaluations);
  EXPECT_LT(stats.batches, evaluations);  // evaluations really were grouped
}

TEST(NbvNewuoa, SolvesRosenbrockIn6D) {
  NewuoaOptions options;
  options.rho_beg = 0.5;
  options.rho_end = 1e-8;
  options.max_evaluations = 20000;
  options.restart_cap = 5;
  const auto results = minimise_from_starts({{0, 0, 0, 0, 0, 0}, {1.2, 1.2, 1.2, 1.2, 1.2, 1.2}},
                                            batched(rosenbrock), options);
  for (const StartResult& r : results) {
    for (double xi : r.x) EXPECT_NEAR(xi, 1.0, 1e-4);
    EXPECT_LT(r.f, 1e-8);
  }
}

TEST(NbvNewuoa, BatchingDoesNotChangeTheResults) {
  const std::vector<std::vector<double>> starts{{0, 0, 0, 0, 0, 0}, {0.9, 0.8, 0.7, 1.3, 1.1, 1.0}, {2, 0, 2, 0, 2, 0}};
  NewuoaOptions options;
  options.rho_beg = 0.3;
  options.rho_end = 1e-4;
  options.max_evaluations = 400;
  const auto together = minimise_from_starts(starts, batched(rosenbrock), options);
  options.concurrent = false;
  const auto alone = minimise_from_starts(starts, batched(rosenbrock), options);
  for (std::size_t i = 0; i < starts.size(); ++i) {
    EXPECT_EQ(together[i].x, alone[i].x);
    EXPECT_EQ(together[i].evaluations, alone[i].evaluations);
  }
}

TEST(NbvNewuoa, AFailingObjectiveStopsEveryStartAndReachesTheCaller) {
  int calls = 0;
  const BatchObjective failing = [&](const std::vector<std::vector<double>>& points) {
    if (++calls == 5) throw std::runtime_error("engine failed");
    return std::vector<double>(points.size(), 1.0);
  };
  EXPECT_THROW(minimise_from_starts({{0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1}}, failing, {}), std::runtime_error);
}

}  // namespace
}  // namespace vantage::planners::nbv_modelling
