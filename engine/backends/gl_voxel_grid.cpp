#include "engine/backends/gl_voxel_grid.h"

#include "engine/error.h"
#include "engine/segment_visibility.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace vantage {
namespace {

constexpr int kVisibilityGroup = 64;  // local_size_x of compute_visibility.glsl
constexpr std::size_t kVisibilityChunk = 4096;

std::uint32_t pack(Cell cell) {
  return std::uint32_t(cell.label) | (cell.label == Label::landmark ? std::uint32_t(cell.landmark_id) << 2 : 0u);
}

}  // namespace

bool GlGrowingBuffer::reserve(std::size_t bytes, bool keep) {
  bytes = std::max<std::size_t>(bytes, 16);
  if (buffer_ && bytes <= capacity_) return false;
  const std::size_t capacity = std::max(bytes, capacity_ * 2);
  GlBuffer fresh = create_buffer();
  glNamedBufferStorage(fresh.id(), GLsizeiptr(capacity), nullptr, GL_DYNAMIC_STORAGE_BIT);
  check_gl("glNamedBufferStorage");
  if (keep && buffer_) glCopyNamedBufferSubData(buffer_.id(), fresh.id(), 0, 0, GLsizeiptr(capacity_));
  buffer_ = std::move(fresh);
  capacity_ = capacity;
  return true;
}

std::size_t gl_max_storage_block_bytes() {
  GLint value = 0;
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &value);
  return std::size_t(std::max(0, value));
}

GlWalkStart walk_start(const World& world, const Eigen::Vector3d& eye) {
  const Eigen::Vector3d p = (eye - world.origin()) * (1.0 / world.resolution());
  const Eigen::Vector3i voxel =
      p.array().floor().cast<int>().matrix().cwiseMax(0).cwiseMin(world.dims() - Eigen::Vector3i::Ones());
  return {to_glm(voxel), to_glm(Eigen::Vector3d(p - voxel.cast<double>()))};
}

GlVoxelGrid::GlVoxelGrid(const World& world, std::string backend, std::string renderer)
    : world_(world), backend_(std::move(backend)), renderer_(std::move(renderer)),
      max_block_bytes_(gl_max_storage_block_bytes()) {
  const std::size_t table_bytes = std::size_t(world_.brick_count()) * 4;
  if (table_bytes > max_block_bytes_)
    throw BackendUnavailable(backend_ + ": the brick table (" + std::to_string(table_bytes) +
                             " bytes) exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" +
                             std::to_string(max_block_bytes_) + ") of " + renderer_);
  bricks_.reserve(table_bytes);
  landmark_index_.reserve(kLandmarkIds * 4);
  pool_.reserve(std::size_t(kBrickVoxels) * 4);
  slot_of_brick_.assign(std::size_t(world_.brick_count()), -1);
  index_of_id_.assign(kLandmarkIds, 0);
  index_known_.assign(kLandmarkIds, false);
}

bool GlVoxelGrid::sync() {
  std::vector<std::int64_t> changed;
  if (!synced_) {
    changed.resize(std::size_t(world_.brick_count()));
    for (std::size_t b = 0; b < changed.size(); ++b) changed[b] = std::int64_t(b);
  } else {
    changed = world_.changed_bricks_since(version_built_);
  }
  const std::uint64_t version = world_.version();
  if (changed.empty() && synced_) return false;

  // First pass: table entries and pool slots, so the pool can grow once before any dense data goes up.
  std::vector<std::uint32_t> entries(changed.size());
  const std::size_t landmark_count_before = landmark_ids_.size();
  for (std::size_t c = 0; c < changed.size(); ++c) {
    const std::int64_t b = changed[c];
    std::int32_t& slot = slot_of_brick_[std::size_t(b)];
    if (const auto uniform = world_.uniform_cell(b)) {
      if (slot >= 0) free_slots_.push_back(std::exchange(slot, -1));
      note_landmark(*uniform);
      entries[c] = pack(*uniform);
    } else {
      if (slot < 0) {
        if (!free_slots_.empty()) {
          slot = free_slots_.back();
          free_slots_.pop_back();
        } else {
          slot = slots_used_++;
        }
      }
      entries[c] = kDense | std::uint32_t(slot);
    }
  }
  const std::size_t pool_bytes = std::size_t(slots_used_) * kBrickVoxels * 4;
  if (pool_bytes > max_block_bytes_)
    throw std::runtime_error(backend_ + ": " + std::to_string(slots_used_) + " dense bricks need " +
                             std::to_string(pool_bytes) + " bytes of brick pool, more than " +
                             "GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + std::to_string(max_block_bytes_) + ") of " +
                             renderer_);
  pool_.reserve(pool_bytes, /*keep=*/true);

  // Second pass: dense brick contents, uploaded in runs of consecutive slots.
  std::vector<std::uint32_t> staging;
  std::int32_t run_first = -1, run_next = -1;
  auto flush = [&] {
    if (!staging.empty())
      glNamedBufferSubData(pool_.id(), GLintptr(run_first) * kBrickVoxels * 4, GLsizeiptr(staging.size() * 4),
                           staging.data());
    staging.clear();
    run_first = -1;
  };
  for (std::size_t c = 0; c < changed.size(); ++c) {
    if (!(entries[c] & kDense)) continue;
    const std::int32_t slot = std::int32_t(entries[c] & ~kDense);
    if (slot != run_next || staging.size() >= (std::size_t(1) << 20)) flush();
    if (run_first < 0) run_first = slot;
    run_next = slot + 1;
    const Eigen::Vector3i base = world_.brick_coords(changed[c]) * kBrickEdge;
    for (int z = 0; z < kBrickEdge; ++z)
      for (int y = 0; y < kBrickEdge; ++y)
        for (int x = 0; x < kBrickEdge; ++x) {
          const Eigen::Vector3i voxel = base + Eigen::Vector3i(x, y, z);
          // Voxels outside the world are never read: the walk stops at the world's faces.
          const Cell cell = world_.contains(voxel) ? world_.at(voxel) : Cell::free();
          note_landmark(cell);
          staging.push_back(pack(cell));
        }
  }
  flush();

  // Table entries, in runs of consecutive bricks (changed_bricks_since is ascending).
  for (std::size_t c = 0; c < changed.size();) {
    std::size_t e = c + 1;
    while (e < changed.size() && changed[e] == changed[e - 1] + 1) ++e;
    glNamedBufferSubData(bricks_.id(), GLintptr(changed[c] * 4), GLsizeiptr((e - c) * 4), &entries[c]);
    c = e;
  }
  if (!synced_ || landmark_ids_.size() != landmark_count_before)
    glNamedBufferSubData(landmark_index_.id(), 0, GLsizeiptr(kLandmarkIds * 4), index_of_id_.data());
  check_gl((backend_ + " world upload").c_str());
  synced_ = true;
  version_built_ = version;
  return true;
}

