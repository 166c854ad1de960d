// The Evaluator interface: a world, a camera and a batch of poses in; per pose a status and counts out (or, for a
// batch of points, which are in view and which hidden).
//
// Every backend (reference, embree, and later egl) implements this one interface and runs the same
// parameterised tests (tests/backend_conformance_test.cpp), so that they can be swapped by name at run time.
#pragma once

#include "engine/camera.h"
#include "engine/world.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vantage {

class SeenVoxels;  // engine/seen_voxels.h

enum class PoseStatus { ok, inside_occupied, inside_unknown, outside_world, invalid_pose };
std::string to_string(PoseStatus status);

// What a pixel sees.
enum class PixelClass : std::uint8_t { background = 0, unknown = 1, occupied = 2, landmark = 3, out_of_range = 4 };
std::string to_string(PixelClass pixel_class);

// Range weighting g(range) of the volumetric weighted sum.
enum class RangeWeighting {
  none,      // g = 1
  gaussian,  // paper 000, eq. 1: exp(−(r − m)²/(2σ²)), m = (min_range + max_range)/2, σ = (max_range − min_range)/2
};
RangeWeighting range_weighting_from_name(std::string_view name);  // "none" | "gaussian"; throws InputError
double range_weight(RangeWeighting weighting, const Camera& camera, double range);
// Paper 000, eq. 1: exp(−(range − m)² / (2σ²)) with m, σ the middle and half width of [min_range, max_range].
double recognition_weight(double min_range, double max_range, double range);

struct EvaluateOptions {
  // Ids with at least this many pixels count towards distinct_landmarks.
  std::uint32_t landmark_min_px = 1;
  // unknown_voxels and weighted_sum cost a visibility test per candidate voxel; planners that only need pixel
  // counts turn them off.
  bool volumetric = true;
  RangeWeighting range_weighting = RangeWeighting::none;
  // The pixel fields (the render of each view); planners that rate by volumetric counts alone turn them off,
  // and they are then all zero. A pose's status is set either way.
  bool pixel_counts = true;
  // false: the volumetric counts ignore occlusion, every candidate voxel in the frustum and range counting as
  // visible. That is an upper bound of the true counts for the cost of the enumeration alone (no visibility
  // test); planners use it to skip candidates that cannot win (see planners/visibility_map/object_search.cpp).
  bool occlusion = true;
  // Marginal counts: the voxels in `seen` (those earlier views saw: engine/seen_voxels.h) count towards neither
  // unknown_voxels nor weighted_sum, so each pose is scored by what it adds to those views. It must be shaped like
  // the evaluator's world and outlive the call. The pixel fields are not marginal.
  const SeenVoxels* seen = nullptr;
  // Lists in ViewCounts::counted_voxels the voxels the volumetric counts counted (to grow a SeenVoxels from).
  bool list_counted = false;
};

struct ViewCounts {
  PoseStatus status = PoseStatus::ok;
  std::uint64_t unknown_px = 0;
  std::uint64_t occupied_px = 0;  // occupied, not landmark
  std::uint64_t landmark_px = 0;  // all landmark ids together
  std::uint64_t background_px = 0;
  std::uint64_t out_of_range_px = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> landmark_px_by_id;  // ascending id, non-zero counts only
  std::uint32_t distinct_landmarks = 0;
  // Distinct unknown voxels whose centre is in the view frustum, within the recognition range and not hidden
  // behind a solid (occupied or landmark) voxel (hidden or not with EvaluateOptions::occlusion off).
  std::uint64_t unknown_voxels = 0;
  // Σ w(v)·g(range) over the distinct visible voxels (visible as above, any label). Without a weight layer
  // w = 1 on unknown voxels and 0 elsewhere, so with g = 1 it equals unknown_voxels.
  double weighted_sum = 0.0;
  // With EvaluateOptions::list_counted: the voxels counted in unknown_voxels or weighted_sum, in no set order.
  std::vector<Eigen::Vector3i> counted_voxels;
};

