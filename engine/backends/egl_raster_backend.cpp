// The egl raster backend: the world's boundary faces, greedily merged into quads per 32³ chunk (engine/face_mesh.h,
// the same quads the Embree backend traces), rasterised with OpenGL 4.5 into an atlas of label images, one tile
// per pose, and counted by one compute dispatch per batch. Only the counts come back to the CPU.
//
// Semantics as in engine/view_counting.h:
// - The projection puts image point (i, j) at window sample (i + ½, j + ½) of the view's tile, rows unflipped, so
//   pixel (i, j) samples exactly the reference's ray and memory row j is image row j.
// - Reversed float depth (depth = near / z): the clip volume's z <= w cuts at depth `near`; a clip distance cuts at
//   `far`. So the nearest face with depth in [near, far] wins the depth test. No face culling: a near plane inside
//   solid sees back faces, like the reference.
// - The fragment shader recomputes the depth from the face's plane along the pixel's exact ray, then the range, and
//   writes out_of_range outside [min_range, max_range]; cleared pixels are background.
// Landmark ids are compacted to dense indices (the ids present in the mesh, ascending) so that the compute shader's
// per-view histogram has one bin per id that can occur.
//
// Volumetric counts (unknown_voxels, weighted_sum): the candidate voxels come from the shared CPU enumeration
// (count_volumetric, so every backend tests the same set); their visibility is decided on the GPU by
// shaders/compute_visibility.glsl (GlSegmentVisibility, engine/backends/gl_voxel_grid.h, the test egl-compute uses)
// over a GlVoxelGrid, the world's brick table and dense-brick pool. The grid is built on the first volumetric
// evaluate (or point_visibility, which asks the same test), so purely pixel-counting use never pays for it, and then
// follows world changes brick by brick. Poses go one after another on the thread that holds the GL context. Where the
// brick table does not fit the driver's storage block limit, the counts fall back to the CPU form of the same walk
// (vantage::centre_visibility, engine/segment_visibility.h), in parallel over poses; dense bricks outgrowing that
// limit throw, as on egl-compute.
#include "engine/backends/backends.h"
#include "engine/backends/egl_context.h"
#include "engine/backends/gl_math.h"
#include "engine/backends/gl_objects.h"
#include "engine/backends/gl_voxel_grid.h"
#include "engine/error.h"
#include "engine/face_mesh.h"
#include "engine/segment_visibility.h"
#include "engine/view_counting.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <thread>

namespace vantage {
namespace {

// Views per atlas (one draw pass, one counting dispatch, one readback) at most; a larger batch of poses is split.
constexpr int kMaxViewsPerBatch = 256;
// Pixels per atlas. On a GPU, 8 M (64 MiB of labels + depth) amortises dispatches and readbacks. llvmpipe keeps the
// atlas in host memory, and there throughput at 160x120 (search room, 2 cores) was ~2,600 views/s with atlases up to
// 300 k pixels but ~1,600-1,900 at 600 k-8 M, as the labels and depth stop fitting in the caches between the
// rasteriser and the counting pass.
constexpr std::int64_t kMaxAtlasPixelsGpu = std::int64_t(1) << 23;
constexpr std::int64_t kMaxAtlasPixelsSoftware = 307200;
// Shared-memory bins of the counting shader (16 KiB, half the minimum GL guarantees); more ids use global atomics.
constexpr std::uint32_t kSharedSlots = 4096;
constexpr std::uint32_t kClassSlots = 5;
constexpr int kCountRows = 8;  // image rows per work group of the counting shader
constexpr std::uint32_t kLandmarkClass = 3;
// A zero near plane still needs a positive clip depth; surfaces closer than this to the eye are not seen.
constexpr double kMinClipDepth = 1e-9;

// The vertex attributes of raster_labels.vert.glsl: locations 0 (vec3), 1 (uint) and 2 (float), tightly packed.
struct Vertex {
  glm::vec3 position;
  std::uint32_t info;  // class | axis << 3 | dense landmark index << 5
  float plane;
};
static_assert(sizeof(Vertex) == 20 && offsetof(Vertex, info) == 12 && offsetof(Vertex, plane) == 16);
constexpr int kVerticesPerQuad = 4;  // drawn indexed, as triangles (0, 1, 2) and (0, 2, 3)
constexpr int kIndicesPerQuad = 6;

std::uint32_t class_code(const Cell& cell) {
  switch (cell.label) {
    case Label::unknown: return std::uint32_t(PixelClass::unknown);
    case Label::occupied: return std::uint32_t(PixelClass::occupied);
    case Label::landmark: return std::uint32_t(PixelClass::landmark);
    case Label::free: break;
  }
  throw std::logic_error("a visible face keyed by a free cell");
}

GLint uniform(const GlProgram& program, const char* name) { return glGetUniformLocation(program.id(), name); }

// The per-view uniforms of a labels program, looked up once.
struct ViewUniforms {
  explicit ViewUniforms(const GlProgram& program)
      : camera_R_world(uniform(program, "camera_R_world")), world_R_camera(uniform(program, "world_R_camera")),
        eye(uniform(program, "eye")), tile_origin(uniform(program, "tile_origin")) {}
  GLint camera_R_world, world_R_camera, eye, tile_origin;
};

// Colour (R32UI labels, optionally RG32F depth and range) and depth (DEPTH_COMPONENT32F) attachments of one size.
struct RenderTarget {
  int width = 0, height = 0;
  GlTexture labels, depth_range;
  GlRenderbuffer depth;
  GlFramebuffer framebuffer;

