#version 450 core
// Visibility of volumetric candidates (GlSegmentVisibility in engine/backends/gl_voxel_grid.cpp, used by the
// egl-compute and egl backends): one thread per candidate voxel of one view. The rule and the walk are
// vantage::centre_visible's (engine/segment_visibility.h), test for test: the candidate is visible when the
// segment from the eye, rounded to 1/1024 of a voxel, to the candidate's centre passes through the interior of no
// solid (occupied or landmark) voxel other than the candidate; touching a face, edge or corner does not block.
//
// Everything is in integer lattice units (1024 per voxel edge), so the walk is exact: a crossing along axis a
// comes at t = distance[a] / length[a], and two crossings are ordered by comparing the 64-bit products
// distance[a]·length[b] and distance[b]·length[a] (umulExtended; both below 2^62 for the world's 2^20 voxels per
// axis at most). Unlike the CPU walk it steps voxel by voxel through uniform bricks (reading the brick table once
// per brick) and starts at the eye (VolumetricCandidate::free_until is not passed): the jump would need 64-bit
// division, and the flags are the same either way. From voxel_grid_walk.glsl it uses only the grid accessors.

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

#include "voxel_grid_walk.glsl"

const int kEyeLattice = 1024;

layout(std430, binding = 6) readonly buffer Candidates { ivec4 candidates[]; };  // xyz: the candidate's voxel
layout(std430, binding = 7) writeonly buffer Visible { uint visible[]; };

uniform ivec3 eye_lattice;  // the eye in lattice units: round((eye − origin) / resolution · 1024), on the CPU
uniform uint candidate_count;

uint g_distance[3];
uint g_length[3];

// Whether the next crossing along axis a comes strictly before the next one along axis b.
bool before(int a, int b) {
  uint high_a, low_a, high_b, low_b;
  umulExtended(g_distance[a], g_length[b], high_a, low_a);
  umulExtended(g_distance[b], g_length[a], high_b, low_b);
  return high_a < high_b || (high_a == high_b && low_a < low_b);
}

// 1 visible, 0 hidden, 2 when the walk missed the target (cannot happen in exact arithmetic; the CPU throws).
uint visible_from_eye(ivec3 target) {
  ivec3 voxel, step;
  for (int a = 0; a < 3; ++a) {
    int d = target[a] * kEyeLattice + kEyeLattice / 2 - eye_lattice[a];
    step[a] = d > 0 ? 1 : (d < 0 ? -1 : 0);
    g_length[a] = uint(abs(d));
    // An eye on a boundary starts in the voxel on the segment's side (eye_lattice ≥ 0 inside the world).
    voxel[a] = eye_lattice[a] / kEyeLattice;
    if (d < 0 && eye_lattice[a] % kEyeLattice == 0) voxel[a] -= 1;
    g_distance[a] = uint(d > 0 ? (voxel[a] + 1) * kEyeLattice - eye_lattice[a] : eye_lattice[a] - voxel[a] * kEyeLattice);
  }
  // Each crossing brings one coordinate one voxel closer to the target's.
  int steps_left = abs(target.x - voxel.x) + abs(target.y - voxel.y) + abs(target.z - voxel.z) + 1;
  ivec3 brick = ivec3(-1);
  uint entry = 0u;
  while (any(notEqual(voxel, target))) {
    if (--steps_left < 0 || any(lessThan(voxel, ivec3(0))) || any(greaterThanEqual(voxel, world_dims))) return 2u;
    if (any(notEqual(voxel >> 3, brick))) {
      brick = voxel >> 3;
      entry = brick_entry(voxel);
    }
    if (is_solid(cell_in(entry, voxel))) return 0u;
    // The next crossing, and every axis crossing at the same t (an edge or a corner: a diagonal step).
    int first = -1;
    for (int a = 0; a < 3; ++a)
      if (step[a] != 0 && (first < 0 || before(a, first))) first = a;
    bvec3 tied;
    for (int a = 0; a < 3; ++a) tied[a] = step[a] != 0 && (a == first || !before(first, a));
    for (int a = 0; a < 3; ++a)
      if (tied[a]) {
        voxel[a] += step[a];
        g_distance[a] += uint(kEyeLattice);
      }
  }
  return 1u;
}

void main() {
  uint index = gl_GlobalInvocationID.x;
  if (index >= candidate_count) return;
  visible[index] = visible_from_eye(candidates[index].xyz);
}
