// Factories of the backends, behind make_evaluator (engine/evaluator.h), which validates the options first and
// finds the factory by name in one table (engine/backends/registry.cpp). Each backend lives in its own file.
#pragma once

#include "engine/evaluator.h"

namespace vantage {

std::unique_ptr<Evaluator> make_reference_evaluator(const World& world, const BackendOptions& options);
std::unique_ptr<Evaluator> make_embree_evaluator(const World& world, const BackendOptions& options);
// OpenGL 4.5 through headless EGL (engine/backends/egl_*.cpp): rasterised merged faces, and compute-shader ray
// casting, on the EGL device options.egl_device (any, when unset); options.require_gpu refuses software renderers.
std::unique_ptr<Evaluator> make_egl_raster_evaluator(const World& world, const BackendOptions& options);
std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World& world, const BackendOptions& options);

}  // namespace vantage
