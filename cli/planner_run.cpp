#include "cli/planner_run.h"

#include "robots/driver_robot.h"

namespace vantage::cli {

planners::RunRecord planner_run_record(const std::string& command, const planners::ViewPlanner& planner,
                                       const planners::EpisodeResult& result, const BackendChoice& backend,
                                       Evaluator& rater, const planners::ParameterSet& declared,
                                       nlohmann::json inputs, std::uint64_t seed, const std::string& started_utc,
                                       double wall_s) {
  planners::RunRecord record;
  record.command = command;
  record.planner = planner.name();
  record.inputs = std::move(inputs);
  record.backend = {{"name", backend.name}, {"threads", backend.options.threads}, {"description", rater.description()}};
  record.parameters = declared.to_json();
  record.seed = seed;
  record.outcome = planner.outcome();
  record.outcome["end"] = planners::to_string(result.end);
  record.outcome["truth"] = result.truth;
  record.started_utc = started_utc;
  record.wall_s = wall_s;
  return record;
}

std::string run_json_text(const planners::RunRecord& record, const BackendChoice& backend, Evaluator& rater) {
  const std::string gl = backend_renders_through_gl(backend.name) ? rater.description() : "";
  return planners::run_json(record, gl).dump(2) + "\n";
}

planners::RobotFactory robot_driver_factory(const std::string& command, const robots::RobotDescription& robot,
                                            int stereo_stride) {
  if (command.empty()) return {};
  return [command, &robot, stereo_stride](const robots::HeadConfiguration& start) {
    return std::make_unique<robots::DriverRobot>(command, robot, start, stereo_stride);
  };
}

}  // namespace vantage::cli
