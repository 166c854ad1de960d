// The world's voxel grid on the GPU, shared by the GL backends: egl-compute casts its pixel rays through it, and
// both egl-compute and egl decide the visibility of volumetric candidates in it (shaders/compute_visibility.glsl).
//
// GPU layout: a brick table with one uint per 8³ brick (the uniform cell, or kDense | slot of a dense brick in
// the pool), a pool of dense bricks (512 cells each, a cell being label | landmark_id << 2), and a table from
// landmark id to a dense index so that per-id pixel counts are a small histogram. A uniform brick is crossed in
// one step of a walk (empty-space skipping, also over uniform unknown or occupied space: no boundary lies inside
// it). A world change re-uploads only the bricks World::changed_bricks_since reports.
//
// Every call needs the GL context the objects were made in to be current.
#pragma once

#include "engine/backends/gl_math.h"
#include "engine/backends/gl_objects.h"
#include "engine/view_counting.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vantage {

// A buffer that grows (never shrinks) to the largest size asked for, so buffers are reused across calls.
class GlGrowingBuffer {
 public:
  // Returns true when the storage was replaced (contents lost unless `keep`).
  bool reserve(std::size_t bytes, bool keep = false);
  GLuint id() const { return buffer_.id(); }
  std::size_t capacity() const { return capacity_; }

 private:
  GlBuffer buffer_;
  std::size_t capacity_ = 0;
};

// GL_MAX_SHADER_STORAGE_BLOCK_SIZE of the current context (0 when the driver reports none).
std::size_t gl_max_storage_block_bytes();

// Where the shaders' walk from an eye starts, as VoxelWalk's: the voxel holding the eye (the floor of its voxel
// coordinates, clamped into the world) and the eye's offset inside it, in voxel units (computed in double).
struct GlWalkStart {
  glm::ivec3 voxel;
  glm::vec3 offset;
};
GlWalkStart walk_start(const World& world, const Eigen::Vector3d& eye);

class GlVoxelGrid {
 public:
  static constexpr std::uint32_t kDense = 0x80000000u;
  static constexpr std::size_t kLandmarkIds = 65536;

  // `backend` and `renderer` name the backend and the GL renderer in errors. Throws BackendUnavailable when the
  // brick table exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE. Uploads nothing yet: call sync().
  GlVoxelGrid(const World& world, std::string backend, std::string renderer);

  // Brings the GPU copy of the world up to date: everything the first time, then only the changed bricks. Returns
  // whether anything was uploaded. Throws std::runtime_error when the dense bricks outgrow the storage block limit.
  bool sync();

  // Binds the brick table and the pool (and the landmark index) to these shader storage binding points.
  void bind(GLuint table_binding = 0, GLuint pool_binding = 1) const;
  // Sets the world_dims and brick_dims uniforms of voxel_grid_walk.glsl in `program`.
  void set_walk_uniforms(GLuint program) const;
  void bind_landmark_index(GLuint binding) const;

  const World& world() const { return world_; }
  std::size_t dense_bricks() const { return std::size_t(slots_used_) - free_slots_.size(); }
  std::size_t pool_capacity_bytes() const { return pool_.capacity(); }
  // Landmark ids seen in the world, in the order of their dense index. Ids only ever join: a landmark that
  // disappears keeps its bin, which then stays at zero.
  const std::vector<std::uint16_t>& landmark_ids() const { return landmark_ids_; }

 private:
  void note_landmark(Cell cell);

  const World& world_;
  std::string backend_, renderer_;
  std::size_t max_block_bytes_ = 0;
  GlGrowingBuffer bricks_, pool_, landmark_index_;
  std::vector<std::int32_t> slot_of_brick_;  // pool slot per brick, −1 for uniform bricks
  std::vector<std::int32_t> free_slots_;
  std::int32_t slots_used_ = 0;
  std::vector<std::uint16_t> landmark_ids_;  // dense index → id
  std::vector<std::uint32_t> index_of_id_;   // id → dense index
  std::vector<bool> index_known_;
  bool synced_ = false;
  std::uint64_t version_built_ = 0;
};

// The GPU visibility test of volumetric candidates (shaders/compute_visibility.glsl) over a GlVoxelGrid: one
// thread per candidate, with the exact integer walk of centre_visible (engine/segment_visibility.h), so its flags
// are the CPU's. One dispatch and one readback of a uint per candidate per batch of up to 4096 candidates.
class GlSegmentVisibility {
 public:
  // 1 in `visible` where the segment from `eye` (in a free voxel) to the candidate's centre passes through the
  // interior of no solid voxel other than the candidate (centre_visible's rule), else 0. The grid must be synced; candidates may lie anywhere in the world.
  void test(const GlVoxelGrid& grid, const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> candidates,
            std::span<std::uint8_t> visible);

 private:
  void ensure_program();
  void bind(const GlVoxelGrid& grid, const Eigen::Vector3d& eye) const;
  void dispatch(std::span<const VolumetricCandidate> batch, std::span<std::uint8_t> visible);

  // Must match the candidates buffer of compute_visibility.glsl (std430: one ivec4, xyz the candidate's voxel).
  using GpuCandidate = glm::ivec4;
  static_assert(sizeof(GpuCandidate) == 16);

  GlProgram program_;
  struct {
    GLint eye_lattice = -1, candidate_count = -1;
  } uniforms_;
  // Kept across calls, grown to the largest batch of candidates.
  GlGrowingBuffer candidates_, visible_;
  std::vector<GpuCandidate> staged_candidates_;
  std::vector<std::uint32_t> staged_visible_;
};

}  // namespace vantage
