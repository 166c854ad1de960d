// The Embree backend: the world's boundary faces, greedily merged into quads (engine/face_mesh.h), ray cast with
// Embree 3 in packets of 16 rays (4×4 pixel tiles), a tile row's packets handed over as one coherent stream.
//
// It follows the reference's semantics exactly (see engine/view_counting.h): a pixel's surface is the first
// free/non-free boundary at depth t in [near, far], in either orientation (no back-face culling, so a near plane
// that cuts through solid sees the back faces). Embree finds the face in single precision; the depth is then
// recomputed in double from the face's plane, so that range limits and near/far cut where the reference cuts.
// Volumetric visibility: the exact walk of every CPU backend (engine/segment_visibility.h) for the candidates that
// the per-view bounds of the solid/non-solid boundary faces (engine/occlusion_bounds.h) leave unsettled.
//
// One Embree geometry per 32³-voxel chunk, with geometry id = chunk index, so a world change replaces only the
// geometries of the chunks it touched before the scene is recommitted.
#include "engine/backends/backends.h"
#include "engine/error.h"
#include "engine/face_mesh.h"
#include "engine/memory_budget.h"
#include "engine/segment_visibility.h"
#include "engine/thread_scratch.h"
#include "engine/view_counting.h"

#include <embree3/rtcore.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <thread>

namespace vantage {
namespace {

constexpr int kTile = 4;  // 4×4 pixels = one packet of 16 rays
constexpr int kPacket = kTile * kTile;
constexpr float kInfinityF = std::numeric_limits<float>::infinity();

// Scene settings, measured (CPU time per 160×120 view, one thread) on a 6×4×1.5 m room at 5 cm with obstacles:
// LOW build quality traverses these few, large quads ~15 % faster than MEDIUM or HIGH (the spatial splits of
// HIGH do not pay off); DYNAMIC costs no traversal time and makes rebuilds after world changes cheaper. ROBUST
// costs ~9 % but is needed: without it, rays through a quad's diagonal (common in symmetric views) slip through
// the gap between its two triangles.
const RTCSceneFlags kSceneFlags = RTCSceneFlags(int(RTC_SCENE_FLAG_DYNAMIC) | int(RTC_SCENE_FLAG_ROBUST));
constexpr RTCBuildQuality kSceneQuality = RTC_BUILD_QUALITY_LOW;

// Denormal floats slow Embree's traversal down by orders of magnitude on x86; every worker flushes them, and
// restores the caller's mode afterwards so the setting does not leak into the rest of the program.
class FlushDenormals {
 public:
  FlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

// Embree's error codes by name (rtcore_device.h), for messages a user can act on.
std::string embree_error_name(RTCError error) {
  switch (error) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY (out of memory)";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU (this CPU lacks SSE2)";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "error code " + std::to_string(int(error));
}

void check_device(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("Embree failed in ") + what + ": " + embree_error_name(error));
}

// What a ray needs to know about the face it hit, beyond Embree's single-precision t.
struct FaceInfo {
  double plane;  // world coordinate of the face's plane along `axis`
  Cell cell;
  std::uint8_t axis;
};

// One face set as an Embree scene: a quad geometry per chunk that has faces.
class FaceScene {
 public:
  FaceScene(RTCDevice device, FaceSet set) : device_(device), mesh_(set), scene_(rtcNewScene(device)) {
    check_device(device_, "rtcNewScene");
    rtcSetSceneFlags(scene_, kSceneFlags);
    rtcSetSceneBuildQuality(scene_, kSceneQuality);
  }
  ~FaceScene() { rtcReleaseScene(scene_); }
  FaceScene(const FaceScene&) = delete;
  FaceScene& operator=(const FaceScene&) = delete;

  // Re-meshes the chunks changed since the last call and recommits the scene; cheap when nothing changed.
  void update(const World& world) {
    const bool first = !built_;
    const std::vector<std::int64_t> stale = mesh_.update(world);
    if (first) faces_.assign(std::size_t(mesh_.chunk_count()), {});
    for (const std::int64_t chunk : stale) replace_chunk(world, chunk);
    if (first || !stale.empty()) {
      rtcCommitScene(scene_);
      check_device(device_, "rtcCommitScene");
    }
    built_ = true;
  }