  RenderTarget(int w, int h, bool with_depth_range) : width(w), height(h) {
    labels = create_texture(GL_TEXTURE_2D);
    glTextureStorage2D(labels.id(), 1, GL_R32UI, w, h);
    framebuffer = create_framebuffer();
    glNamedFramebufferTexture(framebuffer.id(), GL_COLOR_ATTACHMENT0, labels.id(), 0);
    if (with_depth_range) {
      depth_range = create_texture(GL_TEXTURE_2D);
      glTextureStorage2D(depth_range.id(), 1, GL_RG32F, w, h);
      glNamedFramebufferTexture(framebuffer.id(), GL_COLOR_ATTACHMENT1, depth_range.id(), 0);
      const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
      glNamedFramebufferDrawBuffers(framebuffer.id(), 2, buffers);
    } else {
      glNamedFramebufferDrawBuffer(framebuffer.id(), GL_COLOR_ATTACHMENT0);
    }
    depth = create_renderbuffer();
    glNamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT32F, w, h);
    glNamedFramebufferRenderbuffer(framebuffer.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
    const GLenum status = glCheckNamedFramebufferStatus(framebuffer.id(), GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("egl raster framebuffer " + std::to_string(w) + "x" + std::to_string(h) +
                               " incomplete (status " + std::to_string(status) + ")");
    check_gl("creating the egl raster framebuffer");
  }

  // Clears the rows [0, rows) of the target (all of it by default): a small batch need not pay for a whole atlas.
  void clear(int rows = -1) const {
    glScissor(0, 0, width, rows < 0 ? height : rows);
    glEnable(GL_SCISSOR_TEST);
    const GLuint zero_label[4] = {0, 0, 0, 0};
    const GLfloat no_depth[4] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(), 0,
                                 0};
    const GLfloat far_depth = 0.0f;  // reversed depth: 0 is infinitely far
    glClearNamedFramebufferuiv(framebuffer.id(), GL_COLOR, 0, zero_label);
    if (depth_range) glClearNamedFramebufferfv(framebuffer.id(), GL_COLOR, 1, no_depth);
    glClearNamedFramebufferfv(framebuffer.id(), GL_DEPTH, 0, &far_depth);
    glDisable(GL_SCISSOR_TEST);
  }
};

// The visible-face mesh in one vertex buffer, a range per chunk, so that a world change re-uploads only the chunks
// it touched (everything when a chunk outgrows its range or the set of landmark ids changes).
class GpuMesh {
 public:
  void update(const World& world) {
    const bool first = !built_;
    const std::vector<std::int64_t> stale = mesh_.update(world);
    built_ = true;
    if (!first && stale.empty()) return;
    origin_ = world.origin();
    resolution_ = world.resolution();

    std::vector<std::uint16_t> ids = present_ids();
    bool rebuild = first || ids != ids_;
    if (!rebuild)
      for (const std::int64_t chunk : stale)
        if (mesh_.chunk_quads(chunk).size() > ranges_[std::size_t(chunk)].capacity) rebuild = true;
    if (rebuild) {
      ids_ = std::move(ids);
      dense_.clear();
      for (std::size_t k = 0; k < ids_.size(); ++k) dense_[ids_[k]] = std::uint32_t(k);
      upload_all(world);
    } else {
      for (const std::int64_t chunk : stale) upload_chunk(chunk);
    }
    nonempty_.clear();
    for (std::int64_t chunk = 0; chunk < mesh_.chunk_count(); ++chunk)
      if (ranges_[std::size_t(chunk)].count > 0) nonempty_.push_back(chunk);
    check_gl("uploading the egl raster mesh");
  }

