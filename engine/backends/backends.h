// Factories of the backends, behind make_evaluator (engine/evaluator.h). Each lives in its own file.
#pragma once

#include "engine/evaluator.h"

namespace vantage {

std::unique_ptr<Evaluator> make_reference_evaluator(const World& world, int threads);
std::unique_ptr<Evaluator> make_embree_evaluator(const World& world, int threads);
// OpenGL 4.5 through headless EGL (engine/backends/egl_*.cpp): rasterised merged faces, and compute-shader ray
// casting. The EGL device comes from VANTAGE_EGL_DEVICE when set; VANTAGE_REQUIRE_GPU=1 refuses software renderers.
std::unique_ptr<Evaluator> make_egl_raster_evaluator(const World& world, int threads);
std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World& world, int threads);

}  // namespace vantage
