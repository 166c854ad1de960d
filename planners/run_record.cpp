#include "planners/run_record.h"

#include "engine/library_versions.h"
#include "git_revision.h"  // generated at every build (cmake/GitRevision.cmake)

#include <chrono>
#include <ctime>
#include <thread>

namespace vantage::planners {

nlohmann::json machine_description() {
  return {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}};
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

nlohmann::json run_json(const RunRecord& r, const std::string& gl_renderer) {
  nlohmann::json machine = machine_description();
  machine["gl_renderer"] = gl_renderer.empty() ? nlohmann::json(nullptr) : nlohmann::json(gl_renderer);
  const std::string revision = VANTAGE_GIT_REVISION;
  return {{"format", "vantage-run/1"},
          {"command", r.command},
          {"planner", r.planner},
          {"version", VANTAGE_VERSION},
          {"git_revision", revision.empty() ? nlohmann::json(nullptr) : nlohmann::json(revision)},
          {"machine", machine},
          {"backend", r.backend},
          {"inputs", r.inputs},
          {"seed", r.seed},
          {"parameters", r.parameters},
          {"outcome", r.outcome},
          {"views", r.views},
          {"started_utc", r.started_utc},
          {"wall_s", r.wall_s}};
}

}  // namespace vantage::planners