  const FaceMesh& faces() const { return mesh_; }
  const std::vector<std::uint16_t>& ids() const { return ids_; }  // dense index → landmark id, ascending
  GLuint vertex_array() const { return vertex_array_.id(); }
  const Eigen::Vector3d& origin() const { return origin_; }
  const std::vector<std::int64_t>& nonempty_chunks() const { return nonempty_; }
  // The chunk's index range, for glMultiDrawElements.
  const void* index_offset(std::int64_t chunk) const {
    return reinterpret_cast<const void*>(ranges_[std::size_t(chunk)].first * kIndicesPerQuad * sizeof(GLuint));
  }
  GLsizei index_count(std::int64_t chunk) const { return GLsizei(ranges_[std::size_t(chunk)].count * kIndicesPerQuad); }
  // World box of a chunk's voxels (its faces lie within it or on its lower boundary planes).
  Eigen::AlignedBox3d chunk_box(const World& world, std::int64_t chunk) const {
    const Eigen::Vector3i c = chunk_coords(world, chunk);
    const Eigen::Vector3d lo = origin_ + (c * kChunkEdge).cast<double>() * resolution_;
    return {lo, lo + Eigen::Vector3d::Constant(kChunkEdge * resolution_)};
  }

 private:
  struct Range {
    std::size_t first = 0, capacity = 0, count = 0;  // in quads
  };

