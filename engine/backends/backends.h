// Factories of the backends, behind make_evaluator (engine/evaluator.h). Each lives in its own file.
#pragma once

#include "engine/evaluator.h"

namespace vantage {

std::unique_ptr<Evaluator> make_reference_evaluator(const World& world, int threads);
std::unique_ptr<Evaluator> make_embree_evaluator(const World& world, int threads);

}  // namespace vantage
