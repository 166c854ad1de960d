#version 450 core
// Per-view histograms of an atlas of label images: pixel classes and per-landmark pixels. A work group counts a
// band of ROWS rows of one view: each invocation keeps its class counts in registers and adds them to shared
// memory once, landmark pixels go to shared per-id bins, and the group adds its non-zero bins to the view's counts
// with one global atomic each. Per-pixel shared atomics would serialise on software renderers (llvmpipe), and
// per-pixel global atomics everywhere. Worlds with more landmark ids than SHARED_SLOTS allows use the
// GLOBAL_HISTOGRAM variant, which adds landmark pixels to global memory directly.
layout(local_size_x = 64) in;

layout(binding = 0, r32ui) uniform readonly uimage2D labels;
layout(std430, binding = 1) buffer Counts { uint counts[]; };

uniform ivec2 view_size;
uniform int tiles_x;
uniform uint slots;  // per-view stride: 5 classes + one bin per dense landmark index

#ifdef GLOBAL_HISTOGRAM
shared uint histogram[5];
#else
shared uint histogram[SHARED_SLOTS];
#endif

void main() {
  const uint view = gl_WorkGroupID.z;
  const uint base = view * slots;
#ifdef GLOBAL_HISTOGRAM
  const uint shared_slots = 5u;
#else
  const uint shared_slots = slots;
#endif
  for (uint k = gl_LocalInvocationIndex; k < shared_slots; k += 64u) histogram[k] = 0u;
  barrier();

  const ivec2 origin = ivec2(int(view) % tiles_x, int(view) / tiles_x) * view_size;
  const int j0 = int(gl_WorkGroupID.x) * ROWS, j1 = min(j0 + ROWS, view_size.y);
  uint c0 = 0u, c1 = 0u, c2 = 0u, c3 = 0u, c4 = 0u;
  for (int j = j0; j < j1; ++j)
    for (int i = int(gl_LocalInvocationIndex); i < view_size.x; i += 64) {
      const uint label = imageLoad(labels, origin + ivec2(i, j)).x;
      const uint c = label & 7u;
      c0 += uint(c == 0u);
      c1 += uint(c == 1u);
      c2 += uint(c == 2u);
      c4 += uint(c == 4u);
      if (c == 3u) {
        ++c3;
#ifdef GLOBAL_HISTOGRAM
        atomicAdd(counts[base + 5u + (label >> 5)], 1u);
#else
        atomicAdd(histogram[5u + (label >> 5)], 1u);
#endif
      }
    }
  if (c0 != 0u) atomicAdd(histogram[0], c0);
  if (c1 != 0u) atomicAdd(histogram[1], c1);
  if (c2 != 0u) atomicAdd(histogram[2], c2);
  if (c3 != 0u) atomicAdd(histogram[3], c3);
  if (c4 != 0u) atomicAdd(histogram[4], c4);
  barrier();
  for (uint k = gl_LocalInvocationIndex; k < shared_slots; k += 64u) {
    const uint n = histogram[k];
    if (n != 0u) atomicAdd(counts[base + k], n);
  }
}