void GlVoxelGrid::bind(GLuint table_binding, GLuint pool_binding) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, table_binding, bricks_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, pool_binding, pool_.id());
}

void GlVoxelGrid::set_walk_uniforms(GLuint program) const {
  set_uniform(program, glGetUniformLocation(program, "world_dims"), to_glm(world_.dims()));
  set_uniform(program, glGetUniformLocation(program, "brick_dims"), to_glm(world_.brick_dims()));
}

void GlVoxelGrid::bind_landmark_index(GLuint binding) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, landmark_index_.id());
}

void GlVoxelGrid::note_landmark(Cell cell) {
  if (cell.label != Label::landmark || index_known_[cell.landmark_id]) return;
  index_known_[cell.landmark_id] = true;
  index_of_id_[cell.landmark_id] = std::uint32_t(landmark_ids_.size());
  landmark_ids_.push_back(cell.landmark_id);
}

void GlSegmentVisibility::test(const GlVoxelGrid& grid, const Eigen::Vector3d& eye,
                               std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
  if (candidates.empty()) return;
  ensure_program();
  bind(grid, eye);
  for (std::size_t first = 0; first < candidates.size(); first += kVisibilityChunk) {
    const std::size_t n = std::min(kVisibilityChunk, candidates.size() - first);
    dispatch(candidates.subspan(first, n), visible.subspan(first, n));
  }
}

void GlSegmentVisibility::ensure_program() {
  if (program_) return;
  program_ = build_program({{GL_COMPUTE_SHADER, "compute_visibility.glsl"}});
  const GLuint id = program_.id();
  uniforms_.eye_lattice = glGetUniformLocation(id, "eye_lattice");
  uniforms_.candidate_count = glGetUniformLocation(id, "candidate_count");
  check_gl("building the visibility program");
}

// The per-eye state of compute_visibility.glsl: program, world and eye uniforms, world buffers.
void GlSegmentVisibility::bind(const GlVoxelGrid& grid, const Eigen::Vector3d& eye) const {
  // Rounded here once, as centre_visibility rounds it (below 2^30 lattice units: fits the shader's int).
  const LatticePoint lattice = eye_on_lattice(grid.world(), eye);
  const GLuint id = program_.id();
  glUseProgram(id);
  grid.set_walk_uniforms(id);
  set_uniform(id, uniforms_.eye_lattice, glm::ivec3(int(lattice.x()), int(lattice.y()), int(lattice.z())));
  grid.bind(0, 1);
}

// One dispatch over a batch of candidates, after bind(grid, eye).
void GlSegmentVisibility::dispatch(std::span<const VolumetricCandidate> batch, std::span<std::uint8_t> visible) {
  const std::size_t n = batch.size();
  staged_candidates_.resize(n);
  for (std::size_t c = 0; c < n; ++c) staged_candidates_[c] = glm::ivec4(to_glm(batch[c].voxel), 0);
  // reserve() may replace a buffer, so bind after it.
  candidates_.reserve(n * sizeof(GpuCandidate));
  visible_.reserve(n * 4);
  glNamedBufferSubData(candidates_.id(), 0, GLsizeiptr(n * sizeof(GpuCandidate)), staged_candidates_.data());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, candidates_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, visible_.id());
  set_uniform(program_.id(), uniforms_.candidate_count, GLuint(n));
  glDispatchCompute(GLuint((n + kVisibilityGroup - 1) / kVisibilityGroup), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  staged_visible_.resize(n);
  glGetNamedBufferSubData(visible_.id(), 0, GLsizeiptr(n * 4), staged_visible_.data());
  check_gl("visibility dispatch");
  for (std::size_t c = 0; c < n; ++c) {
    if (staged_visible_[c] > 1)
      throw std::logic_error("compute_visibility.glsl: the walk to voxel (" + std::to_string(batch[c].voxel.x()) +
                             ", " + std::to_string(batch[c].voxel.y()) + ", " + std::to_string(batch[c].voxel.z()) +
                             ") missed it");
    visible[c] = std::uint8_t(staged_visible_[c]);
  }
}

}  // namespace vantage
