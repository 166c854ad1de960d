#version 450 core
// The class of the nearest face at a pixel. The depth is recomputed from the face's plane along the pixel's exact
// ray rather than interpolated, so that range limits and render() depths cut where the reference cuts.
layout(early_fragment_tests) in;

flat in uint v_info;
flat in float v_plane;

uniform mat3 world_R_camera;
uniform vec3 eye;
uniform vec2 tile_origin;  // the view's tile in the atlas, in pixels
uniform vec4 intrinsics;   // fx, fy, cx, cy
uniform vec2 range_limits; // min_range, max_range (a huge finite value stands for infinity)
uniform float clip_depth;

layout(location = 0) out uint out_label;  // class | dense landmark index << 5
#ifdef WRITE_DEPTH
layout(location = 1) out vec2 out_depth_range;
#endif

void main() {
  const vec2 ij = gl_FragCoord.xy - tile_origin - vec2(0.5);
  const vec3 d = vec3((ij.x - intrinsics.z) / intrinsics.x, (ij.y - intrinsics.w) / intrinsics.y, 1.0);
  const vec3 dw = world_R_camera * d;
  const uint axis = (v_info >> 3) & 3u;
  float t = (v_plane - eye[axis]) / dw[axis];
  // A ray grazing the plane: the rasterised depth (clip_depth / z) is the better estimate there.
  if (!(abs(dw[axis]) > 1e-6) || !(t > 0.0)) t = clip_depth / gl_FragCoord.z;
  const float range = t * length(d);
  uint label = v_info & ~24u;
  if (!(range >= range_limits.x && range <= range_limits.y)) label = 4u;
  out_label = label;
#ifdef WRITE_DEPTH
  out_depth_range = vec2(t, range);
#endif
}