  RTCScene scene() const { return scene_; }
  const FaceInfo& face(unsigned geometry, unsigned primitive) const { return faces_[geometry][primitive]; }
  std::size_t quad_count() const { return mesh_.quad_count(); }
  bool built() const { return built_; }

 private:
  void replace_chunk(const World& world, std::int64_t chunk) {
    const unsigned id = unsigned(chunk);
    std::vector<FaceInfo>& faces = faces_[std::size_t(chunk)];
    if (!faces.empty()) rtcDetachGeometry(scene_, id);
    faces.clear();
    const std::vector<FaceQuad>& quads = mesh_.chunk_quads(chunk);
    if (quads.empty()) return;

    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_QUAD);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                                 RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                                 4 * quads.size()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                                   RTC_FORMAT_UINT4, 4 * sizeof(unsigned),
                                                                   quads.size()));
    check_device(device_, "rtcSetNewGeometryBuffer");
    faces.reserve(quads.size());
    for (std::size_t q = 0; q < quads.size(); ++q) {
      for (int c = 0; c < 4; ++c) {
        for (int axis = 0; axis < 3; ++axis) vertices[12 * q + 3 * c + axis] = float(quads[q].corners[c][axis]);
        indices[4 * q + c] = unsigned(4 * q + c);
      }
      // The plane's coordinate computed as the mesher placed it, in double.
      faces.push_back({world.origin()[quads[q].axis] + quads[q].plane * world.resolution(), quads[q].cell,
                       std::uint8_t(quads[q].axis)});
    }
    rtcSetGeometryBuildQuality(geometry, kSceneQuality);
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(scene_, geometry, id);
    rtcReleaseGeometry(geometry);
    check_device(device_, "rtcAttachGeometryByID");
  }

  RTCDevice device_;
  FaceMesh mesh_;
  RTCScene scene_;
  bool built_ = false;
  std::vector<std::vector<FaceInfo>> faces_;  // [geometry id = chunk][primitive id]
};

