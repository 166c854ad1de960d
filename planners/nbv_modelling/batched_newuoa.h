// NEWUOA (NLopt's LN_NEWUOA) from several starts at once, with every start's evaluations gathered into batches.
//
// NLopt's API is sequential: an optimisation asks for one f(x) at a time and waits for it. The engine, though,
// is fastest when it gets many poses in one evaluate() call (its backends spread poses over cores or a GPU). So
// each start's optimisation runs in its own thread, and its objective callback only posts x and waits; one
// coordinating thread (the caller's) waits until every still-running optimisation has posted (a batching
// barrier), hands the whole set to the batch objective in one call, and wakes the optimisations with their
// values. A round therefore holds one evaluation per running start, and the engine sees batches as wide as the
// number of starts still running. NEWUOA's trajectory does not depend on the batching: each optimisation gets
// exactly the values it asked for, so the results equal those of running the starts one after another.
//
// Per start: NEWUOA from the start; while the optimum is better than the point it started from and the restart
// cap allows, NEWUOA again from the optimum (paper 001, "NEWUOA is run again by using the result configuration
// as a new starting pose").
//
// LN_NEWUOA rather than LN_NEWUOA_BOUND: the paper's constraints are penalties inside f_e, so the problem is
// unconstrained, as NEWUOA was designed for. NLopt takes ρ_beg as the initial step and ρ_end as xtol_abs (its
// NEWUOA stops when the trust region shrinks to max(xtol_rel·ρ_beg, xtol_abs); xtol_rel is left at 0).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace vantage::planners::nbv_modelling {

struct NewuoaOptions {
  double rho_beg = 0.1, rho_end = 0.005;
  int max_evaluations = 300;  // per NEWUOA run
  int restart_cap = 3;        // NEWUOA runs per start
  bool concurrent = true;     // false: the starts one after another, batches of one
};

// Values of f for each point of the batch, in order.
using BatchObjective = std::function<std::vector<double>(const std::vector<std::vector<double>>& points)>;

struct NewuoaRun {  // one NEWUOA call
  int evaluations = 0;
  double seconds = 0;  // wall time from its first to its last evaluation (waits for the batch partners included)
  double f = 0;
  int result = 0;  // nlopt::result
};

struct StartResult {
  std::vector<double> start, x;
  double f_start = 0, f = 0;
  int evaluations = 0;  // the start's own evaluation included
  std::vector<NewuoaRun> runs;
};

struct BatchStatistics {
  int batches = 0, evaluations = 0, widest_batch = 0;
  double seconds = 0;  // wall time of the whole minimisation
};

// Throws what the batch objective throws (after stopping every optimisation).
std::vector<StartResult> minimise_from_starts(const std::vector<std::vector<double>>& starts,
                                              const BatchObjective& objective, const NewuoaOptions& options,
                                              BatchStatistics* statistics = nullptr);

}  // namespace vantage::planners::nbv_modelling
