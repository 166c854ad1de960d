#version 450 core
// Visibility of volumetric candidates (GlSegmentVisibility in engine/backends/gl_voxel_grid.cpp, used by the
// egl-compute and egl backends): one thread per candidate voxel of one view. The candidate is visible when the
// segment from the optical centre to its centre crosses no solid (occupied or landmark) voxel before the
// candidate's own: vantage::centre_visible (engine/voxel_walk.h), whose loop this follows test for test.
//
// The walk is compute_raycast.glsl's: crossings recomputed from integer counts as (k + offset) / |d|, the lowest
// axis winning equal crossing parameters, and a uniform brick crossed in one jump to its last voxel along the ray
// (a uniform solid brick blocks at once; a uniform non-solid brick holding the candidate is crossed inside a
// convex box, so the candidate is visible). The direction is the candidate's centre minus the eye, in voxel units,
// computed in double on the CPU, so t = 1 at the centre.

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

#include "voxel_grid_walk.glsl"

// As centre_visible's guard (exit_t > 1 + 1e-9), widened to float: the walk cannot pass the candidate in exact
// arithmetic, so the guard only catches rounding.
const float kEndSlack = 1e-5;

struct Candidate {
  vec4 direction;  // xyz: (centre − eye) / resolution
  ivec4 voxel;     // xyz: the candidate's voxel
};

layout(std430, binding = 6) readonly buffer Candidates { Candidate candidates[]; };
layout(std430, binding = 7) writeonly buffer Visible { uint visible[]; };

uniform ivec3 eye_start;   // the voxel holding the optical centre (as VoxelWalk: floor, clamped into the world)
uniform vec3 eye_offset;   // (eye − world origin) / resolution − eye_start
uniform uint candidate_count;

bool visible_along(vec3 d, ivec3 target) {
  start_walk(d, eye_offset);
  ivec3 k3 = ivec3(0);
  ivec3 v = eye_start;
  vec3 t_next = vec3(crossing_t(0, 0), crossing_t(1, 0), crossing_t(2, 0));
  // Every step moves one voxel along one axis: a walk longer than the world's three edges has gone wrong.
  int steps_left = world_dims.x + world_dims.y + world_dims.z + 3;
  for (; steps_left > 0; --steps_left) {
    if (all(equal(v, target))) return true;
    uint entry = brick_entry(v);
    if ((entry & kDense) == 0u) {
      if (is_solid(entry)) return false;
      if (all(equal(v >> 3, target >> 3))) return true;
      v = jump_across_uniform_brick(eye_start, v, k3, t_next);
      // v is still inside the uniform non-solid brick, which does not hold the candidate: step on.
    } else if (is_solid(cell_in(entry, v))) {
      return false;
    }
    bool on_x = t_next.x <= t_next.y && t_next.x <= t_next.z;
    bool on_y = !on_x && t_next.y <= t_next.z;
    bvec3 lane = bvec3(on_x, on_y, !on_x && !on_y);
    float t = on_x ? t_next.x : (on_y ? t_next.y : t_next.z);
    if (t > 1.0 + kEndSlack) return true;
    v += g_step * ivec3(lane);
    if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, world_dims))) return true;
    k3 += ivec3(lane);
    t_next = mix(t_next, (vec3(k3) + g_off) / g_speed, lane);
  }
  return true;
}

void main() {
  uint index = gl_GlobalInvocationID.x;
  if (index >= candidate_count) return;
  Candidate candidate = candidates[index];
  visible[index] = visible_along(candidate.direction.xyz, candidate.voxel.xyz) ? 1u : 0u;
}
