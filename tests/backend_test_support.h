// Shared by the test files that run GL backends: where this machine cannot run a backend (no EGL display), the
// tests skip with the reason instead of failing.
#pragma once

#include "engine/evaluator.h"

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

}  // namespace vantage
