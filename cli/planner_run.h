// What the planner commands (search, model) share around their episode: the run record (run.json) filled the
// same way, from the planner, the episode's end and verdict, the backend and the declared parameters.
#pragma once

#include "cli/common.h"
#include "planners/episode.h"
#include "planners/parameters.h"
#include "planners/run_record.h"

#include <string>

namespace vantage::cli {

// The common fields; the command adds its own outcome fields and views.
planners::RunRecord planner_run_record(const std::string& command, const planners::ViewPlanner& planner,
                                       const planners::EpisodeResult& result, const BackendChoice& backend,
                                       Evaluator& rater, const planners::ParameterSet& declared,
                                       nlohmann::json inputs, std::uint64_t seed, const std::string& started_utc,
                                       double wall_s);
// --robot-driver: the robot an episode drives behind the driver COMMAND, or an empty factory (the simulated robot)
// when `command` is empty. `robot` must outlive the factory.
planners::RobotFactory robot_driver_factory(const std::string& command, const robots::RobotDescription& robot,
                                            int stereo_stride);

// run.json's text, naming the GL renderer when the backend is a GL one.
std::string run_json_text(const planners::RunRecord& record, const BackendChoice& backend, Evaluator& rater);

}  // namespace vantage::cli