  std::vector<std::uint16_t> present_ids() const {
    std::vector<std::uint16_t> ids;
    for (std::int64_t chunk = 0; chunk < mesh_.chunk_count(); ++chunk)
      for (const FaceQuad& quad : mesh_.chunk_quads(chunk))
        if (quad.cell.label == Label::landmark) ids.push_back(quad.cell.landmark_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  }

  void fill(std::int64_t chunk, std::vector<Vertex>& out) const {
    for (const FaceQuad& quad : mesh_.chunk_quads(chunk)) {
      std::uint32_t info = class_code(quad.cell) | std::uint32_t(quad.axis) << 3;
      if (quad.cell.label == Label::landmark) info |= dense_.at(quad.cell.landmark_id) << 5;
      const float plane = float(quad.plane * resolution_);
      Vertex corner[4];
      for (int c = 0; c < 4; ++c)
        corner[c] = {to_glm(Eigen::Vector3d(quad.corners[std::size_t(c)] - origin_)), info, plane};
      out.insert(out.end(), corner, corner + 4);
    }
  }

  void upload_all(const World&) {
    ranges_.assign(std::size_t(mesh_.chunk_count()), {});
    std::vector<Vertex> vertices;
    vertices.reserve(mesh_.quad_count() * kVerticesPerQuad * 5 / 4);
    for (std::int64_t chunk = 0; chunk < mesh_.chunk_count(); ++chunk) {
      Range& range = ranges_[std::size_t(chunk)];
      range.first = vertices.size() / kVerticesPerQuad;
      fill(chunk, vertices);
      range.count = vertices.size() / kVerticesPerQuad - range.first;
      // Slack so that a few edits in a chunk re-upload only that chunk.
      range.capacity = range.count == 0 ? 0 : range.count + range.count / 4 + 8;
      vertices.resize((range.first + range.capacity) * kVerticesPerQuad);
    }
    // Indices depend only on the quad slots, so edits within a chunk's capacity leave them as they are.
    std::vector<GLuint> indices;
    indices.reserve(vertices.size() / kVerticesPerQuad * kIndicesPerQuad);
    for (GLuint q = 0; q < GLuint(vertices.size() / kVerticesPerQuad); ++q)
      for (const GLuint c : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(4 * q + c);
    index_buffer_ = create_buffer();
    glNamedBufferStorage(index_buffer_.id(), GLsizeiptr(std::max<std::size_t>(1, indices.size()) * sizeof(GLuint)),
                         indices.empty() ? nullptr : indices.data(), 0);
    buffer_ = create_buffer();
    glNamedBufferStorage(buffer_.id(), GLsizeiptr(std::max<std::size_t>(1, vertices.size()) * sizeof(Vertex)),
                         vertices.empty() ? nullptr : vertices.data(), GL_DYNAMIC_STORAGE_BIT);
    vertex_array_ = create_vertex_array();
    const GLuint vao = vertex_array_.id();
    glVertexArrayVertexBuffer(vao, 0, buffer_.id(), 0, sizeof(Vertex));
    glVertexArrayElementBuffer(vao, index_buffer_.id());
    glEnableVertexArrayAttrib(vao, 0);
    glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, GLuint(offsetof(Vertex, position)));
    glVertexArrayAttribBinding(vao, 0, 0);
    glEnableVertexArrayAttrib(vao, 1);
    glVertexArrayAttribIFormat(vao, 1, 1, GL_UNSIGNED_INT, GLuint(offsetof(Vertex, info)));
    glVertexArrayAttribBinding(vao, 1, 0);
    glEnableVertexArrayAttrib(vao, 2);
    glVertexArrayAttribFormat(vao, 2, 1, GL_FLOAT, GL_FALSE, GLuint(offsetof(Vertex, plane)));
    glVertexArrayAttribBinding(vao, 2, 0);
  }

  void upload_chunk(std::int64_t chunk) {
    Range& range = ranges_[std::size_t(chunk)];
    std::vector<Vertex> vertices;
    fill(chunk, vertices);
    range.count = vertices.size() / kVerticesPerQuad;
    if (!vertices.empty())
      glNamedBufferSubData(buffer_.id(), GLintptr(range.first * kVerticesPerQuad * sizeof(Vertex)),
                           GLsizeiptr(vertices.size() * sizeof(Vertex)), vertices.data());
  }

  FaceMesh mesh_{FaceSet::visible};
  bool built_ = false;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double resolution_ = 1.0;
  std::vector<std::uint16_t> ids_;
  std::map<std::uint16_t, std::uint32_t> dense_;
  std::vector<Range> ranges_;
  std::vector<std::int64_t> nonempty_;
  GlBuffer buffer_, index_buffer_;
  GlVertexArray vertex_array_;
};

class EglRasterEvaluator final : public Evaluator {
 public:
  EglRasterEvaluator(const World& world, const BackendOptions& options)
      : world_(world),
        threads_(options.threads > 0 ? options.threads : int(std::max(1u, std::thread::hardware_concurrency()))),
        arena_(threads_), context_(EglContextOptions{options.egl_device, options.require_gpu}) {
    context_.make_current();
    labels_program_ = build_program({{GL_VERTEX_SHADER, "raster_labels.vert.glsl"},
                                     {GL_FRAGMENT_SHADER, "raster_labels.frag.glsl"}});
    render_program_ = build_program({{GL_VERTEX_SHADER, "raster_labels.vert.glsl"},
                                     {GL_FRAGMENT_SHADER, "raster_labels.frag.glsl", "#define WRITE_DEPTH 1"}});
    const std::string slots =
        "#define SHARED_SLOTS " + std::to_string(kSharedSlots) + "\n#define ROWS " + std::to_string(kCountRows);
    count_program_ = build_program({{GL_COMPUTE_SHADER, "raster_count.comp.glsl", slots}});
    labels_uniforms_.emplace(labels_program_);
    render_uniforms_.emplace(render_program_);
    count_global_program_ =
        build_program({{GL_COMPUTE_SHADER, "raster_count.comp.glsl", slots + "\n#define GLOBAL_HISTOGRAM 1"}});
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_size_);
    GLint max_viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    max_texture_size_ = std::min({max_texture_size_, max_viewport[0], max_viewport[1]});
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_storage_block_);
    check_gl("creating the egl raster backend");
  }

