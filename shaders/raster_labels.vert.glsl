#version 450 core
// One view of the egl raster backend: greedy-merged boundary quads (two triangles each) projected with the OpenCV
// pinhole model so that window sample (i + 1/2, j + 1/2) of the view's tile is image point (i, j).

layout(location = 0) in vec3 position;  // world coordinates minus the world's origin
layout(location = 1) in uint info;      // packed by the backend: class | axis << 3 | dense landmark index << 5
layout(location = 2) in float plane;    // the face's plane along `axis`, minus the world's origin

uniform mat3 camera_R_world;
uniform vec3 eye;          // optical centre minus the world's origin
uniform vec4 projection;   // (2 fx / W, (2 cx + 1) / W - 1, 2 fy / H, (2 cy + 1) / H - 1)
uniform float clip_depth;  // z_clip: depth / w = clip_depth / z, so clipping z_clip <= w cuts at depth clip_depth
uniform float far_depth;

flat out uint v_info;
flat out float v_plane;

void main() {
  const vec3 p = camera_R_world * (position - eye);
  // Rows are not flipped: NDC y grows with image row j, and GL's window row j is memory row j.
  // Reversed depth (near -> 1, infinity -> 0) keeps float depth precise at every distance.
  gl_Position = vec4(projection.x * p.x + projection.y * p.z, projection.z * p.y + projection.w * p.z, clip_depth, p.z);
  gl_ClipDistance[0] = far_depth - p.z;
  v_info = info;
  v_plane = plane;
}
