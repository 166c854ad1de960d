// The egl-compute backend: ray casting in an OpenGL 4.5 compute shader (shaders/compute_raycast.glsl) over the
// world packed into shader storage buffers.
//
// GPU layout: a brick table with one uint per 8³ brick (the uniform cell, or kDense | slot of a dense brick in
// the pool), a pool of dense bricks (512 cells each, a cell being label | landmark_id << 2), and a table from
// landmark id to a dense index so that per-id pixel counts are a small histogram. A uniform brick is crossed in
// one step of the walk (empty-space skipping, also over uniform unknown or occupied space: no boundary lies
// inside it). A world change re-uploads only the bricks World::changed_bricks_since reports.
//
// Counting: one thread per pixel ray, 8×8 work groups, gl_WorkGroupID.z = view. Each group keeps its class and
// landmark histogram in shared memory and adds it to the view's counters with one atomicAdd per non-zero bin;
// only those counters are read back. Views per dispatch: as many as keep a dispatch under kMaxRaysPerDispatch
// rays, within GL_MAX_COMPUTE_WORK_GROUP_COUNT[2] and the SSBO size limit; VANTAGE_COMPUTE_MAX_VIEWS caps it
// (tests of multi-dispatch batches, tuning on a GPU).
//
// The ray setup is done in double here (start voxel, offset inside it, axes in voxel units), so the shader's
// float walk starts exactly where the reference's does; crossings are recomputed from integer counts, never
// accumulated, so the only differences from the reference are ties at voxel edges.
//
// Volumetric counts (unknown_voxels, weighted_sum): the candidate voxels come from the shared CPU enumeration
// (count_volumetric, so every backend tests the same set); their visibility is decided on the GPU by
// shaders/compute_visibility.glsl over the same brick table and pool, one thread per candidate, with the walk and
// tie rule of the ray casting above. Pose by pose (count_volumetric is per pose), one dispatch and one readback of
// a uint per candidate per batch of up to 4096 candidates; the candidate's direction from the eye is computed in
// double here, so the shader's walk agrees with centre_visible (engine/voxel_walk.h) except for ties at voxel
// edges.
#include "engine/backends/backends.h"
#include "engine/backends/egl_compute_visibility.h"
#include "engine/backends/egl_context.h"
#include "engine/backends/gl_objects.h"
#include "engine/error.h"
#include "engine/view_counting.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace vantage {
namespace {

constexpr std::uint32_t kDense = 0x80000000u;
constexpr int kGroupEdge = 8;  // local_size_x/y of compute_raycast.glsl
constexpr int kClassCount = 5;
constexpr std::size_t kLandmarkIds = 65536;
// Rays per dispatch: large enough to fill a big GPU many times over (256 views of 320×240 = 19.7 M fit), small
// enough that one dispatch stays well under a second on a software renderer.
constexpr std::int64_t kMaxRaysPerDispatch = std::int64_t(1) << 25;
// Landmark bins kept in shared memory per work group; worlds with more ids count landmarks with global atomics.
constexpr int kMaxSharedLandmarkSlots = 4096;

std::uint32_t pack(Cell cell) {
  return std::uint32_t(cell.label) | (cell.label == Label::landmark ? std::uint32_t(cell.landmark_id) << 2 : 0u);
}

// Must match `struct View` of compute_raycast.glsl (std430: five 16-byte rows).
struct GpuView {
  float axis_x[4], axis_y[4], axis_z[4];
  std::int32_t start[4];
  float offset[4];
};
static_assert(sizeof(GpuView) == 80);

// Must match `struct Candidate` of compute_visibility.glsl (std430: two 16-byte rows).
struct GpuCandidate {
  float direction[4];
  std::int32_t voxel[4];
};
static_assert(sizeof(GpuCandidate) == 32);
constexpr int kVisibilityGroup = 64;  // local_size_x of compute_visibility.glsl

GLint gl_integer(GLenum name, GLuint index = 0, bool indexed = false) {
  GLint value = 0;
  if (indexed)
    glGetIntegeri_v(name, index, &value);
  else
    glGetIntegerv(name, &value);
  return value;
}

// A buffer that grows (never shrinks) to the largest size asked for, so buffers are reused across calls.
class GrowingBuffer {
 public:
  // Returns true when the storage was replaced (contents lost unless `keep`).
  bool reserve(std::size_t bytes, bool keep = false) {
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
  GLuint id() const { return buffer_.id(); }
  std::size_t capacity() const { return capacity_; }

 private:
  GlBuffer buffer_;
  std::size_t capacity_ = 0;
};

class EglComputeEvaluator final : public Evaluator {
 public:
  // `threads` is unused: the CPU's share (candidate enumeration) runs on the calling thread, next to the GL context.
  EglComputeEvaluator(const World& world, int /*threads*/) : world_(world) {
    context_.make_current();
    max_groups_z_ = gl_integer(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 2, true);
    max_block_bytes_ = std::size_t(std::max(0, gl_integer(GL_MAX_SHADER_STORAGE_BLOCK_SIZE)));
    max_shared_bytes_ = gl_integer(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE);
    // A cap on views per dispatch, for tests of multi-dispatch batches and for tuning on a GPU.
    if (const char* cap = std::getenv("VANTAGE_COMPUTE_MAX_VIEWS")) {
      char* end = nullptr;
      const long value = std::strtol(cap, &end, 10);
      if (end == cap || *end != '\0' || value < 1)
        throw InputError("", 0, "VANTAGE_COMPUTE_MAX_VIEWS", cap, "a positive number of views per dispatch");
      max_groups_z_ = GLint(std::min<long>(value, max_groups_z_));
    }
    const std::size_t table_bytes = std::size_t(world_.brick_count()) * 4;
    if (table_bytes > max_block_bytes_)
      throw BackendUnavailable("egl-compute: the brick table (" + std::to_string(table_bytes) +
                               " bytes) exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" +
                               std::to_string(max_block_bytes_) + ") of " + context_.renderer());
    bricks_.reserve(table_bytes);
    landmark_index_.reserve(kLandmarkIds * 4);
    pool_.reserve(std::size_t(kBrickVoxels) * 4);
    counts_.reserve(64);
    pixels_.reserve(64);
    views_.reserve(sizeof(GpuView));
    slot_of_brick_.assign(std::size_t(world_.brick_count()), -1);
    index_of_id_.assign(kLandmarkIds, 0);
    sync_world();
  }

