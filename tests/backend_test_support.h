// Shared by the test files that run GL backends: where this machine cannot run a backend (no EGL display), the
// tests skip with the reason instead of failing.
#pragma once

#include "engine/evaluator.h"

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace vantage {

// make_evaluator, or nullptr with BackendUnavailable's message in `why`.
inline std::unique_ptr<Evaluator> evaluator_or_null(std::string_view name, const World& world,
                                                    const BackendOptions& options, std::string& why) {
  try {
    return make_evaluator(name, world, options);
  } catch (const BackendUnavailable& unavailable) {
    why = unavailable.what();
    return nullptr;
  }
}

// A factory of the named backend, for the simulations' EvaluatorFactory (planners/episode.h).
inline std::function<std::unique_ptr<Evaluator>(const World&)> backend_factory(const std::string& name) {
  return [name](const World& world) { return make_evaluator(name, world); };
}

}  // namespace vantage
