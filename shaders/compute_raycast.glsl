#version 450 core
// Ray casting over the bricked voxel grid (egl-compute backend, engine/backends/egl_compute_backend.cpp): one
// thread per pixel ray, one work group per 8×8 pixel tile, gl_WorkGroupID.z = the view within the batch.
//
// The grid and the walk over it (the reference's traversal and tie rule) are voxel_grid_walk.glsl's.
//
// Defines set by the backend: LANDMARK_SLOTS (size of the per-group landmark histogram in shared memory; 0 sends
// landmark pixels straight to the global counters, for worlds with very many ids), RENDER (write per-pixel
// results for one view instead of counting).

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

#include "voxel_grid_walk.glsl"

// Per view, in voxel units: camera-frame axes divided by the resolution, the start voxel and the eye's offset in it.
struct View {
  vec4 axis_x;  // pose.linear().col(0) / resolution
  vec4 axis_y;
  vec4 axis_z;
  ivec4 start;   // the voxel holding the optical centre
  vec4 offset;   // (eye − world origin) / resolution − start, in [0, 1)
};

layout(std430, binding = 2) readonly buffer Views { View views[]; };
layout(std430, binding = 3) readonly buffer LandmarkIndex { uint landmark_index[]; };  // id → dense index
layout(std430, binding = 4) buffer Counts { uint counts[]; };  // per view: 5 classes, then one per landmark index
#ifdef RENDER
layout(std430, binding = 5) writeonly buffer Pixels { uvec2 pixels[]; };  // (class | id << 8, float bits of t)
#endif
// A distorted camera's pixel rays (x, y) of the direction (x, y, 1), row-major, inverted through the lens on the
// host (engine/camera.h); a pinhole's come from the intrinsics.
layout(std430, binding = 6) readonly buffer PixelRays { vec2 pixel_rays[]; };

uniform ivec2 image_size;
uniform vec4 intrinsics;  // fx, fy, cx, cy
uniform vec4 limits;      // near, far, min_range, max_range
uniform uint counts_stride;
uniform uint distorted;  // 1: the rays come from pixel_rays

ivec3 g_k;  // crossings made along each axis

// The first free/non-free boundary at t in [near, far]; returns false for background.
bool first_surface(View view, vec3 d, out float t_hit, out uint cell_hit) {
  ivec3 start = view.start.xyz;
  start_walk(d, view.offset.xyz);
  g_k = ivec3(0);
  ivec3 v = start;
  uint entry = brick_entry(v);
  uint current = cell_in(entry, v);
  vec3 t_next = vec3(crossing_t(0, 0), crossing_t(1, 0), crossing_t(2, 0));
  for (;;) {
    if ((entry & kDense) == 0u) v = jump_across_uniform_brick(start, v, g_k, t_next);
    // The axis of the next crossing, lowest axis on ties, as lane masks: dynamic indexing of vectors costs
    // scratch memory on most compilers.
    bool on_x = t_next.x <= t_next.y && t_next.x <= t_next.z;
    bool on_y = !on_x && t_next.y <= t_next.z;
    bvec3 lane = bvec3(on_x, on_y, !on_x && !on_y);
    float t = on_x ? t_next.x : (on_y ? t_next.y : t_next.z);
    if (t > limits.y) return false;
    v += g_step * ivec3(lane);
    if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, world_dims))) return false;  // leaves the world
    g_k += ivec3(lane);
    t_next = mix(t_next, (vec3(g_k) + g_off) / g_speed, lane);
    entry = brick_entry(v);
    uint next = cell_in(entry, v);
    if (is_free(current) != is_free(next) && t >= limits.x) {
      t_hit = t;
      cell_hit = is_free(current) ? next : current;
      return true;
    }
    current = next;
  }
}

// Pixel classes as engine/evaluator.h: 0 background, 1 unknown, 2 occupied, 3 landmark, 4 out of range.
uint classify(bool hit, float range, uint cell) {
  if (!hit) return 0u;
  if (range < limits.z || range > limits.w) return 4u;
  uint label = cell & 3u;
  return label == 2u ? 1u : (label == 1u ? 2u : (label == 3u ? 3u : 0u));
}

#if !defined(RENDER) && LANDMARK_SLOTS > 0
shared uint histogram[5 + LANDMARK_SLOTS];
#elif !defined(RENDER)
shared uint histogram[5];
#endif

void main() {
  uint view_index = gl_WorkGroupID.z;
  ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
  bool inside = pixel.x < image_size.x && pixel.y < image_size.y;
#ifndef RENDER
  const uint bins = uint(histogram.length());
  for (uint s = gl_LocalInvocationIndex; s < bins; s += 64u) histogram[s] = 0u;
  barrier();
#endif
  if (inside) {
    View view = views[view_index];
    vec2 c = distorted != 0u ? pixel_rays[pixel.y * image_size.x + pixel.x] : (vec2(pixel) - intrinsics.zw) / intrinsics.xy;
    vec3 d = view.axis_x.xyz * c.x + view.axis_y.xyz * c.y + view.axis_z.xyz;
    float t = kInfinity;
    uint cell = 0u;
    bool hit = first_surface(view, d, t, cell);
    uint cls = classify(hit, t * length(vec3(c, 1.0)), cell);
#ifdef RENDER
    pixels[pixel.y * image_size.x + pixel.x] = uvec2(cls | (cls == 3u ? (cell >> 2) << 8 : 0u), floatBitsToUint(t));
#else
    atomicAdd(histogram[cls], 1u);
    if (cls == 3u) {
      uint index = landmark_index[cell >> 2];
#if LANDMARK_SLOTS > 0
      atomicAdd(histogram[5u + index], 1u);
#else
      atomicAdd(counts[view_index * counts_stride + 5u + index], 1u);
#endif
    }
#endif
  }
#ifndef RENDER
  barrier();
  for (uint s = gl_LocalInvocationIndex; s < bins; s += 64u)
    if (histogram[s] != 0u) atomicAdd(counts[view_index * counts_stride + s], histogram[s]);
#endif
}
