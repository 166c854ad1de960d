// A window onto the GPU visibility test of the egl-compute backend (shaders/compute_visibility.glsl), for tests
// that compare its flags candidate by candidate with vantage::centre_visible (engine/segment_visibility.h).
#pragma once

#include "engine/evaluator.h"
#include "engine/view_counting.h"

#include <cstdint>
#include <span>
#include <vector>

namespace vantage {

// 1 where the segment from `eye` (in a free voxel of the evaluator's world) to the candidate's centre passes
// through the interior of no solid voxel other than the candidate (the rule of centre_visible), else 0; candidates
// may lie anywhere in the world. Picks up world changes like evaluate(). Throws std::invalid_argument when `egl_compute` is not an egl-compute evaluator.
std::vector<std::uint8_t> gpu_centre_visibility(Evaluator& egl_compute, const Eigen::Vector3d& eye,
                                                std::span<const VolumetricCandidate> candidates);

}  // namespace vantage
