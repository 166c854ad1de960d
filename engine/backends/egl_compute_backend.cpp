// PLACEHOLDER while the egl-compute backend is written (issue 3); replaced by its engineer.
#include "engine/backends/backends.h"

namespace vantage {

std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World&, int) {
  throw BackendUnavailable("the egl compute path is not built yet");
}

}  // namespace vantage
