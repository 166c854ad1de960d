#include "planners/nbv_modelling/batched_newuoa.h"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vantage::planners::nbv_modelling {

namespace {

using Clock = std::chrono::steady_clock;

// The batching barrier between the optimisation threads and the coordinator (see batched_newuoa.h).
class BatchGate {
 public:
  explicit BatchGate(std::size_t workers)
      : pending_(workers), requested_(workers, 0), answered_(workers, 0), values_(workers, 0), active_(int(workers)) {}

  // Called by worker `i`; blocks until the coordinator has evaluated the batch holding x.
  double evaluate(std::size_t i, const std::vector<double>& x) {
    std::unique_lock lock(mutex_);
    if (aborted_) throw std::runtime_error("batch objective failed");
    pending_[i] = x;
    requested_[i] = 1;
    ++waiting_;
    coordinator_.notify_one();
    workers_.wait(lock, [&] { return answered_[i] != 0 || aborted_; });
    if (aborted_) throw std::runtime_error("batch objective failed");
    answered_[i] = 0;
    return values_[i];
  }

  void finish() {
    std::lock_guard lock(mutex_);
    --active_;
    coordinator_.notify_one();
  }

  // Runs on the caller's thread until every worker has finished.
  void coordinate(const BatchObjective& objective, BatchStatistics& statistics) {
    std::vector<std::size_t> who;
    std::vector<std::vector<double>> points;
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        coordinator_.wait(lock, [&] { return waiting_ == active_; });
        if (active_ == 0) return;
        who.clear();
        points.clear();
        for (std::size_t i = 0; i < requested_.size(); ++i)
          if (requested_[i]) {
            requested_[i] = 0;
            who.push_back(i);
            points.push_back(pending_[i]);
          }
        waiting_ = 0;
      }
      std::vector<double> values;
      try {
        values = objective(points);
        if (values.size() != points.size()) throw std::logic_error("batch objective returned a wrong count");
      } catch (...) {
        std::lock_guard lock(mutex_);
        failure_ = std::current_exception();
        aborted_ = true;
        // The waiting workers wake and throw; the others throw at their next evaluation. None needs the
        // coordinator any more, so it can return and let the caller join them.
        workers_.notify_all();
        return;
      }
      ++statistics.batches;
      statistics.evaluations += int(points.size());
      statistics.widest_batch = std::max(statistics.widest_batch, int(points.size()));
      std::lock_guard lock(mutex_);
      for (std::size_t k = 0; k < who.size(); ++k) {
        values_[who[k]] = values[k];
        answered_[who[k]] = 1;
      }
      workers_.notify_all();
    }
  }

  std::exception_ptr failure() const { return failure_; }

 private:
  std::mutex mutex_;
  std::condition_variable workers_, coordinator_;
  std::vector<std::vector<double>> pending_;
  std::vector<char> requested_, answered_;
  std::vector<double> values_;
  int active_ = 0, waiting_ = 0;
  bool aborted_ = false;
  std::exception_ptr failure_;
};

struct CallbackData {
  const std::function<double(const std::vector<double>&)>* evaluate = nullptr;
  int evaluations = 0;
  Clock::time_point first, last;
  double best_f = 0;
  std::vector<double> best_x;
};

double nlopt_callback(const std::vector<double>& x, std::vector<double>& /*gradient*/, void* data) {
  auto& d = *static_cast<CallbackData*>(data);
  if (d.evaluations == 0) d.first = Clock::now();
  const double f = (*d.evaluate)(x);
  d.last = Clock::now();
  if (d.evaluations == 0 || f < d.best_f) {
    d.best_f = f;
    d.best_x = x;
  }
  ++d.evaluations;
  return f;
}

// One start: NEWUOA, then restarts from the optimum while it improves (see batched_newuoa.h).
StartResult optimise_start(const std::vector<double>& start, const std::function<double(const std::vector<double>&)>& f,
                           const NewuoaOptions& options) {
  StartResult result;
  result.start = start;
  result.x = start;
  result.f_start = result.f = f(start);
  result.evaluations = 1;
  const unsigned n = unsigned(start.size());
  for (int run = 0; run < options.restart_cap; ++run) {
    nlopt::opt opt(nlopt::LN_NEWUOA, n);
    CallbackData data;
    data.evaluate = &f;
    opt.set_min_objective(nlopt_callback, &data);
    opt.set_initial_step(options.rho_beg);
    opt.set_xtol_abs(options.rho_end);
    opt.set_maxeval(options.max_evaluations);
    std::vector<double> x = result.x;
    double fx = result.f;
    NewuoaRun record;
    try {
      record.result = int(opt.optimize(x, fx));
    } catch (const nlopt::roundoff_limited&) {
      // NEWUOA gave up on rounding errors; its best point so far is still a valid result.
      record.result = int(nlopt::ROUNDOFF_LIMITED);
    }
    if (data.evaluations > 0 && data.best_f < fx) {  // keep the best point NEWUOA actually evaluated
      fx = data.best_f;
      x = data.best_x;
    }
    record.evaluations = data.evaluations;
    record.seconds = data.evaluations > 0 ? std::chrono::duration<double>(data.last - data.first).count() : 0;
    record.f = fx;
    result.runs.push_back(record);
    result.evaluations += data.evaluations;
    if (!(fx < result.f)) break;  // the optimum is not better than where this run started
    result.x = x;
    result.f = fx;
  }
  return result;
}

}  // namespace

std::vector<StartResult> minimise_from_starts(const std::vector<std::vector<double>>& starts,
                                              const BatchObjective& objective, const NewuoaOptions& options,
                                              BatchStatistics* statistics) {
  BatchStatistics local;
  BatchStatistics& stats = statistics ? *statistics : local;
  stats = {};
  const auto started = Clock::now();
  std::vector<StartResult> results(starts.size());
  if (!options.concurrent || starts.size() <= 1) {
    const std::function<double(const std::vector<double>&)> one = [&](const std::vector<double>& x) {
      const std::vector<double> values = objective({x});
      ++stats.batches;
      ++stats.evaluations;
      stats.widest_batch = std::max(stats.widest_batch, 1);
      return values.at(0);
    };
    for (std::size_t i = 0; i < starts.size(); ++i) results[i] = optimise_start(starts[i], one, options);
    stats.seconds = std::chrono::duration<double>(Clock::now() - started).count();
    return results;
  }

  BatchGate gate(starts.size());
  std::vector<std::exception_ptr> errors(starts.size());
  std::vector<std::thread> threads;
  threads.reserve(starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i)
    threads.emplace_back([&, i] {
      const std::function<double(const std::vector<double>&)> f = [&](const std::vector<double>& x) {
        return gate.evaluate(i, x);
      };
      try {
        results[i] = optimise_start(starts[i], f, options);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      gate.finish();
    });
  gate.coordinate(objective, stats);
  for (std::thread& t : threads) t.join();
  stats.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  if (gate.failure()) std::rethrow_exception(gate.failure());
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace vantage::planners::nbv_modelling
