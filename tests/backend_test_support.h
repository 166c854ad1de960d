// Shared by the test files that run GL backends: where this machine cannot run a backend (no EGL display), the
// tests skip with the reason instead of failing — unless VANTAGE_TESTS_REQUIRE_GL=1, which scripts/setup.sh sets
// for its test job because it has installed Mesa: a GL test that cannot run there is a broken set-up, and CI fails
// instead of passing on skips.
#pragma once

#include "engine/evaluator.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace vantage {

inline bool gl_tests_required() {
  const char* value = std::getenv("VANTAGE_TESTS_REQUIRE_GL");
  return value != nullptr && std::string_view(value) == "1";
}

// `VANTAGE_SKIP_UNAVAILABLE() << why;` in a test body or SetUp: a skip, or a fatal failure where GL is required.
#define VANTAGE_SKIP_UNAVAILABLE()                                                                              \
  return GTEST_MESSAGE_(::vantage::gl_tests_required()                                                        \
                            ? "Failed: VANTAGE_TESTS_REQUIRE_GL=1 and this backend cannot run"                 \
                            : "Skipped",                                                                      \
                        ::vantage::gl_tests_required() ? ::testing::TestPartResult::kFatalFailure              \
                                                       : ::testing::TestPartResult::kSkip)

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
