// run.json: the record every planner run writes beside its CSV, in one format (vantage-run/1) that a statistics
// step merges over many runs (bench/aggregate_runs.py), as OMPL's benchmark logs feed Planner Arena: the
// version and git revision, the machine, the backend, every parameter, the seed, the outcome (the planner's own
// account and the truth's verdict) and per-view records with their timings.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace vantage::planners {

struct RunRecord {
  std::string command, planner;
  nlohmann::json inputs = nlohmann::json::object();      // file names the run read
  nlohmann::json backend = nlohmann::json::object();     // name, threads, description
  nlohmann::json parameters = nlohmann::json::object();  // ParameterSet::to_json()
  std::uint64_t seed = 0;
  nlohmann::json outcome = nlohmann::json::object();
  nlohmann::json views = nlohmann::json::array();
  std::string started_utc;
  double wall_s = 0;
};

// The machine: CPU model and hardware threads.
nlohmann::json machine_description();
// The current time as 2026-12-15T01:02:03Z.
std::string utc_now();
// The whole document, with format, version, git revision (when the build knew it) and machine; `gl_renderer`
// is the GL backend's description, or "" for the CPU backends.
nlohmann::json run_json(const RunRecord& record, const std::string& gl_renderer);

}  // namespace vantage::planners