// The camera-frame parts of every pixel's ray, shared by all poses of a batch, laid out per packet lane so that
// filling a packet vectorises: lane l of the packet of tile (column, row) is pixel (4 column + l % 4, 4 row + l / 4)
// with direction (x, y, 1). A pinhole's x depends on the column only and its y on the row only, so one table of
// each serves every tile; a distorted camera's x and y depend on both, so each tile has its own. |R·d| = |d| for a
// rotation R, so the norms, and the depths at which a pixel's class can change, are per camera too.
struct PixelRays {
  explicit PixelRays(const Camera& camera)
      : tile_columns((camera.width + kTile - 1) / kTile), tile_rows((camera.height + kTile - 1) / kTile),
        per_tile(camera.distorted()) {
    // A pinhole's rays are cheap to recompute; a distorted camera's each take a lens inversion, so are kept.
    if (per_tile) {
      distorted_direction.reserve(std::size_t(camera.pixel_count()));
      for (int j = 0; j < camera.height; ++j)
        for (int i = 0; i < camera.width; ++i) distorted_direction.push_back(camera.ray_direction(i, j));
    }
    // Lanes beyond the image border are inactive; they get the ray of the nearest pixel inside.
    const auto lane_ray = [&](int column, int row, int lane) {
      return direction(camera, std::min(column * kTile + lane % kTile, camera.width - 1),
                       std::min(row * kTile + lane / kTile, camera.height - 1));
    };
    const int x_tables = per_tile ? tile_rows : 1, y_tables = per_tile ? tile_columns : 1;
    lane_x.resize(std::size_t(x_tables) * std::size_t(tile_columns) * kPacket);
    lane_y.resize(std::size_t(y_tables) * std::size_t(tile_rows) * kPacket);
    for (int row = 0; row < x_tables; ++row)
      for (int column = 0; column < tile_columns; ++column)
        for (int lane = 0; lane < kPacket; ++lane)
          lane_x[std::size_t(x_lanes_offset(column, row) + lane)] = float(lane_ray(column, row, lane).x());
    for (int column = 0; column < y_tables; ++column)
      for (int row = 0; row < tile_rows; ++row)
        for (int lane = 0; lane < kPacket; ++lane)
          lane_y[std::size_t(y_lanes_offset(column, row) + lane)] = float(lane_ray(column, row, lane).y());
    // Embree's single-precision depth is good to ~1e-6 relative; a depth this far inside [near, far] and the
    // recognition range gets the same class as the exact one, so its double-precision refinement can be skipped.
    constexpr double kMargin = 1e-4;
    for (int j = 0; j < camera.height; ++j)
      for (int i = 0; i < camera.width; ++i) {
        const double n = direction(camera, i, j).norm();
        norm.push_back(n);
        safe_from.push_back(float(std::max(camera.near, camera.min_range / n) * (1 + kMargin) + kMargin));
        safe_to.push_back(float(std::min(camera.far, camera.max_range / n) * (1 - kMargin)));
      }
  }
  // Bytes per pixel of the tables above, for the memory check before making them.
  static std::uint64_t bytes_per_pixel(const Camera& camera) {
    return sizeof(double) + 2 * sizeof(float) + (camera.distorted() ? 2 * sizeof(float) + sizeof(Eigen::Vector3d) : 0);
  }
  // camera.ray_direction(i, j) of the camera these rays were made for.
  Eigen::Vector3d direction(const Camera& camera, int i, int j) const {
    if (distorted_direction.empty()) return camera.ray_direction(i, j);
    return distorted_direction[std::size_t(j) * std::size_t(camera.width) + std::size_t(i)];
  }
  // The kPacket x (y) parts of the rays of tile (column, row).
  const float* x_lanes(int column, int row) const { return &lane_x[std::size_t(x_lanes_offset(column, row))]; }
  const float* y_lanes(int column, int row) const { return &lane_y[std::size_t(y_lanes_offset(column, row))]; }
  int tile_columns, tile_rows;
  bool per_tile;                         // tables per tile (a distorted camera) or per column and row (a pinhole)
  std::vector<float> lane_x, lane_y;
  std::vector<Eigen::Vector3d> distorted_direction;  // per pixel, row-major, for a distorted camera only
  std::vector<double> norm;              // per pixel, row-major
  std::vector<float> safe_from, safe_to;  // per pixel: depths strictly between them need no refinement

 private:
  std::int64_t x_lanes_offset(int column, int row) const {
    return (std::int64_t(per_tile ? row : 0) * tile_columns + column) * kPacket;
  }
  std::int64_t y_lanes_offset(int column, int row) const {
    return (std::int64_t(per_tile ? column : 0) * tile_rows + row) * kPacket;
  }
};

constexpr double kNoHit = std::numeric_limits<double>::infinity();