  std::string name() const override { return "egl-compute"; }
  std::string description() const override {
    const Eigen::Vector3i& b = world_.brick_dims();
    return context_.summary() + "; compute-shader ray casting, " + std::to_string(b.x()) + "x" +
           std::to_string(b.y()) + "x" + std::to_string(b.z()) + " bricks of 8^3 (" +
           std::to_string(slots_used_ - free_slots_.size()) + " dense, pool " +
           std::to_string(pool_.capacity() >> 20) + " MiB), " + std::to_string(landmark_ids_.size()) +
           " landmark ids, 8x8 work groups; volumetric visibility in a compute shader (CPU candidate "
           "enumeration)";
  }

  std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                   const EvaluateOptions& options) override {
    camera.validate();
    context_.make_current();
    sync_world();
    std::vector<ViewCounts> results(poses.size());
    std::vector<std::size_t> ok;  // indices of the poses that can see
    for (std::size_t p = 0; p < poses.size(); ++p) {
      results[p].status = classify_pose(world_, poses[p]);
      if (results[p].status == PoseStatus::ok) ok.push_back(p);
    }
    const std::size_t stride = kClassCount + landmark_ids_.size();
    const std::int64_t by_rays = std::max<std::int64_t>(1, kMaxRaysPerDispatch / camera.pixel_count());
    const std::int64_t by_counts = std::max<std::int64_t>(1, std::int64_t(max_block_bytes_ / (stride * 4)));
    const std::size_t batch = std::size_t(std::min({by_rays, by_counts, std::int64_t(max_groups_z_)}));
    std::vector<std::uint32_t> host;
    for (std::size_t first = 0; first < ok.size(); first += batch) {
      const std::size_t n = std::min(batch, ok.size() - first);
      upload_views(poses, std::span<const std::size_t>(ok.data() + first, n));
      const std::size_t bytes = n * stride * 4;
      counts_.reserve(bytes);
      glClearNamedBufferSubData(counts_.id(), GL_R32UI, 0, GLsizeiptr(bytes), GL_RED_INTEGER, GL_UNSIGNED_INT,
                                nullptr);
      dispatch(count_program_, camera, n, stride);
      host.resize(n * stride);
      glGetNamedBufferSubData(counts_.id(), 0, GLsizeiptr(bytes), host.data());
      check_gl("egl-compute counting dispatch");
      for (std::size_t v = 0; v < n; ++v) finish(&host[v * stride], options, results[ok[first + v]]);
    }
    if (options.volumetric)
      for (const std::size_t p : ok) count_volumetric_on_gpu(camera, poses[p], options, results[p]);
    return results;
  }

