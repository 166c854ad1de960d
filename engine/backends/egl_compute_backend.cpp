// The egl-compute backend: ray casting in an OpenGL 4.5 compute shader (shaders/compute_raycast.glsl) over the
// world packed into shader storage buffers.
//
// The world goes up as a GlVoxelGrid (engine/backends/gl_voxel_grid.h): a brick table, a pool of dense bricks and
// a landmark-id index, with empty-space skipping over uniform bricks; a world change re-uploads only the bricks
// World::changed_bricks_since reports.
//
// Counting: one thread per pixel ray, 8×8 work groups, gl_WorkGroupID.z = view. Each group keeps its class and
// landmark histogram in shared memory and adds it to the view's counters with one atomicAdd per non-zero bin;
// only those counters are read back. Views per dispatch: as many as keep a dispatch under kMaxRaysPerDispatch
// rays, within GL_MAX_COMPUTE_WORK_GROUP_COUNT[2] and the SSBO size limit; BackendOptions::compute_max_views caps
// it (tests of multi-dispatch batches, tuning on a GPU).
//
// A distorted camera's pixel rays are inverted through its lens on the host, once per camera, and read by the
// shader from a buffer of (x, y) per pixel; a pinhole's are computed in the shader from the intrinsics.
//
// The ray setup is done in double here (start voxel, offset inside it, axes in voxel units), so the shader's
// float walk starts exactly where the reference's does; crossings are recomputed from integer counts, never
// accumulated, so the only differences from the reference are ties at voxel edges.
//
// Volumetric counts (unknown_voxels, weighted_sum): the candidate voxels come from the shared CPU enumeration
// (count_volumetric, so every backend tests the same set); their visibility is decided on the GPU by
// shaders/compute_visibility.glsl over the same GlVoxelGrid (GlSegmentVisibility, shared with the egl backend), one
// thread per candidate, with the exact integer walk of centre_visible (engine/segment_visibility.h), so the flags
// are the CPU backends' to the last voxel. Pose by pose (count_volumetric is per pose), one dispatch and one
// readback of a uint per candidate per batch of up to 4096 candidates. point_visibility asks the same test.
#include "engine/backends/backends.h"
#include "engine/backends/egl_compute_visibility.h"
#include "engine/backends/egl_context.h"
#include "engine/backends/gl_math.h"
#include "engine/backends/gl_objects.h"
#include "engine/backends/gl_voxel_grid.h"
#include "engine/error.h"
#include "engine/face_mesh.h"
#include "engine/memory_budget.h"
#include "engine/view_counting.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace vantage {
namespace {

constexpr int kGroupEdge = 8;  // local_size_x/y of compute_raycast.glsl
constexpr int kClassCount = 5;
// Rays per dispatch: large enough to fill a big GPU many times over (256 views of 320×240 = 19.7 M fit), small
// enough that one dispatch stays well under a second on a software renderer.
constexpr std::int64_t kMaxRaysPerDispatch = std::int64_t(1) << 25;
// Landmark bins kept in shared memory per work group; worlds with more ids count landmarks with global atomics.
constexpr int kMaxSharedLandmarkSlots = 4096;

// Must match `struct View` of compute_raycast.glsl (std430: five 16-byte rows).
struct GpuView {
  glm::vec4 axis_x, axis_y, axis_z;  // xyz: pose.linear().col(k) / resolution
  glm::ivec4 start;                  // xyz: the voxel holding the optical centre
  glm::vec4 offset;                  // xyz: the eye's offset in it, in voxel units
};
static_assert(sizeof(GpuView) == 80 && offsetof(GpuView, axis_y) == 16 && offsetof(GpuView, axis_z) == 32 &&
              offsetof(GpuView, start) == 48 && offsetof(GpuView, offset) == 64);

GLint gl_integer(GLenum name, GLuint index = 0, bool indexed = false) {
  GLint value = 0;
  if (indexed)
    glGetIntegeri_v(name, index, &value);
  else
    glGetIntegerv(name, &value);
  return value;
}

class EglComputeEvaluator final : public Evaluator {
 public:
  // options.threads is unused: the CPU's share (candidate enumeration) runs on the calling thread, next to the GL
  // context.
  EglComputeEvaluator(const World& world, const BackendOptions& options)
      : world_(world), context_(EglContextOptions{options.egl_device, options.require_gpu}) {
    context_.make_current();
    max_groups_z_ = gl_integer(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 2, true);
    max_block_bytes_ = gl_max_storage_block_bytes();
    max_shared_bytes_ = gl_integer(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE);
    if (options.compute_max_views > 0)
      max_groups_z_ = GLint(std::min<std::size_t>(options.compute_max_views, std::size_t(max_groups_z_)));
    grid_.emplace(world_, "egl-compute", context_.renderer());
    counts_.reserve(64);
    pixels_.reserve(64);
    views_.reserve(sizeof(GpuView));
    sync_world();
  }