class EmbreeEvaluator final : public Evaluator {
 public:
  EmbreeEvaluator(const World& world, int threads)
      : world_(world), threads_(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()))),
        arena_(threads_) {
    // No "threads=N" in the device config: Embree turns it into a process-wide tbb::global_control that caps every
    // TBB user (the other backends included) while the device lives. The arena bounds our traversal, and Embree's
    // BVH builds run inside it too (rtcCommitScene is called in arena_.execute).
    device_ = rtcNewDevice(nullptr);
    if (!device_)
      throw std::runtime_error("Embree could not create a device: " + embree_error_name(rtcGetDeviceError(nullptr)));
    visible_.emplace(device_, FaceSet::visible);
  }
  ~EmbreeEvaluator() override {
    visible_.reset();
    rtcReleaseDevice(device_);
  }
  EmbreeEvaluator(const EmbreeEvaluator&) = delete;
  EmbreeEvaluator& operator=(const EmbreeEvaluator&) = delete;

  std::string name() const override { return "embree"; }

  std::string description() const override {
    auto property = [&](RTCDeviceProperty p) { return std::to_string(rtcGetDeviceProperty(device_, p)); };
    std::string text = "Embree " + property(RTC_DEVICE_PROPERTY_VERSION_MAJOR) + "." +
                       property(RTC_DEVICE_PROPERTY_VERSION_MINOR) + "." +
                       property(RTC_DEVICE_PROPERTY_VERSION_PATCH) + ", " + std::to_string(threads_) +
                       " threads, 4x4-ray packets";
    text += visible_->built() ? ", " + std::to_string(visible_->quad_count()) + " visible quads" : ", not built yet";
    if (occluders_built_) text += ", " + std::to_string(occluders_.quad_count()) + " occluder quads";
    return text;
  }

  std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                   const EvaluateOptions& options) override {
    camera.validate();
    std::vector<ViewCounts> results(poses.size());
    arena_.execute([&] {
      sync(options.pixel_counts, options.volumetric && options.occlusion);
      for (std::size_t p = 0; p < poses.size(); ++p) results[p].status = classify_pose(world_, poses[p]);

      // Work items are (pose, tile row) so that one pose alone still spreads over every thread.
      const int tile_rows = (camera.height + kTile - 1) / kTile;
      const PixelRays& rays = pixel_rays(camera);
      std::vector<PixelTally> tallies(options.pixel_counts ? poses.size() * std::size_t(tile_rows) : 0);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tallies.size()), [&](const auto& range) {
        FlushDenormals flush;
        for (std::size_t item = range.begin(); item != range.end(); ++item) {
          const std::size_t p = item / std::size_t(tile_rows);
          if (results[p].status != PoseStatus::ok) continue;
          PixelTally& tally = tallies[item];
          trace_tile_row(camera, rays, poses[p], int(item % std::size_t(tile_rows)), false,
                         [&](int, int, PixelClass pixel_class, std::uint16_t landmark_id, double, double) {
                           tally.add(pixel_class, landmark_id);
                         });
        }
      });

      tbb::parallel_for(std::size_t(0), poses.size(), [&](std::size_t p) {
        ViewCounts& counts = results[p];
        if (counts.status != PoseStatus::ok) return;
        if (options.pixel_counts) {
          PixelTally total;
          for (int row = 0; row < tile_rows; ++row) total.merge(tallies[p * std::size_t(tile_rows) + std::size_t(row)]);
          total.finish(options, counts);
        }
        if (options.volumetric) {
          FlushDenormals flush;
          const Eigen::Vector3d eye = poses[p].translation();
          count_volumetric(world_, camera, poses[p], options,
                           [&](std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
                             centre_visibility(world_, eye, candidates, visible);
                           },
                           counts, &occluders_);
        }
      });
    });
    return results;
  }

  LabelImage render(const Camera& camera, const Pose& pose) override {
    LabelImage image = background_image(world_, camera, pose);
    arena_.execute([&] {
      sync(true, false);
      const int tile_rows = (camera.height + kTile - 1) / kTile;
      const PixelRays& rays = pixel_rays(camera);
      tbb::parallel_for(0, tile_rows, [&](int row) {
        FlushDenormals flush;
        trace_tile_row(camera, rays, pose, row, true,
                       [&](int i, int j, PixelClass pixel_class, std::uint16_t landmark_id, double t,
                           double direction_norm) {
          const std::size_t k = std::size_t(j) * std::size_t(camera.width) + std::size_t(i);
          image.classes[k] = pixel_class;
          if (t == kNoHit) return;
          image.depths[k] = float(t);
          image.ranges[k] = float(t * direction_norm);
          image.landmark_ids[k] = landmark_id;
        });
      });
    });
    return image;
  }

  std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                std::span<const Eigen::Vector3d> points) override {
    camera.validate();
    std::vector<PointVisibility> results(poses.size());
    arena_.execute([&] {
      tbb::parallel_for(std::size_t(0), poses.size(), [&](std::size_t p) {
        FlushDenormals flush;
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
  // Brings what a call needs up to the world's version (each catches up on its own changes when it is next
  // needed): the visible faces' scene for pixels, the occluder faces for the bounds of volumetric counts.
  void sync(bool need_visible, bool need_occluders) {
    if (need_visible) visible_->update(world_);
    if (need_occluders) {
      occluders_.update(world_);
      occluders_built_ = true;
    }
  }

  // Casts the packets of one row of 4×4 tiles and reports each pixel's class, landmark id, depth t (kNoHit for
  // background) and |direction|.
  // exact_depth: refine every depth in double precision (for images), not only those near a class boundary.
  template <typename Report>
  void trace_tile_row(const Camera& camera, const PixelRays& rays, const Pose& pose, int tile_row, bool exact_depth,
                      const Report& report) const {
    const Eigen::Vector3d eye = pose.translation();
    const Eigen::Matrix3d& r = pose.linear();
    // Embree cuts in single precision; a margin keeps faces that double precision puts inside [near, far], and
    // resolve() drops those it puts outside. tnear stays >= 0: Embree deactivates rays with tnear < 0.
    const float t_near = float(std::max(0.0, camera.near - 1e-4 * std::max(1.0, camera.near)));
    const float t_far = float(camera.far + 1e-4 * std::max(1.0, camera.far));
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

    const float rf[3][3] = {{float(r(0, 0)), float(r(0, 1)), float(r(0, 2))},
                            {float(r(1, 0)), float(r(1, 1)), float(r(1, 2))},
                            {float(r(2, 0)), float(r(2, 1)), float(r(2, 2))}};
    const int j0 = tile_row * kTile;
    // One stream of packets per tile row: Embree traverses a coherent stream faster than packet by packet.
    struct PacketsTag;
    std::vector<RTCRayHit16>& packets = thread_scratch<PacketsTag, std::vector<RTCRayHit16>>();
    packets.resize(std::size_t(rays.tile_columns));
    for (int column = 0; column < rays.tile_columns; ++column) {
      const int i0 = column * kTile;
      const float* x = rays.x_lanes(column, tile_row);
      const float* y = rays.y_lanes(column, tile_row);
      RTCRayHit16& packet = packets[std::size_t(column)];
      // One simple loop per field, so that the compiler vectorises them.
      for (int lane = 0; lane < kPacket; ++lane)
        packet.ray.dir_x[lane] = rf[0][0] * x[lane] + rf[0][1] * y[lane] + rf[0][2];
      for (int lane = 0; lane < kPacket; ++lane)
        packet.ray.dir_y[lane] = rf[1][0] * x[lane] + rf[1][1] * y[lane] + rf[1][2];
      for (int lane = 0; lane < kPacket; ++lane)
        packet.ray.dir_z[lane] = rf[2][0] * x[lane] + rf[2][1] * y[lane] + rf[2][2];
      std::fill_n(packet.ray.org_x, kPacket, float(eye.x()));
      std::fill_n(packet.ray.org_y, kPacket, float(eye.y()));
      std::fill_n(packet.ray.org_z, kPacket, float(eye.z()));
      std::fill_n(packet.ray.tnear, kPacket, t_near);
      std::fill_n(packet.ray.tfar, kPacket, t_far);
      std::fill_n(packet.ray.time, kPacket, 0.0f);
      std::fill_n(packet.ray.mask, kPacket, ~0u);
      std::fill_n(packet.ray.flags, kPacket, 0u);
      std::fill_n(packet.hit.geomID, kPacket, RTC_INVALID_GEOMETRY_ID);
      std::fill_n(packet.hit.instID[0], kPacket, RTC_INVALID_GEOMETRY_ID);
      for (int lane = 0; lane < kPacket; ++lane) {
        if (i0 + lane % kTile < camera.width && j0 + lane / kTile < camera.height) continue;
        packet.ray.tnear[lane] = kInfinityF;  // how a stream marks a ray beyond the image border inactive
        packet.ray.tfar[lane] = -kInfinityF;
      }
    }
    rtcIntersectNM(visible_->scene(), &context, reinterpret_cast<RTCRayHitN*>(packets.data()), kPacket,
                   unsigned(rays.tile_columns), sizeof(RTCRayHit16));
    for (int column = 0; column < rays.tile_columns; ++column) {
      const int i0 = column * kTile;
      RTCRayHit16& packet = packets[std::size_t(column)];
      for (int lane = 0; lane < kPacket; ++lane) {
        const int i = i0 + lane % kTile, j = j0 + lane / kTile;
        if (i >= camera.width || j >= camera.height) continue;
        const double norm = rays.norm[std::size_t(j) * std::size_t(camera.width) + std::size_t(i)];
        if (packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
          report(i, j, PixelClass::background, std::uint16_t(0), kNoHit, norm);
          continue;
        }
        Cell cell;
        const std::size_t k = std::size_t(j) * std::size_t(camera.width) + std::size_t(i);
        double t = packet.ray.tfar[lane];
        if (exact_depth || !(packet.ray.tfar[lane] > rays.safe_from[k] && packet.ray.tfar[lane] < rays.safe_to[k])) {
          t = resolve(eye, r * rays.direction(camera, i, j), camera, packet.ray.tfar[lane], packet.hit.geomID[lane],
                      packet.hit.primID[lane], cell);
        } else {
          cell = visible_->face(packet.hit.geomID[lane], packet.hit.primID[lane]).cell;
        }
        const PixelClass pixel_class = classify_pixel(camera, t != kNoHit, t, norm, cell);
        report(i, j, pixel_class, pixel_class == PixelClass::landmark ? cell.landmark_id : std::uint16_t(0), t, norm);
      }
    }
  }

  // The depth of the hit in double precision, from the face's plane (kNoHit for background); sets `cell`. A face
  // just before near (in double) passes the ray on to the next face, one beyond far makes it background.
  double resolve(const Eigen::Vector3d& eye, const Eigen::Vector3d& direction, const Camera& camera, float t_hit,
                 unsigned geometry, unsigned primitive, Cell& cell) const {
    for (int attempt = 0; attempt < 64; ++attempt) {
      const FaceInfo& face = visible_->face(geometry, primitive);
      const double d = direction[face.axis];
      const double t = d != 0.0 ? (face.plane - eye[face.axis]) / d : double(t_hit);
      if (t > camera.far) return kNoHit;
      if (t >= camera.near) {
        cell = face.cell;
        return t;
      }
      RTCRayHit ray;
      ray.ray.org_x = float(eye.x());
      ray.ray.org_y = float(eye.y());
      ray.ray.org_z = float(eye.z());
      ray.ray.dir_x = float(direction.x());
      ray.ray.dir_y = float(direction.y());
      ray.ray.dir_z = float(direction.z());
      ray.ray.tnear = std::nextafter(t_hit, kInfinityF);
      ray.ray.tfar = float(camera.far + 1e-4 * std::max(1.0, camera.far));
      ray.ray.time = 0.0f;
      ray.ray.mask = ~0u;
      ray.ray.id = 0;
      ray.ray.flags = 0;
      ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      ray.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      rtcIntersect1(visible_->scene(), &context, &ray);
      if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID) return kNoHit;
      t_hit = ray.ray.tfar;
      geometry = ray.hit.geomID;
      primitive = ray.hit.primID;
    }
    return kNoHit;  // 64 faces within a hair of the near plane: a degenerate world; treat the ray as unblocked
  }

  // The per-pixel ray tables of the last few cameras: a robot renders the same two or three cameras frame after
  // frame, and remaking a VGA table each time (a third of a 640x480 render) is wasted.
  const PixelRays& pixel_rays(const Camera& camera) {
    for (const auto& [known, rays] : pixel_rays_)
      if (known == camera) return *rays;
    if (pixel_rays_.size() == 4) pixel_rays_.erase(pixel_rays_.begin());
    check_memory_estimate("", "memory", std::uint64_t(camera.pixel_count()) * PixelRays::bytes_per_pixel(camera),
                          "embree's per-pixel rays of a " + std::to_string(camera.width) + " x " +
                              std::to_string(camera.height) + " camera");
    pixel_rays_.emplace_back(camera, std::make_unique<const PixelRays>(camera));
    return *pixel_rays_.back().second;
  }

  const World& world_;
  std::vector<std::pair<Camera, std::unique_ptr<const PixelRays>>> pixel_rays_;
  int threads_;
  tbb::task_arena arena_;
  RTCDevice device_ = nullptr;
  std::optional<FaceScene> visible_;
  FaceMesh occluders_{FaceSet::occluders};
  bool occluders_built_ = false;
};

}  // namespace

std::unique_ptr<Evaluator> make_embree_evaluator(const World& world, const BackendOptions& options) {
  return std::make_unique<EmbreeEvaluator>(world, options.threads);
}

}  // namespace vantage
