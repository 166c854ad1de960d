// The visibility rule of the volumetric counts and of point visibility, with one answer in exact arithmetic:
//
//   A voxel v is visible from the eye when the segment from the eye to v's centre passes through the interior of
//   no solid (occupied or landmark) voxel other than v. Touching a solid voxel's face, edge or corner does not
//   block. The eye is first rounded to the lattice of 1/kEyeLattice of a voxel edge (round to nearest, in the
//   world's voxel coordinates, computed once in double), so that every backend walks the same segment.
//
// With the eye on the lattice and v's centre on it too (half a voxel is kEyeLattice/2), the segment has integer
// endpoints and every test of the walk is a comparison of integer products: there is no rounding to decide an
// edge or a corner, and every backend computes the same flags. The walk here is the CPU implementation (the
// reference, embree and the egl backend's fallback); shaders/compute_visibility.glsl is the same walk, test for
// test, in 32-bit integers with 64-bit products.
#pragma once

#include "engine/view_counting.h"
#include "engine/world.h"

#include <cstdint>
#include <span>

namespace vantage {

// Subdivisions of a voxel edge on which the eye is placed. With the world's 2^20 voxels per axis at most, every
// coordinate and segment component is at most 2^30 lattice units, and every product the walk compares below 2^62.
inline constexpr std::int64_t kEyeLattice = 1024;

// A point in lattice units of a world: (point − origin) / resolution · kEyeLattice.
using LatticePoint = Eigen::Matrix<std::int64_t, 3, 1>;

// The eye in lattice units of `world`: round((eye − origin) / resolution · kEyeLattice) per axis. The eye must lie
// inside the world's bounds.
LatticePoint eye_on_lattice(const World& world, const Eigen::Vector3d& eye);

// True when the segment from `eye` (lattice units, inside the world) to the centre of `target` passes through the
// interior of no solid voxel other than `target`. `free_until` (units of 2^−kFreeUntilBits of the segment, from
// the eye): a part known to touch no solid voxel, which the walk then starts after (VolumetricCandidate).
bool centre_visible(const World& world, const LatticePoint& eye, const Eigen::Vector3i& target,
                    std::uint32_t free_until = 0);

// centre_visible for each candidate, seen from `eye` (metres, in a free voxel): the CPU form of a VisibilityTest
// (engine/view_counting.h).
void centre_visibility(const World& world, const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> candidates,
                       std::span<std::uint8_t> visible);

}  // namespace vantage