// Per pose of Evaluator::point_visibility: its status and, per point (in the order given), whether the point is in
// view and whether it is hidden.
struct PointVisibility {
  PoseStatus status = PoseStatus::ok;  // not ok: in_view and hidden are all 0
  // 1: the point lies inside the world, projects into [−½, W−½) × [−½, H−½) and has depth in [near, far] (the
  // frustum rule of the volumetric candidates; the recognition range does not apply).
  std::vector<std::uint8_t> in_view;
  // 1: the segment from the optical centre to the centre of the voxel holding the point crosses a solid voxel
  // other than that voxel: the visibility rule of the volumetric counts, exactly. Computed for every point inside
  // the world, in view or not; 0 for a point outside the world's bounds.
  std::vector<std::uint8_t> hidden;
};

// A rendered view: per pixel its class, landmark id (0 unless landmark) and range (m; +inf for background).
struct LabelImage {
  int width = 0, height = 0;
  std::vector<PixelClass> classes;
  std::vector<std::uint16_t> landmark_ids;
  std::vector<float> ranges;
  std::vector<float> depths;  // camera z of the hit (m); +inf for background
};

// One evaluator serves one caller at a time (backends keep per-call scratch, caches and GL state); callers that
// score in parallel make one evaluator each.
class Evaluator {
 public:
  virtual ~Evaluator() = default;
  virtual std::string name() const = 0;
  // A human-readable description of the backend's library versions, devices and threads.
  virtual std::string description() const = 0;

  // Scores every pose. Changes made to the world since the last call are picked up incrementally.
  virtual std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                           const EvaluateOptions& options = {}) = 0;
  // Renders one view. Throws InputError for a pose whose status is not ok.
  virtual LabelImage render(const Camera& camera, const Pose& pose) = 0;
  // Per pose, which of `points` it has in view and which are hidden behind solid voxels (PointVisibility). Changes
  // made to the world since the last call are picked up, as by evaluate().
  virtual std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                        std::span<const Eigen::Vector3d> points) = 0;
};

// A backend that cannot run on this machine (e.g. no EGL display can be made). Not a bad input: the message says
// what was tried; tests skip on it.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A backend that failed while it ran (out of memory, a thread it could not start, an Embree device error, a GL
// context lost): not a bad input, and not a crash either. make_evaluator's evaluators throw it, naming the backend
// and the call, for every error other than InputError and BackendUnavailable.
class BackendFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How a backend is to run. Each field applies where the backend has a use for it and is ignored elsewhere. The engine
// reads nothing from the environment: the `vantage` command takes its defaults from VANTAGE_EGL_DEVICE and
// VANTAGE_REQUIRE_GPU.
struct BackendOptions {
  int threads = 0;                    // 0 = every core
  std::optional<int> egl_device{};    // GL backends: the EGL device (CUDA numbering where the driver tells it)
  bool require_gpu = false;           // GL backends: refuse a software renderer such as llvmpipe
  std::size_t compute_max_views = 0;  // egl-compute: views per dispatch at most (0 = the backend's own cap)
};

// The names make_evaluator accepts, in the order `vantage info` lists them.
std::vector<std::string> backend_names();
// Those that render a distorted camera (they trace each pixel's own ray); the others refuse one.
std::vector<std::string> backends_for_distorted_cameras();
// Whether the backend of that name renders through OpenGL (EGL): its evaluator's context is current on the thread
// that made it, so the evaluator is used on that thread only, and its description names the GL renderer.
bool backend_renders_through_gl(std::string_view name);
// InputError naming `camera_file` (field distortion_model) when `camera` is distorted and `backend` renders only
// pinholes; the message names the backends that take it.
void require_backend_for_camera(std::string_view backend, const Camera& camera, const std::string& camera_file = "");
// The evaluator keeps a reference to `world`: the world must outlive it. Throws InputError (no file; field, value
// and rule) for an unknown name, threads < 0 or egl_device < 0, and BackendUnavailable for a backend this machine
// cannot run (e.g. no EGL device `egl_device`, or only a software renderer with require_gpu).
std::unique_ptr<Evaluator> make_evaluator(std::string_view name, const World& world, const BackendOptions& options = {});

}  // namespace vantage