  // GL objects are deleted in this context, whichever context the thread had current.
  ~EglRasterEvaluator() override { context_.make_current(); }
  EglRasterEvaluator(const EglRasterEvaluator&) = delete;
  EglRasterEvaluator& operator=(const EglRasterEvaluator&) = delete;

  std::string name() const override { return "egl"; }

  std::string description() const override {
    std::string text = "OpenGL raster of merged voxel faces, " + context_.summary();
    text += built_ ? ", " + std::to_string(mesh_.faces().quad_count()) + " quads" : ", not built yet";
    if (cpu_volumetric_) return text + ", volumetric counts on " + std::to_string(threads_) + " CPU threads";
    return text + ", volumetric visibility in a compute shader (CPU candidate enumeration)";
  }

  std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                   const EvaluateOptions& options) override {
    camera.validate();
    require_backend_for_camera(name(), camera);
    check_size(camera);
    context_.make_current();
    sync();
    std::vector<ViewCounts> results(poses.size());
    std::vector<std::size_t> ok;  // poses that can see, in order
    for (std::size_t p = 0; p < poses.size(); ++p) {
      results[p].status = classify_pose(world_, poses[p]);
      if (results[p].status == PoseStatus::ok) ok.push_back(p);
    }

    const Atlas layout = atlas_layout(camera);
    ensure_atlas(camera, layout);
    const std::uint32_t slots = kClassSlots + std::uint32_t(mesh_.ids().size());
    const std::size_t views = std::size_t(layout.views);
    if (std::int64_t(views) * slots * 4 > max_storage_block_)
      throw std::runtime_error("egl raster: per-view counts of " + std::to_string(slots) + " bins exceed "
                               "GL_MAX_SHADER_STORAGE_BLOCK_SIZE = " + std::to_string(max_storage_block_));
    std::vector<std::uint32_t> counts(views * slots);
    for (std::size_t begin = 0; options.pixel_counts && begin < ok.size(); begin += views) {
      const std::size_t n = std::min(views, ok.size() - begin);
      atlas_->clear(int((n + std::size_t(layout.tiles_x) - 1) / std::size_t(layout.tiles_x)) * camera.height);
      draw_begin(*atlas_, labels_program_, camera);
      for (std::size_t v = 0; v < n; ++v)
        draw_view(labels_program_, *labels_uniforms_, camera, poses[ok[begin + v]], int(v % std::size_t(layout.tiles_x)) * camera.width,
                  int(v / std::size_t(layout.tiles_x)) * camera.height);
      draw_end();
      count_views(camera, layout, n, slots, counts);
      for (std::size_t v = 0; v < n; ++v)
        finish_counts(&counts[v * slots], options, results[ok[begin + v]]);
    }
    check_gl("evaluating a batch on the egl raster backend");

    if (options.volumetric && options.occlusion) occluders_.update(world_);
    if (options.volumetric && ensure_grid()) {
      for (const std::size_t p : ok) {
        const Pose& pose = poses[p];
        const Eigen::Vector3d eye = pose.translation();
        count_volumetric(world_, camera, pose, options,
                         [&](std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
                           visibility_.test(*grid_, eye, candidates, visible);
                         },
                         results[p], &occluders_);
      }
    } else if (options.volumetric) {
      arena_.execute([&] {
        tbb::parallel_for(std::size_t(0), ok.size(), [&](std::size_t k) {
          const Pose& pose = poses[ok[k]];
          const Eigen::Vector3d eye = pose.translation();
          count_volumetric(world_, camera, pose, options,
                           [&](std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
                             centre_visibility(world_, eye, candidates, visible);
                           },
                           results[ok[k]], &occluders_);
        });
      });
    }
    return results;
  }

