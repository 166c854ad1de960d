// The parts of scoring a view that every backend shares, so that backends differ only in how they find the
// first surface along a ray and whether a point is hidden: the pose status, the class of a hit, the count
// accumulation, the enumeration of candidate voxels for the volumetric counts, and the point visibility query.
#pragma once

#include "engine/evaluator.h"

#include <array>
#include <functional>

namespace vantage {

class FaceMesh;  // engine/face_mesh.h

// ok, or why the pose cannot be scored (non-finite or non-orthonormal rotation, centre outside the world or in a
// non-free voxel).
PoseStatus classify_pose(const World& world, const Pose& pose);

// The class of a pixel whose ray first crosses a free/non-free boundary at depth t (the non-free side has `cell`);
// `hit == false` when the ray leaves the world or passes far first.
PixelClass classify_pixel(const Camera& camera, bool hit, double t, double direction_norm, Cell cell);

// The image render() fills: every pixel background, with no id and infinite range and depth, after checking that
// the pose can see (InputError naming the status otherwise).
LabelImage background_image(const World& world, const Camera& camera, const Pose& pose);

// Adds up pixel classes for one view.
class PixelTally {
 public:
  void add(PixelClass pixel_class, std::uint16_t landmark_id = 0) {
    ++class_px_[std::size_t(pixel_class)];
    if (pixel_class == PixelClass::landmark) landmark_ids_.push_back(landmark_id);
  }
  void merge(const PixelTally& other);
  // Writes the pixel fields of `counts` (not status, not the volumetric fields).
  void finish(const EvaluateOptions& options, ViewCounts& counts);

 private:
  std::uint64_t class_px_[5] = {0, 0, 0, 0, 0};
  std::vector<std::uint16_t> landmark_ids_;
};

// The pixel fields of `counts` from histograms made elsewhere (e.g. on a GPU): class_bins indexed by PixelClass,
// id_bins[k] = pixels of landmark ids[k]. Fills landmark_px_by_id ascending and distinct_landmarks as PixelTally
// does, and checks that the per-id pixels add up to the landmark pixels.
void counts_from_histogram(std::span<const std::uint32_t, 5> class_bins, std::span<const std::uint32_t> id_bins,
                           std::span<const std::uint16_t> ids, const EvaluateOptions& options, ViewCounts& counts);

// The ray through pixel (i, j) in world coordinates: unnormalised, t along it is the depth.
inline Eigen::Vector3d pixel_ray_world(const Camera& camera, const Pose& pose, int i, int j) {
  return pose.linear() * camera.ray_direction(i, j);
}

// A voxel whose centre lies in the view frustum (projects into the image rectangle [−½, W−½) × [−½, H−½), depth
// in [near, far]) and within the recognition range, and which counts towards the volumetric sums (unknown, or
// with a weight).
struct VolumetricCandidate {
  Eigen::Vector3i voxel;
  Eigen::Vector3d centre;
  double range;
  bool unknown;
  float weight;  // w(v): the weight layer's value, or 1 for unknown voxels when the world has no weight layer
  // The segment from the eye to the centre touches no solid voxel for t < free_until · 2^−kFreeUntilBits (t = 0 at
  // the eye, 1 at the centre), as the occlusion bounds found: a walk may start there. 0 when nothing is known.
  std::uint32_t free_until = 0;
};
inline constexpr int kFreeUntilBits = 20;

// Decides for each candidate whether the segment from the optical centre to its centre passes through the
// interior of a solid voxel other than the candidate itself (the rule of engine/segment_visibility.h); writes 1
// (visible) or 0 per candidate.
using VisibilityTest = std::function<void(std::span<const VolumetricCandidate>, std::span<std::uint8_t>)>;

// Inward normals, in the camera frame, of the four planes through the optical centre and the edges of the image
// rectangle [−½ − margin, W − ½ + margin] × [−½ − margin, H − ½ + margin] (pixels): a point p in front of the
// camera projects into that rectangle exactly when normal · p ≥ 0 for all four.
std::array<Eigen::Vector3d, 4> image_side_normals(const Camera& camera, double margin_px = 0.0);

// Fills unknown_voxels and weighted_sum of `counts` for a pose whose status is ok. With `occluders` (a
// FaceSet::occluders mesh up to date with the world), per-view depth bounds (engine/occlusion_bounds.h) settle
// most candidates, exactly as the walk would, and only the rest go to `is_visible`.
void count_volumetric(const World& world, const Camera& camera, const Pose& pose, const EvaluateOptions& options,
                      const VisibilityTest& is_visible, ViewCounts& counts, const FaceMesh* occluders = nullptr);

// A backend's visibility test as a VisibilityTest, for candidates seen from `eye` (in a free voxel).
using EyeVisibilityTest = std::function<void(const Eigen::Vector3d& eye, std::span<const VolumetricCandidate>,
                                             std::span<std::uint8_t>)>;

// Evaluator::point_visibility for one pose, shared by every backend: the pose's status (classify_pose); then, for a
// pose that can see, each point inside the world becomes a candidate of the voxel holding it (centre, range, label
// and weight of that voxel), in_view follows the frustum rule of count_volumetric's candidates applied to the point
// itself, and hidden is the negation of `is_visible`, called once on every such candidate, in view or not.
PointVisibility point_visibility_of_pose(const World& world, const Camera& camera, const Pose& pose,
                                         std::span<const Eigen::Vector3d> points, const EyeVisibilityTest& is_visible);

}  // namespace vantage