  // GL objects are deleted in this context, whichever context the thread had current.
  ~EglComputeEvaluator() override { context_.make_current(); }
  EglComputeEvaluator(const EglComputeEvaluator&) = delete;
  EglComputeEvaluator& operator=(const EglComputeEvaluator&) = delete;

  std::string name() const override { return "egl-compute"; }
  std::string description() const override {
    const Eigen::Vector3i& b = world_.brick_dims();
    return context_.summary() + "; compute-shader ray casting, " + std::to_string(b.x()) + "x" +
           std::to_string(b.y()) + "x" + std::to_string(b.z()) + " bricks of 8^3 (" +
           std::to_string(grid_->dense_bricks()) + " dense, pool " +
           std::to_string(grid_->pool_capacity_bytes() >> 20) + " MiB), " + std::to_string(landmark_ids().size()) +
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
    const std::size_t stride = kClassCount + landmark_ids().size();
    const std::int64_t by_rays = std::max<std::int64_t>(1, kMaxRaysPerDispatch / camera.pixel_count());
    const std::int64_t by_counts = std::max<std::int64_t>(1, std::int64_t(max_block_bytes_ / (stride * 4)));
    const std::size_t batch = std::size_t(std::min({by_rays, by_counts, std::int64_t(max_groups_z_)}));
    std::vector<std::uint32_t> host;
    for (std::size_t first = 0; options.pixel_counts && first < ok.size(); first += batch) {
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
    if (options.volumetric && options.occlusion) occluders_.update(world_);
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
    dispatch(render_program_, camera, 1, kClassCount + landmark_ids().size());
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

  // Pose by pose on the thread that holds the context, with the visibility test of the volumetric counts.
  std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                std::span<const Eigen::Vector3d> points) override {
    camera.validate();
    context_.make_current();
    sync_world();
    std::vector<PointVisibility> results(poses.size());
    for (std::size_t p = 0; p < poses.size(); ++p)
      results[p] = point_visibility_of_pose(world_, camera, poses[p], points, [&](const Eigen::Vector3d& eye,
                                            std::span<const VolumetricCandidate> candidates,
                                            std::span<std::uint8_t> visible) {
        visibility_.test(*grid_, eye, candidates, visible);
      });
    return results;
  }

  // Visibility flags of candidates seen from `eye` (in a free voxel), as centre_visible gives them: the test hook of
  // gpu_centre_visibility, which also syncs the world.
  void centre_visibility(const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> candidates,
                         std::span<std::uint8_t> visible) {
    context_.make_current();
    sync_world();
    visibility_.test(*grid_, eye, candidates, visible);
  }

 private:
  // count_volumetric with the visibility test of compute_visibility.glsl. The world must be synced.
  void count_volumetric_on_gpu(const Camera& camera, const Pose& pose, const EvaluateOptions& options,
                               ViewCounts& counts) {
    const Eigen::Vector3d eye = pose.translation();
    count_volumetric(
        world_, camera, pose, options,
        [&](std::span<const VolumetricCandidate> batch, std::span<std::uint8_t> visible) {
          visibility_.test(*grid_, eye, batch, visible);
        },
        counts, &occluders_);
  }

  const std::vector<std::uint16_t>& landmark_ids() const { return grid_->landmark_ids(); }

  // The GPU copy of the world (only the changed bricks after the first time), then the programs sized for its
  // landmark ids.
  void sync_world() {
    grid_->sync();
    ensure_programs();
  }

  // The counting program's shared histogram is sized for the world's landmark ids (rounded up to a power of two,
  // so that new ids rarely cost a recompile).
  void ensure_programs() {
    const int shared_cap =
        std::min(kMaxSharedLandmarkSlots, max_shared_bytes_ / 4 - kClassCount - 64 /* the compiler's own use */);
    int slots = 0;
    if (int(landmark_ids().size()) <= shared_cap) {
      slots = 8;
      while (slots < int(landmark_ids().size())) slots *= 2;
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

  void upload_views(std::span<const Pose> poses, std::span<const std::size_t> which) {
    std::vector<GpuView> views(which.size());
    const double inverse_resolution = 1.0 / world_.resolution();
    for (std::size_t v = 0; v < which.size(); ++v) {
      const Pose& pose = poses[which[v]];
      const Eigen::Matrix3d axes = pose.linear() * inverse_resolution;
      const GlWalkStart start = walk_start(world_, pose.translation());
      GpuView& view = views[v];
      view.axis_x = glm::vec4(to_glm(Eigen::Vector3d(axes.col(0))), 0.0f);
      view.axis_y = glm::vec4(to_glm(Eigen::Vector3d(axes.col(1))), 0.0f);
      view.axis_z = glm::vec4(to_glm(Eigen::Vector3d(axes.col(2))), 0.0f);
      view.start = glm::ivec4(start.voxel, 0);
      view.offset = glm::vec4(start.offset, 0.0f);
    }
    views_.reserve(views.size() * sizeof(GpuView));
    glNamedBufferSubData(views_.id(), 0, GLsizeiptr(views.size() * sizeof(GpuView)), views.data());
  }

  void dispatch(const GlProgram& program, const Camera& camera, std::size_t views, std::size_t stride) {
    glUseProgram(program.id());
    set_uniform(program, "image_size", glm::ivec2(camera.width, camera.height));
    set_uniform(program, "intrinsics", intrinsics(camera));
    set_uniform(program, "limits", glm::vec4(float(camera.near), float(camera.far), float(camera.min_range),
                                             float(camera.max_range)));
    grid_->set_walk_uniforms(program.id());
    set_uniform(program, "counts_stride", GLuint(stride));
    set_uniform(program, "distorted", GLuint(camera.distorted() ? 1 : 0));
    upload_pixel_rays(camera);
    grid_->bind(0, 1);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, views_.id());
    grid_->bind_landmark_index(3);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, counts_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, pixels_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, pixel_rays_.id());
    glDispatchCompute(GLuint((camera.width + kGroupEdge - 1) / kGroupEdge),
                      GLuint((camera.height + kGroupEdge - 1) / kGroupEdge), GLuint(views));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  }

  // A distorted camera's pixel rays, made on the host (a lens inversion each) once per camera and kept; a
  // pinhole's are computed in the shader, and the buffer only needs to exist.
  void upload_pixel_rays(const Camera& camera) {
    if (!camera.distorted()) {
      pixel_rays_.reserve(sizeof(glm::vec2));
      return;
    }
    if (pixel_rays_camera_ == camera) return;
    const std::uint64_t bytes = std::uint64_t(camera.pixel_count()) * sizeof(glm::vec2);
    const std::string size = std::to_string(camera.width) + " x " + std::to_string(camera.height);
    if (max_block_bytes_ > 0 && bytes > max_block_bytes_)
      throw InputError("", 0, "camera size", size,
                       "a distorted camera whose per-pixel rays fit in one storage block of this driver (" +
                           format_bytes(max_block_bytes_) + ") for egl-compute");
    check_memory_estimate("", "memory", bytes, "egl-compute's per-pixel rays of a " + size + " distorted camera");
    std::vector<glm::vec2> rays;
    rays.reserve(std::size_t(camera.pixel_count()));
    for (int j = 0; j < camera.height; ++j)
      for (int i = 0; i < camera.width; ++i) {
        const Eigen::Vector3d d = camera.ray_direction(i, j);
        rays.emplace_back(float(d.x()), float(d.y()));
      }
    pixel_rays_.reserve(rays.size() * sizeof(glm::vec2));
    glNamedBufferSubData(pixel_rays_.id(), 0, GLsizeiptr(rays.size() * sizeof(glm::vec2)), rays.data());
    pixel_rays_camera_ = camera;
  }

  void finish(const std::uint32_t* bins, const EvaluateOptions& options, ViewCounts& counts) const {
    counts_from_histogram(std::span<const std::uint32_t, 5>(bins, kClassCount),
                          {bins + kClassCount, landmark_ids().size()}, landmark_ids(), options, counts);
  }

  const World& world_;
  EglContext context_;
  GLint max_groups_z_ = 0;
  std::size_t max_block_bytes_ = 0;
  GLint max_shared_bytes_ = 0;

  std::optional<GlVoxelGrid> grid_;  // made once the context is current
  GlGrowingBuffer views_, counts_, pixels_, pixel_rays_;
  std::optional<Camera> pixel_rays_camera_;  // whose rays pixel_rays_ holds
  GlProgram count_program_, render_program_;
  // Volumetric visibility: kept across calls, grown to the largest batch of candidates.
  GlSegmentVisibility visibility_;
  // The solid/non-solid faces for the bounds that settle most volumetric candidates on the CPU
  // (engine/occlusion_bounds.h), brought up to date on each volumetric evaluate.
  FaceMesh occluders_{FaceSet::occluders};
  int program_slots_ = -1;
};

}  // namespace

std::unique_ptr<Evaluator> make_egl_compute_evaluator(const World& world, const BackendOptions& options) {
  return std::make_unique<EglComputeEvaluator>(world, options);
}

std::vector<std::uint8_t> gpu_centre_visibility(Evaluator& egl_compute, const Eigen::Vector3d& eye,
                                                std::span<const VolumetricCandidate> candidates) {
  Evaluator* inner = &egl_compute;
  if (auto* guarded = dynamic_cast<GuardedEvaluator*>(inner)) inner = &guarded->backend();
  auto* backend = dynamic_cast<EglComputeEvaluator*>(inner);
  if (!backend)
    throw std::invalid_argument("gpu_centre_visibility: needs an egl-compute evaluator, got " + egl_compute.name());
  std::vector<std::uint8_t> visible(candidates.size(), 0);
  backend->centre_visibility(eye, candidates, visible);
  return visible;
}

}  // namespace vantage