  LabelImage render(const Camera& camera, const Pose& pose) override {
    LabelImage image = background_image(world_, camera, pose);
    context_.make_current();
    sync_world();
    const std::size_t index = 0;
    upload_views(std::span<const Pose>(&pose, 1), std::span<const std::size_t>(&index, 1));
    const std::size_t pixels = std::size_t(camera.pixel_count());
    pixels_.reserve(pixels * 8);
    dispatch(render_program_, camera, 1, kClassCount + landmark_ids_.size());
    std::vector<std::uint32_t> host(pixels * 2);
    glGetNamedBufferSubData(pixels_.id(), 0, GLsizeiptr(pixels * 8), host.data());
    check_gl("egl-compute render dispatch");
    for (int j = 0; j < camera.height; ++j)
      for (int i = 0; i < camera.width; ++i) {
        const std::size_t k = std::size_t(j) * camera.width + i;
        const std::uint32_t word = host[2 * k];
        const auto pixel_class = PixelClass(word & 0xffu);
        image.classes[k] = pixel_class;
        if (pixel_class == PixelClass::background) continue;
        float t;
        std::memcpy(&t, &host[2 * k + 1], sizeof t);
        image.depths[k] = t;
        image.ranges[k] = float(double(t) * camera.ray_direction(i, j).norm());
        if (pixel_class == PixelClass::landmark) image.landmark_ids[k] = std::uint16_t(word >> 8);
      }
    return image;
  }

  // Visibility flags of candidates seen from `eye` (in a free voxel), as centre_visible gives them: the test hook of
  // gpu_centre_visibility, which also syncs the world.
  void centre_visibility(const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> candidates,
                         std::span<std::uint8_t> visible) {
    context_.make_current();
    sync_world();
    bind_visibility(eye);
    constexpr std::size_t kChunk = 4096;
    for (std::size_t first = 0; first < candidates.size(); first += kChunk) {
      const std::size_t n = std::min(kChunk, candidates.size() - first);
      test_visibility(eye, candidates.subspan(first, n), visible.subspan(first, n));
    }
  }

 private:
  // count_volumetric with the visibility test of compute_visibility.glsl. The world must be synced.
  void count_volumetric_on_gpu(const Camera& camera, const Pose& pose, const EvaluateOptions& options,
                               ViewCounts& counts) {
    const Eigen::Vector3d eye = pose.translation();
    bind_visibility(eye);
    count_volumetric(
        world_, camera, pose, options,
        [&](std::span<const VolumetricCandidate> batch, std::span<std::uint8_t> visible) {
          test_visibility(eye, batch, visible);
        },
        counts);
  }

  // The per-eye state of compute_visibility.glsl: program, eye uniforms, world buffers.
  void bind_visibility(const Eigen::Vector3d& eye) {
    const double inverse_resolution = 1.0 / world_.resolution();
    // As VoxelWalk: the start voxel is the floor of the eye's voxel coordinates, clamped into the world.
    const Eigen::Vector3d p = (eye - world_.origin()) * inverse_resolution;
    const Eigen::Vector3i start =
        p.array().floor().cast<int>().matrix().cwiseMax(0).cwiseMin(world_.dims() - Eigen::Vector3i::Ones());
    const GLuint id = visibility_program_.id();
    glUseProgram(id);
    glProgramUniform3i(id, visibility_uniforms_.eye_start, start.x(), start.y(), start.z());
    glProgramUniform3f(id, visibility_uniforms_.eye_offset, float(p.x() - start.x()), float(p.y() - start.y()),
                       float(p.z() - start.z()));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, bricks_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, pool_.id());
  }

