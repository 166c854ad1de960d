// Shared by compute_raycast.glsl and compute_visibility.glsl (pulled in by `#include "voxel_grid_walk.glsl"`,
// which build_program expands from the embedded shaders): the bricked voxel grid in GPU buffers (both), and the
// float Amanatides–Woo walk over it for the pixel rays (compute_raycast.glsl only) (engine/voxel_walk.h) with the reference's tie rule (the lowest axis wins equal
// crossing parameters). Crossing k along an axis is always computed from scratch as (k + offset) / |d| rather
// than by accumulating t_delta, so the jump over a uniform brick lands on exactly the state that stepping voxel by
// voxel would reach, and float error does not grow along the ray.

const uint kDense = 0x80000000u;  // brick table entry: pool slot of a dense brick; otherwise the uniform cell
const float kInfinity = uintBitsToFloat(0x7f800000u);

layout(std430, binding = 0) readonly buffer BrickTable { uint bricks[]; };
layout(std430, binding = 1) readonly buffer BrickPool { uint pool[]; };  // 512 cells per dense brick

uniform ivec3 world_dims;
uniform ivec3 brick_dims;

// A cell is label | landmark_id << 2 (labels as engine/world.h: 0 free, 1 occupied, 2 unknown, 3 landmark).
uint brick_entry(ivec3 v) {
  ivec3 b = v >> 3;
  return bricks[(b.z * brick_dims.y + b.y) * brick_dims.x + b.x];
}
uint cell_in(uint entry, ivec3 v) {
  if ((entry & kDense) == 0u) return entry;
  ivec3 o = v & 7;
  return pool[(entry & ~kDense) * 512u + uint((o.z * 8 + o.y) * 8 + o.x)];
}
bool is_free(uint cell) { return (cell & 3u) == 0u; }
bool is_solid(uint cell) {
  uint label = cell & 3u;
  return label == 1u || label == 3u;
}

ivec3 g_step;
vec3 g_off;    // ray parameter (in units of 1/|d|) of the first crossing along each axis
vec3 g_speed;  // |d|: voxels per unit of t

// Sets up the walk of direction d (voxel units) from a start voxel with the eye at `offset` inside it.
void start_walk(vec3 d, vec3 offset) {
  for (int a = 0; a < 3; ++a) {
    g_step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
    g_speed[a] = abs(d[a]);
    // Axes the ray never crosses get an infinite offset, so (k + offset) / |d| is +inf in the vector form too.
    g_off[a] = d[a] > 0.0 ? 1.0 - offset[a] : (d[a] < 0.0 ? offset[a] : kInfinity);
  }
}

float crossing_t(int axis, int k) {
  return g_step[axis] == 0 ? kInfinity : (float(k) + g_off[axis]) / g_speed[axis];
}
// Whether crossing k along axis b comes before the crossing at (t, axis a) in the walk's order.
bool crossing_before(int b, int k, float t, int a) {
  float tb = crossing_t(b, k);
  return tb < t || (tb == t && b < a);
}

// In a uniform brick there is no boundary, so the walk standing at voxel v (k = crossings made along each axis
// since `start`) jumps to the brick's last voxel along the ray (the brick clipped to the world, so that leaving
// the world inside a brick that sticks out is still seen). Returns the new voxel; k and t_next follow it.
ivec3 jump_across_uniform_brick(ivec3 start, ivec3 v, inout ivec3 k, out vec3 t_next) {
  ivec3 lo = (v >> 3) << 3;
  ivec3 hi = min(lo + 8, world_dims) - 1;
  ivec3 exit_k;
  int exit_axis = -1;
  float exit_t = kInfinity;
  for (int a = 0; a < 3; ++a) {
    exit_k[a] = k[a] + (g_step[a] > 0 ? hi[a] - v[a] : v[a] - lo[a]);
    if (g_step[a] != 0 && (exit_axis < 0 || crossing_before(a, exit_k[a], exit_t, exit_axis))) {
      exit_axis = a;
      exit_t = crossing_t(a, exit_k[a]);
    }
  }
  for (int b = 0; b < 3; ++b) {
    if (g_step[b] == 0) continue;
    if (b == exit_axis) {
      k[b] = exit_k[b];
      continue;
    }
    // Crossings along b made before the exit crossing: estimated, then settled with the walk's own order.
    int kb = clamp(int(ceil(exit_t * g_speed[b] - g_off[b])), k[b], exit_k[b]);
    while (kb < exit_k[b] && crossing_before(b, kb, exit_t, exit_axis)) ++kb;
    while (kb > k[b] && !crossing_before(b, kb - 1, exit_t, exit_axis)) --kb;
    k[b] = kb;
  }
  t_next = vec3(crossing_t(0, k[0]), crossing_t(1, k[1]), crossing_t(2, k[2]));
  return start + g_step * k;
}