  LabelImage render(const Camera& camera, const Pose& pose) override {
    require_backend_for_camera(name(), camera);
    LabelImage image = background_image(world_, camera, pose);
    check_size(camera);
    context_.make_current();
    sync();
    if (!single_ || single_->width != camera.width || single_->height != camera.height)
      single_.emplace(camera.width, camera.height, true);
    single_->clear();
    draw_begin(*single_, render_program_, camera);
    draw_view(render_program_, *render_uniforms_, camera, pose, 0, 0);
    draw_end();
    const std::size_t n = std::size_t(camera.pixel_count());
    std::vector<std::uint32_t> labels(n);
    std::vector<float> depth_range(2 * n);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(single_->labels.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, GLsizei(n * 4), labels.data());
    glGetTextureImage(single_->depth_range.id(), 0, GL_RG, GL_FLOAT, GLsizei(n * 8), depth_range.data());
    check_gl("reading back an egl raster image");
    const std::vector<std::uint16_t>& ids = mesh_.ids();
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t label = labels[k];
      const std::uint32_t pixel_class = label & 7u;
      if (pixel_class > std::uint32_t(PixelClass::out_of_range))
        throw std::logic_error("egl raster: pixel class " + std::to_string(pixel_class) + " out of 0..4");
      image.classes[k] = PixelClass(pixel_class);
      if (pixel_class == std::uint32_t(PixelClass::background)) continue;
      image.depths[k] = depth_range[2 * k];
      image.ranges[k] = depth_range[2 * k + 1];
      if (pixel_class == kLandmarkClass) image.landmark_ids[k] = ids.at(label >> 5);
    }
    return image;
  }

  // With the visibility test of the volumetric counts: the GPU's over the voxel grid (made here if no evaluate has
  // made it yet), pose by pose, or the CPU walk in parallel over poses where the grid does not fit this driver.
  std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                std::span<const Eigen::Vector3d> points) override {
    camera.validate();
    context_.make_current();
    std::vector<PointVisibility> results(poses.size());
    if (ensure_grid()) {
      for (std::size_t p = 0; p < poses.size(); ++p)
        results[p] = point_visibility_of_pose(world_, camera, poses[p], points, [&](const Eigen::Vector3d& eye,
                                              std::span<const VolumetricCandidate> candidates,
                                              std::span<std::uint8_t> visible) {
          visibility_.test(*grid_, eye, candidates, visible);
        });
      return results;
    }
    arena_.execute([&] {
      tbb::parallel_for(std::size_t(0), poses.size(), [&](std::size_t p) {
        results[p] = point_visibility_of_pose(world_, camera, poses[p], points, [&](const Eigen::Vector3d& eye,
                                              std::span<const VolumetricCandidate> candidates,
                                              std::span<std::uint8_t> visible) {
          centre_visibility(world_, eye, candidates, visible);
        });
      });
    });
    return results;
  }

 private:
  struct Atlas {
    int tiles_x = 1, tiles_y = 1, views = 1;
  };

  void check_size(const Camera& camera) const {
    if (camera.width > max_texture_size_ || camera.height > max_texture_size_)
      throw InputError("", 0, "camera size", std::to_string(camera.width) + "x" + std::to_string(camera.height),
                       "at most " + std::to_string(max_texture_size_) +
                           " pixels a side (GL_MAX_TEXTURE_SIZE / GL_MAX_VIEWPORT_DIMS of " + context_.renderer() +
                           ")");
  }

  void sync() {
    mesh_.update(world_);
    built_ = true;
  }

  // Makes (the first time) and syncs the voxel grid of the GPU visibility test; false when the grid does not fit
  // this driver, and volumetric counts use the CPU walk instead. Needs the context current.
  bool ensure_grid() {
    if (cpu_volumetric_) return false;
    try {
      if (!grid_) grid_.emplace(world_, "egl", context_.renderer());
      grid_->sync();
      return true;
    } catch (const BackendUnavailable&) {
      // The brick table alone exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE: that never changes for this world.
      cpu_volumetric_ = true;
      grid_.reset();
      return false;
    }
  }

  // As many views as the texture size, the pixel budget and kMaxViewsPerBatch allow, in rows of tiles.
  Atlas atlas_layout(const Camera& camera) const {
    const std::int64_t budget = context_.is_software() ? kMaxAtlasPixelsSoftware : kMaxAtlasPixelsGpu;
    const std::int64_t by_pixels = std::max<std::int64_t>(1, budget / camera.pixel_count());
    const int per_row = max_texture_size_ / camera.width, per_column = max_texture_size_ / camera.height;
    const int views = int(std::min<std::int64_t>({kMaxViewsPerBatch, by_pixels, std::int64_t(per_row) * per_column}));
    Atlas atlas;
    atlas.tiles_x = std::min(per_row, std::max(1, int(std::ceil(std::sqrt(double(views))))));
    atlas.tiles_y = (views + atlas.tiles_x - 1) / atlas.tiles_x;
    atlas.views = views;
    return atlas;
  }

  void ensure_atlas(const Camera& camera, const Atlas& layout) {
    const int w = layout.tiles_x * camera.width, h = layout.tiles_y * camera.height;
    if (!atlas_ || atlas_->width != w || atlas_->height != h) atlas_.emplace(w, h, false);
  }

  // Pipeline state shared by every view of a draw: depth test, clip control, clip distance, scissor per tile.
  void draw_begin(const RenderTarget& target, const GlProgram& program, const Camera& camera) {
    glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
    glUseProgram(program.id());
    glBindVertexArray(mesh_.vertex_array());
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glEnable(GL_CLIP_DISTANCE0);
    glEnable(GL_SCISSOR_TEST);  // a tile's triangles must not spill into its neighbours, guard band or not
    const double w = camera.width, h = camera.height;
    set_uniform(program, "projection",
                glm::vec4(float(2 * camera.fx / w), float((2 * camera.cx + 1) / w - 1), float(2 * camera.fy / h),
                          float((2 * camera.cy + 1) / h - 1)));
    set_uniform(program, "clip_depth", float(std::max(camera.near, kMinClipDepth)));
    set_uniform(program, "far_depth", float(camera.far));
    set_uniform(program, "intrinsics", intrinsics(camera));
    const float max_range = std::isfinite(camera.max_range) ? float(camera.max_range)
                                                             : std::numeric_limits<float>::max();
    set_uniform(program, "range_limits", glm::vec2(float(camera.min_range), max_range));
  }

  void draw_end() {
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_CLIP_DISTANCE0);
    glBindVertexArray(0);
    glUseProgram(0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  // Draws the chunks whose boxes may meet the view's frustum into the tile at (x0, y0).
  void draw_view(const GlProgram& program, const ViewUniforms& uniforms, const Camera& camera, const Pose& pose,
                 int x0, int y0) {
    glViewport(x0, y0, camera.width, camera.height);
    glScissor(x0, y0, camera.width, camera.height);
    set_uniform(program.id(), uniforms.camera_R_world, to_glm(Eigen::Matrix3d(pose.linear().transpose())));
    set_uniform(program.id(), uniforms.world_R_camera, to_glm(Eigen::Matrix3d(pose.linear())));
    set_uniform(program.id(), uniforms.eye, to_glm(Eigen::Vector3d(pose.translation() - mesh_.origin())));
    set_uniform(program.id(), uniforms.tile_origin, glm::vec2(float(x0), float(y0)));

    offsets_.clear();
    counts_.clear();
    const Frustum frustum(camera, pose);
    for (const std::int64_t chunk : mesh_.nonempty_chunks()) {
      if (!frustum.may_meet(mesh_.chunk_box(world_, chunk))) continue;
      offsets_.push_back(mesh_.index_offset(chunk));
      counts_.push_back(mesh_.index_count(chunk));
    }
    if (!offsets_.empty())
      glMultiDrawElements(GL_TRIANGLES, counts_.data(), GL_UNSIGNED_INT, offsets_.data(), GLsizei(offsets_.size()));
  }

  // The view frustum's planes (with a pixel of slack) as camera-frame half-spaces, for culling chunk boxes.
  struct Frustum {
    Frustum(const Camera& camera, const Pose& pose) : camera_T_world(pose.inverse()), near(camera.near),
                                                       far(camera.far) {
      left = (-1.5 - camera.cx) / camera.fx;
      right = (camera.width + 0.5 - camera.cx) / camera.fx;
      top = (-1.5 - camera.cy) / camera.fy;
      bottom = (camera.height + 0.5 - camera.cy) / camera.fy;
    }
    bool may_meet(const Eigen::AlignedBox3d& box) const {
      // A plane culls the box when all eight corners lie outside it.
      int outside[6] = {0, 0, 0, 0, 0, 0};
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d p = camera_T_world * box.corner(Eigen::AlignedBox3d::CornerType(c));
        outside[0] += p.z() < near - 1e-6;
        outside[1] += p.z() > far + 1e-6;
        outside[2] += p.x() < left * p.z();
        outside[3] += p.x() > right * p.z();
        outside[4] += p.y() < top * p.z();
        outside[5] += p.y() > bottom * p.z();
      }
      return std::none_of(std::begin(outside), std::end(outside), [](int n) { return n == 8; });
    }
    Eigen::Isometry3d camera_T_world;
    double near, far, left, right, top, bottom;
  };

  // One dispatch over every view of the batch; reads back only the counts.
  void count_views(const Camera& camera, const Atlas& layout, std::size_t views, std::uint32_t slots,
                   std::vector<std::uint32_t>& counts) {
    const GlProgram& program = slots <= kSharedSlots ? count_program_ : count_global_program_;
    const GLsizeiptr bytes = GLsizeiptr(views * slots * sizeof(std::uint32_t));
    if (counts_buffer_bytes_ < bytes) {
      counts_buffer_ = create_buffer();
      glNamedBufferStorage(counts_buffer_.id(), bytes, nullptr, GL_DYNAMIC_STORAGE_BIT | GL_MAP_READ_BIT);
      counts_buffer_bytes_ = bytes;
    }
    const GLuint zero = 0;
    glClearNamedBufferSubData(counts_buffer_.id(), GL_R32UI, 0, bytes, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glUseProgram(program.id());
    glBindImageTexture(0, atlas_->labels.id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32UI);
    glBindBufferRange(GL_SHADER_STORAGE_BUFFER, 1, counts_buffer_.id(), 0, bytes);
    set_uniform(program, "view_size", glm::ivec2(camera.width, camera.height));
    set_uniform(program, "tiles_x", GLint(layout.tiles_x));
    set_uniform(program, "slots", GLuint(slots));
    glDispatchCompute(GLuint((camera.height + kCountRows - 1) / kCountRows), 1, GLuint(views));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(counts_buffer_.id(), 0, bytes, counts.data());
    glUseProgram(0);
  }

  void finish_counts(const std::uint32_t* bins, const EvaluateOptions& options, ViewCounts& counts) const {
    counts_from_histogram(std::span<const std::uint32_t, 5>(bins, kClassSlots),
                          {bins + kClassSlots, mesh_.ids().size()}, mesh_.ids(), options, counts);
  }

  const World& world_;
  int threads_;
  tbb::task_arena arena_;
  EglContext context_;  // declared before every GL object so that it outlives them
  GlProgram labels_program_, render_program_, count_program_, count_global_program_;
  std::optional<ViewUniforms> labels_uniforms_, render_uniforms_;
  GpuMesh mesh_;
  bool built_ = false;
  GLint max_texture_size_ = 0;
  GLint64 max_storage_block_ = 0;
  std::optional<RenderTarget> atlas_, single_;
  GlBuffer counts_buffer_;
  GLsizeiptr counts_buffer_bytes_ = 0;
  std::vector<const void*> offsets_;
  std::vector<GLsizei> counts_;
  // Volumetric visibility on the GPU: the grid is made on the first volumetric evaluate.
  std::optional<GlVoxelGrid> grid_;
  GlSegmentVisibility visibility_;
  // The solid/non-solid faces for the bounds that settle most volumetric candidates on the CPU
  // (engine/occlusion_bounds.h), brought up to date on each volumetric evaluate.
  FaceMesh occluders_{FaceSet::occluders};
  bool cpu_volumetric_ = false;  // the grid does not fit this driver
};

}  // namespace

std::unique_ptr<Evaluator> make_egl_raster_evaluator(const World& world, const BackendOptions& options) {
  return std::make_unique<EglRasterEvaluator>(world, options);
}

}  // namespace vantage