  // One dispatch over a batch of candidates, after bind_visibility(eye).
  void test_visibility(const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> batch,
                       std::span<std::uint8_t> visible) {
    const std::size_t n = batch.size();
    if (n == 0) return;
    const double inverse_resolution = 1.0 / world_.resolution();
    staged_candidates_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      GpuCandidate& gpu = staged_candidates_[c];
      // In double, so that t = 1 is the centre to float precision rather than the difference of two floats.
      const Eigen::Vector3d d = (batch[c].centre - eye) * inverse_resolution;
      for (int a = 0; a < 3; ++a) {
        gpu.direction[a] = float(d[a]);
        gpu.voxel[a] = batch[c].voxel[a];
      }
      gpu.direction[3] = 0.0f;
      gpu.voxel[3] = 0;
    }
    // reserve() may replace a buffer, so bind after it.
    candidates_.reserve(n * sizeof(GpuCandidate));
    visible_.reserve(n * 4);
    glNamedBufferSubData(candidates_.id(), 0, GLsizeiptr(n * sizeof(GpuCandidate)), staged_candidates_.data());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, candidates_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, visible_.id());
    const GLuint id = visibility_program_.id();
    glProgramUniform1ui(id, visibility_uniforms_.candidate_count, GLuint(n));
    glDispatchCompute(GLuint((n + kVisibilityGroup - 1) / kVisibilityGroup), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    staged_visible_.resize(n);
    glGetNamedBufferSubData(visible_.id(), 0, GLsizeiptr(n * 4), staged_visible_.data());
    check_gl("egl-compute visibility dispatch");
    for (std::size_t c = 0; c < n; ++c) visible[c] = staged_visible_[c] != 0;
  }

  // Brings the GPU copy of the world up to date: everything the first time, then only the changed bricks.
  void sync_world() {
    std::vector<std::int64_t> changed;
    if (!synced_) {
      changed.resize(std::size_t(world_.brick_count()));
      for (std::size_t b = 0; b < changed.size(); ++b) changed[b] = std::int64_t(b);
    } else {
      changed = world_.changed_bricks_since(version_built_);
    }
    const std::uint64_t version = world_.version();
    if (changed.empty() && synced_) return;

    // First pass: table entries and pool slots, so the pool can grow once before any dense data goes up.
    std::vector<std::uint32_t> entries(changed.size());
    std::size_t landmark_count_before = landmark_ids_.size();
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
      throw std::runtime_error("egl-compute: " + std::to_string(slots_used_) + " dense bricks need " +
                               std::to_string(pool_bytes) + " bytes of brick pool, more than " +
                               "GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + std::to_string(max_block_bytes_) + ") of " +
                               context_.renderer());
    pool_.reserve(pool_bytes, /*keep=*/true);

    // Second pass: dense brick contents, uploaded in runs of consecutive slots.
    std::vector<std::uint32_t> staging;
    std::int32_t run_first = -1, run_next = -1;
    auto flush = [&] {
      if (!staging.empty())
        glNamedBufferSubData(pool_.id(), GLintptr(run_first) * kBrickVoxels * 4,
                             GLsizeiptr(staging.size() * 4), staging.data());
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
    check_gl("egl-compute world upload");
    synced_ = true;
    version_built_ = version;
    ensure_programs();
    ensure_visibility_program();
  }

  // Ids only ever join the index: a landmark that disappears keeps its bin, which then stays at zero.
  void note_landmark(Cell cell) {
    if (cell.label != Label::landmark || index_known_[cell.landmark_id]) return;
    index_known_[cell.landmark_id] = true;
    index_of_id_[cell.landmark_id] = std::uint32_t(landmark_ids_.size());
    landmark_ids_.push_back(cell.landmark_id);
  }

  // The counting program's shared histogram is sized for the world's landmark ids (rounded up to a power of two,
  // so that new ids rarely cost a recompile).
  void ensure_programs() {
    const int shared_cap =
        std::min(kMaxSharedLandmarkSlots, max_shared_bytes_ / 4 - kClassCount - 64 /* the compiler's own use */);
    int slots = 0;
    if (int(landmark_ids_.size()) <= shared_cap) {
      slots = 8;
      while (slots < int(landmark_ids_.size())) slots *= 2;
      slots = std::min(slots, std::max(shared_cap, 1));
    }
    if (slots == program_slots_ && count_program_) return;
    count_program_ = build_program(
        {{GL_COMPUTE_SHADER, "compute_raycast.glsl", "#define LANDMARK_SLOTS " + std::to_string(slots) + "\n"}});
    if (!render_program_)
      render_program_ = build_program(
          {{GL_COMPUTE_SHADER, "compute_raycast.glsl", "#define LANDMARK_SLOTS 0\n#define RENDER 1\n"}});
    program_slots_ = slots;
  }

  void ensure_visibility_program() {
    if (visibility_program_) return;
    visibility_program_ = build_program({{GL_COMPUTE_SHADER, "compute_visibility.glsl"}});
    const GLuint id = visibility_program_.id();
    visibility_uniforms_.eye_start = glGetUniformLocation(id, "eye_start");
    visibility_uniforms_.eye_offset = glGetUniformLocation(id, "eye_offset");
    visibility_uniforms_.candidate_count = glGetUniformLocation(id, "candidate_count");
    const Eigen::Vector3i& dims = world_.dims();
    const Eigen::Vector3i& brick_dims = world_.brick_dims();
    glProgramUniform3i(id, glGetUniformLocation(id, "world_dims"), dims.x(), dims.y(), dims.z());
    glProgramUniform3i(id, glGetUniformLocation(id, "brick_dims"), brick_dims.x(), brick_dims.y(), brick_dims.z());
    check_gl("egl-compute visibility program");
  }

  void upload_views(std::span<const Pose> poses, std::span<const std::size_t> which) {
    std::vector<GpuView> views(which.size());
    const double inverse_resolution = 1.0 / world_.resolution();
    for (std::size_t v = 0; v < which.size(); ++v) {
      const Pose& pose = poses[which[v]];
      GpuView& view = views[v];
      const Eigen::Matrix3d axes = pose.linear() * inverse_resolution;
      for (int a = 0; a < 3; ++a) {
        view.axis_x[a] = float(axes(a, 0));
        view.axis_y[a] = float(axes(a, 1));
        view.axis_z[a] = float(axes(a, 2));
      }
      // As VoxelWalk: the start voxel is the floor of the eye's voxel coordinates, clamped into the world.
      const Eigen::Vector3d p = (pose.translation() - world_.origin()) * inverse_resolution;
      const Eigen::Vector3i start =
          p.array().floor().cast<int>().matrix().cwiseMax(0).cwiseMin(world_.dims() - Eigen::Vector3i::Ones());
      for (int a = 0; a < 3; ++a) {
        view.start[a] = start[a];
        view.offset[a] = float(p[a] - start[a]);
      }
      view.axis_x[3] = view.axis_y[3] = view.axis_z[3] = view.offset[3] = 0.0f;
      view.start[3] = 0;
    }
    views_.reserve(views.size() * sizeof(GpuView));
    glNamedBufferSubData(views_.id(), 0, GLsizeiptr(views.size() * sizeof(GpuView)), views.data());
  }

  void dispatch(const GlProgram& program, const Camera& camera, std::size_t views, std::size_t stride) {
    const GLuint id = program.id();
    glUseProgram(id);
    glProgramUniform2i(id, glGetUniformLocation(id, "image_size"), camera.width, camera.height);
    glProgramUniform4f(id, glGetUniformLocation(id, "intrinsics"), float(camera.fx), float(camera.fy),
                       float(camera.cx), float(camera.cy));
    glProgramUniform4f(id, glGetUniformLocation(id, "limits"), float(camera.near), float(camera.far),
                       float(camera.min_range), float(camera.max_range));
    const Eigen::Vector3i& dims = world_.dims();
    const Eigen::Vector3i& brick_dims = world_.brick_dims();
    glProgramUniform3i(id, glGetUniformLocation(id, "world_dims"), dims.x(), dims.y(), dims.z());
    glProgramUniform3i(id, glGetUniformLocation(id, "brick_dims"), brick_dims.x(), brick_dims.y(), brick_dims.z());
    glProgramUniform1ui(id, glGetUniformLocation(id, "counts_stride"), GLuint(stride));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, bricks_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, pool_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, views_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, landmark_index_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, counts_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, pixels_.id());
    glDispatchCompute(GLuint((camera.width + kGroupEdge - 1) / kGroupEdge),
                      GLuint((camera.height + kGroupEdge - 1) / kGroupEdge), GLuint(views));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  }

  // As PixelTally::finish, from the view's counters.
  void finish(const std::uint32_t* bins, const EvaluateOptions& options, ViewCounts& counts) const {
    counts.background_px = bins[std::size_t(PixelClass::background)];
    counts.unknown_px = bins[std::size_t(PixelClass::unknown)];
    counts.occupied_px = bins[std::size_t(PixelClass::occupied)];
    counts.landmark_px = bins[std::size_t(PixelClass::landmark)];
    counts.out_of_range_px = bins[std::size_t(PixelClass::out_of_range)];
    counts.landmark_px_by_id.clear();
    for (std::size_t index = 0; index < landmark_ids_.size(); ++index)
      if (bins[kClassCount + index] != 0)
        counts.landmark_px_by_id.emplace_back(landmark_ids_[index], bins[kClassCount + index]);
    std::sort(counts.landmark_px_by_id.begin(), counts.landmark_px_by_id.end());
    counts.distinct_landmarks = std::uint32_t(
        std::count_if(counts.landmark_px_by_id.begin(), counts.landmark_px_by_id.end(),
                      [&](const auto& entry) { return entry.second >= options.landmark_min_px; }));
  }

  const World& world_;
  EglContext context_;
  GLint max_groups_z_ = 0;
  std::size_t max_block_bytes_ = 0;
  GLint max_shared_bytes_ = 0;

  GrowingBuffer bricks_, pool_, views_, landmark_index_, counts_, pixels_;
  GlProgram count_program_, render_program_;
  // Volumetric visibility: kept across calls, grown to the largest batch of candidates.
  GrowingBuffer candidates_, visible_;
  GlProgram visibility_program_;
  struct {
    GLint eye_start = -1, eye_offset = -1, candidate_count = -1;
  } visibility_uniforms_;
  std::vector<GpuCandidate> staged_candidates_;
  std::vector<std::uint32_t> staged_visible_;
  int program_slots_ = -1;

  std::vector<std::int32_t> slot_of_brick_;  // pool slot per brick, −1 for uniform bricks
  std::vector<std::int32_t> free_slots_;
  std::int32_t slots_used_ = 0;
  std::vector<std::uint16_t> landmark_ids_;   // dense index → id
  std::vector<std::uint32_t> index_of_id_;    // id → dense index
  std::array<bool, kLandmarkIds> index_known_{};
  bool synced_ = false;
  std::uint64_t version_built_ = 0;
};

}  // namespace

std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World& world, int threads) {
  return std::make_unique<EglComputeEvaluator>(world, threads);
}

std::vector<std::uint8_t> gpu_centre_visibility(Evaluator& egl_compute, const Eigen::Vector3d& eye,
                                                std::span<const VolumetricCandidate> candidates) {
  auto* backend = dynamic_cast<EglComputeEvaluator*>(&egl_compute);
  if (!backend)
    throw std::invalid_argument("gpu_centre_visibility: needs an egl-compute evaluator, got " + egl_compute.name());
  std::vector<std::uint8_t> visible(candidates.size(), 0);
  backend->centre_visibility(eye, candidates, visible);
  return visible;
}

}  // namespace vantage
