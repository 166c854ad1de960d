// PLACEHOLDER while the egl-raster backend is written (issue 3); replaced by its engineer.
#include "engine/backends/backends.h"

namespace vantage {

std::unique_ptr<Evaluator> make_egl_raster_evaluator(const World&, int) {
  throw BackendUnavailable("the egl raster path is not built yet");
}

}  // namespace vantage
