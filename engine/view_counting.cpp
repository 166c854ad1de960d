#include "engine/view_counting.h"

#include "engine/error.h"
#include "engine/memory_budget.h"
#include "engine/occlusion_bounds.h"
#include "engine/seen_voxels.h"
#include "engine/thread_scratch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace vantage {

std::string to_string(PoseStatus status) {
  switch (status) {
    case PoseStatus::ok: return "ok";
    case PoseStatus::inside_occupied: return "inside_occupied";
    case PoseStatus::inside_unknown: return "inside_unknown";
    case PoseStatus::outside_world: return "outside_world";
    case PoseStatus::invalid_pose: return "invalid_pose";
  }
  return "?";
}

std::string to_string(PixelClass pixel_class) {
  switch (pixel_class) {
    case PixelClass::background: return "background";
    case PixelClass::unknown: return "unknown";
    case PixelClass::occupied: return "occupied";
    case PixelClass::landmark: return "landmark";
    case PixelClass::out_of_range: return "out_of_range";
  }
  return "?";
}

RangeWeighting range_weighting_from_name(std::string_view name) {
  if (name == "none") return RangeWeighting::none;
  if (name == "gaussian") return RangeWeighting::gaussian;
  throw InputError("", 0, "range-weighting", std::string(name), "one of: none, gaussian");
}

double recognition_weight(double min_range, double max_range, double range) {
  const double mean = 0.5 * (max_range + min_range);
  const double sigma = 0.5 * (max_range - min_range);
  const double d = range - mean;
  return std::exp(-d * d / (2.0 * sigma * sigma));
}

double range_weight(RangeWeighting weighting, const Camera& camera, double range) {
  if (weighting == RangeWeighting::none) return 1.0;
  // Needs a finite recognition range, which the CLI checks before it gets here.
  return recognition_weight(camera.min_range, camera.max_range, range);
}

PoseStatus classify_pose(const World& world, const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  if (!r.allFinite() || !pose.translation().allFinite()) return PoseStatus::invalid_pose;
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0)
    return PoseStatus::invalid_pose;
  const auto voxel = world.voxel_at(pose.translation());
  if (!voxel) return PoseStatus::outside_world;
  switch (world.at(*voxel).label) {
    case Label::free: return PoseStatus::ok;
    case Label::unknown: return PoseStatus::inside_unknown;
    case Label::occupied:
    case Label::landmark: return PoseStatus::inside_occupied;
  }
  return PoseStatus::invalid_pose;
}

PixelClass classify_pixel(const Camera& camera, bool hit, double t, double direction_norm, Cell cell) {
  if (!hit) return PixelClass::background;
  const double range = t * direction_norm;
  if (range < camera.min_range || range > camera.max_range) return PixelClass::out_of_range;
  switch (cell.label) {
    case Label::unknown: return PixelClass::unknown;
    case Label::occupied: return PixelClass::occupied;
    case Label::landmark: return PixelClass::landmark;
    case Label::free: break;
  }
  return PixelClass::background;  // a free "hit" cannot happen: backends only report free/non-free boundaries
}

LabelImage background_image(const World& world, const Camera& camera, const Pose& pose) {
  camera.validate();
  const PoseStatus status = classify_pose(world, pose);
  if (status != PoseStatus::ok) throw InputError("", 0, "pose", to_string(status), "a pose in a free voxel");
  LabelImage image;
  image.width = camera.width;
  image.height = camera.height;
  const std::size_t n = std::size_t(camera.pixel_count());
  check_memory_estimate("", "memory", n * (sizeof(PixelClass) + sizeof(std::uint16_t) + 2 * sizeof(float)),
                        "a label image of " + std::to_string(camera.width) + " x " + std::to_string(camera.height) +
                            " pixels");
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  image.classes.assign(n, PixelClass::background);
  image.landmark_ids.assign(n, 0);
  image.ranges.assign(n, kInfinity);
  image.depths.assign(n, kInfinity);
  return image;
}

void PixelTally::merge(const PixelTally& other) {
  for (int c = 0; c < 5; ++c) class_px_[c] += other.class_px_[c];
  landmark_ids_.insert(landmark_ids_.end(), other.landmark_ids_.begin(), other.landmark_ids_.end());
}

void PixelTally::finish(const EvaluateOptions& options, ViewCounts& counts) {
  counts.background_px = class_px_[std::size_t(PixelClass::background)];
  counts.unknown_px = class_px_[std::size_t(PixelClass::unknown)];
  counts.occupied_px = class_px_[std::size_t(PixelClass::occupied)];
  counts.landmark_px = class_px_[std::size_t(PixelClass::landmark)];
  counts.out_of_range_px = class_px_[std::size_t(PixelClass::out_of_range)];
  std::sort(landmark_ids_.begin(), landmark_ids_.end());
  counts.landmark_px_by_id.clear();
  counts.distinct_landmarks = 0;
  for (std::size_t i = 0; i < landmark_ids_.size();) {
    std::size_t j = i;
    while (j < landmark_ids_.size() && landmark_ids_[j] == landmark_ids_[i]) ++j;
    counts.landmark_px_by_id.emplace_back(landmark_ids_[i], std::uint64_t(j - i));
    if (j - i >= options.landmark_min_px) ++counts.distinct_landmarks;
    i = j;
  }
}

void counts_from_histogram(std::span<const std::uint32_t, 5> class_bins, std::span<const std::uint32_t> id_bins,
                           std::span<const std::uint16_t> ids, const EvaluateOptions& options, ViewCounts& counts) {
  counts.background_px = class_bins[std::size_t(PixelClass::background)];
  counts.unknown_px = class_bins[std::size_t(PixelClass::unknown)];
  counts.occupied_px = class_bins[std::size_t(PixelClass::occupied)];
  counts.landmark_px = class_bins[std::size_t(PixelClass::landmark)];
  counts.out_of_range_px = class_bins[std::size_t(PixelClass::out_of_range)];
  counts.landmark_px_by_id.clear();
  std::uint64_t per_id_total = 0;
  for (std::size_t k = 0; k < ids.size() && k < id_bins.size(); ++k)
    if (id_bins[k] != 0) {
      counts.landmark_px_by_id.emplace_back(ids[k], id_bins[k]);
      per_id_total += id_bins[k];
    }
  std::sort(counts.landmark_px_by_id.begin(), counts.landmark_px_by_id.end());
  counts.distinct_landmarks = std::uint32_t(
      std::count_if(counts.landmark_px_by_id.begin(), counts.landmark_px_by_id.end(),
                    [&](const auto& entry) { return entry.second >= options.landmark_min_px; }));
  if (per_id_total != counts.landmark_px)
    throw std::logic_error("per-id landmark pixels " + std::to_string(per_id_total) + " != landmark pixels " +
                           std::to_string(counts.landmark_px));
}

namespace {

// The axis-aligned box around the view frustum, cut at the deepest depth that can still count.
Eigen::AlignedBox3d frustum_box(const Camera& camera, const Pose& pose, double max_depth) {
  Eigen::AlignedBox3d box(pose.translation());
  // The rays through the image lie in the pyramid over this box of normalised coordinates (its corners are the
  // image's for a pinhole; a distorted image's border bulges, and the box holds it).
  const NormalisedBounds b = normalised_image_bounds(camera);
  for (const double x : {b.x_min, b.x_max})
    for (const double y : {b.y_min, b.y_max}) box.extend(pose * (Eigen::Vector3d(x, y, 1.0) * max_depth));
  return box;
}

// The frustum rule of volumetric candidates, for a point `p` in the camera frame: depth in [near, far] and a
// projection (through the lens, for a distorted camera) into [−½, W−½) × [−½, H−½).
inline bool in_frustum(const Camera& camera, const Eigen::Vector3d& p) {
  if (p.z() < camera.near || p.z() > camera.far) return false;
  const std::optional<Eigen::Vector2d> pixel = camera.project(p);
  if (!pixel) return false;
  const double u = pixel->x(), v = pixel->y();
  const double u_min = -0.5, u_max = camera.width - 0.5, v_min = -0.5, v_max = camera.height - 0.5;
  return !(u < u_min || u >= u_max || v < v_min || v >= v_max);
}

}  // namespace

std::array<Eigen::Vector3d, 4> image_side_normals(const Camera& camera, double margin_px) {
  if (camera.distorted()) {
    // Planes x = x_min z, ... of the bounding box of the image's rays: every ray of the image is on their inside.
    const NormalisedBounds b = normalised_image_bounds(camera, margin_px);
    return {Eigen::Vector3d(1, 0, -b.x_min), Eigen::Vector3d(-1, 0, b.x_max), Eigen::Vector3d(0, 1, -b.y_min),
            Eigen::Vector3d(0, -1, b.y_max)};
  }
  const double u_min = -0.5 - margin_px, u_max = camera.width - 0.5 + margin_px;
  const double v_min = -0.5 - margin_px, v_max = camera.height - 0.5 + margin_px;
  return {Eigen::Vector3d(camera.fx, 0, camera.cx - u_min), Eigen::Vector3d(-camera.fx, 0, u_max - camera.cx),
          Eigen::Vector3d(0, camera.fy, camera.cy - v_min), Eigen::Vector3d(0, -camera.fy, v_max - camera.cy)};
}

void count_volumetric(const World& world, const Camera& camera, const Pose& pose, const EvaluateOptions& options,
                      const VisibilityTest& is_visible, ViewCounts& counts, const FaceMesh* occluders) {
  counts.unknown_voxels = 0;
  counts.weighted_sum = 0.0;
  counts.counted_voxels.clear();
  if (options.seen && options.seen->dims() != world.dims())
    throw std::invalid_argument("count_volumetric: the seen set is not shaped like the world");
  // Depth never exceeds range (the direction has unit z), so max_range bounds the depth too.
  const double max_depth = std::min(camera.far, camera.max_range);
  Eigen::AlignedBox3d box = frustum_box(camera, pose, std::isfinite(max_depth) ? max_depth : 1e9);
  box = box.intersection(world.bounds());
  if (box.isEmpty()) return;
  const double res = world.resolution();
  const Eigen::Vector3i lo = ((box.min() - world.origin()) / res).array().floor().cast<int>().max(0);
  const Eigen::Vector3i hi =
      ((box.max() - world.origin()) / res).array().floor().cast<int>().min(world.dims().array() - 1);

  const Eigen::Matrix3d camera_R_world = pose.linear().transpose();
  const Eigen::Vector3d eye = pose.translation();
  const bool weighted = world.has_weights();

  // The frustum box is several times larger than the frustum: skip bricks whose voxel centres all lie beyond
  // one side of it (the four planes through the optical centre and the image edges, near, far) or all outside
  // the recognition range. Conservative: every candidate still passes the exact per-voxel test below.
  const std::array<Eigen::Vector3d, 4> side_normals = image_side_normals(camera);
  auto may_hold_candidates = [&](const Eigen::Vector3d& lo_centre, const Eigen::Vector3d& hi_centre) {
    Eigen::Vector3d corners[8];
    for (int c = 0; c < 8; ++c)
      corners[c] = camera_R_world * (Eigen::Vector3d(c & 1 ? hi_centre.x() : lo_centre.x(),
                                                     c & 2 ? hi_centre.y() : lo_centre.y(),
                                                     c & 4 ? hi_centre.z() : lo_centre.z()) - eye);
    auto all_outside = [&](auto&& outside) {
      for (const auto& corner : corners)
        if (!outside(corner)) return false;
      return true;
    };
    for (const auto& normal : side_normals)
      if (all_outside([&](const Eigen::Vector3d& p) { return normal.dot(p) < 0; })) return false;
    if (all_outside([&](const Eigen::Vector3d& p) { return p.z() < camera.near; })) return false;
    if (all_outside([&](const Eigen::Vector3d& p) { return p.z() > camera.far; })) return false;
    // Distances from the optical centre to the brick's box of centres: nearest point and farthest corner.
    const Eigen::Vector3d nearest = eye.cwiseMax(lo_centre).cwiseMin(hi_centre);
    if ((nearest - eye).norm() > camera.max_range) return false;
    double farthest = 0.0;
    for (const auto& corner : corners) farthest = std::max(farthest, corner.norm());
    return farthest >= camera.min_range;
  };

  // Kept per thread across views: a view's batch grows to a few hundred kB, and allocating it afresh for every
  // view showed as page faults in profiles of short-range views. Nothing here runs re-entrantly.
  struct BatchTag;
  struct VisibleTag;
  std::vector<VolumetricCandidate>& batch = thread_scratch<BatchTag, std::vector<VolumetricCandidate>>();
  std::vector<std::uint8_t>& visible = thread_scratch<VisibleTag, std::vector<std::uint8_t>>();
  batch.clear();
  constexpr std::size_t kBatch = 4096;
  auto add = [&](const VolumetricCandidate& candidate) {
    if (candidate.unknown) ++counts.unknown_voxels;
    if (candidate.weight != 0.0f)
      counts.weighted_sum += double(candidate.weight) * range_weight(options.range_weighting, camera, candidate.range);
    if (options.list_counted) counts.counted_voxels.push_back(candidate.voxel);
  };
  auto flush = [&] {
    if (batch.empty()) return;
    visible.assign(batch.size(), 0);
    is_visible(batch, visible);
    for (std::size_t i = 0; i < batch.size(); ++i)
      if (visible[i]) add(batch[i]);
    batch.clear();
  };
  // Bounds that settle most candidates without the backend's walk, with the walk's answer. Making them projects
  // the view's occluder quads into its tiles, which costs about as much as walking one candidate per 16 pixels:
  // they are made once a view has that many candidates (measured on the object search's 64x48 rating views and
  // `vantage bench` at 160x120), and then settle what was batched so far.
  const std::size_t candidates_before_bounds =
      std::clamp<std::size_t>(std::size_t(camera.pixel_count()) / 16, 64, kBatch);  // made before the first flush
  std::optional<OcclusionBounds> bounds;
  bool bounds_tried = !(occluders && options.occlusion);
  auto make_bounds = [&] {
    bounds_tried = true;
    bounds.emplace(world, *occluders, camera, pose, box, max_depth);
    if (!bounds->usable()) {
      bounds.reset();
      return;
    }
    std::size_t kept = 0;
    for (VolumetricCandidate& candidate : batch) {
      const auto verdict = bounds->verdict(candidate.voxel, &candidate.free_until);
      if (verdict == OcclusionBounds::Verdict::visible) add(candidate);
      if (verdict == OcclusionBounds::Verdict::unsettled) batch[kept++] = candidate;
    }
    batch.resize(kept);
  };

  // Per row of voxels along x (fixed y, z) the camera-frame centre is linear in x, p(t) = a + t·d, so each
  // frustum plane and the far plane bound t by a linear inequality and the recognition range by a quadratic
  // one. Their solution, widened by a voxel at each end (and planes the row runs along kept whole), is a
  // conservative span: the exact per-voxel test below then sees only voxels near the view instead of every
  // voxel of the brick box, most of which lie outside it (that loop was a third of the object search's time).
  const int row_length = hi.x() - lo.x() + 1, ny = hi.y() - lo.y() + 1;
  struct RowSpansTag;
  std::vector<std::pair<int, int>>& row_spans = thread_scratch<RowSpansTag, std::vector<std::pair<int, int>>>();
  row_spans.resize(std::size_t(ny) * std::size_t(hi.z() - lo.z() + 1));
  const Eigen::Vector3d step_x = camera_R_world.col(0) * res;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const Eigen::Vector3d a = camera_R_world * (world.centre({lo.x(), y, z}) - eye);
      double t_lo = 0, t_hi = row_length - 1;
      bool empty = false;
      auto at_least_zero = [&](double alpha, double beta, double scale) {  // alpha + beta·t ≥ 0
        const double tolerance = 1e-9 * scale;
        if (std::abs(beta) <= tolerance) {
          empty = empty || alpha < -tolerance;
        } else if (beta > 0) {
          t_lo = std::max(t_lo, std::floor(-alpha / beta) - 1);
        } else {
          t_hi = std::min(t_hi, std::ceil(-alpha / beta) + 1);
        }
      };
      const double scale = 1.0 + a.norm() + step_x.norm() * row_length;
      for (const auto& normal : side_normals)
        at_least_zero(normal.dot(a), normal.dot(step_x), scale * normal.norm());
      at_least_zero(a.z() - camera.near, step_x.z(), scale);
      if (std::isfinite(camera.far)) at_least_zero(camera.far - a.z(), -step_x.z(), scale);
      if (std::isfinite(camera.max_range)) {
        // |a + t·d|² ≤ (max_range + res)²
        const double r = camera.max_range + res, dd = step_x.squaredNorm(), ad = a.dot(step_x);
        const double discriminant = ad * ad - dd * (a.squaredNorm() - r * r);
        if (discriminant < 0) {
          empty = true;
        } else {
          const double root = std::sqrt(discriminant);
          t_lo = std::max(t_lo, std::floor((-ad - root) / dd) - 1);
          t_hi = std::min(t_hi, std::ceil((-ad + root) / dd) + 1);
        }
      }
      auto& span = row_spans[std::size_t(z - lo.z()) * std::size_t(ny) + std::size_t(y - lo.y())];
      span = empty || t_lo > t_hi ? std::pair{1, 0} : std::pair{lo.x() + int(t_lo), lo.x() + int(t_hi)};
    }

  const Eigen::Vector3i brick_lo = lo / kBrickEdge, brick_hi = hi / kBrickEdge;
  for (int bz = brick_lo.z(); bz <= brick_hi.z(); ++bz)
    for (int by = brick_lo.y(); by <= brick_hi.y(); ++by)
      for (int bx = brick_lo.x(); bx <= brick_hi.x(); ++bx) {
        const std::int64_t brick = world.brick_index({bx, by, bz});
        // Read the brick's arrays directly: this loop runs over every voxel near every candidate view.
        const Cell* cells = world.brick_cells(brick);
        const Cell fill = world.brick_fill(brick);
        const float* weights = weighted ? world.brick_weights(brick) : nullptr;
        // Without weights only unknown voxels count: skip bricks that are uniformly something else.
        if (!weights && !cells && fill.label != Label::unknown) continue;
        // Marginal counts: the voxels earlier views saw are no candidates (they need no visibility test either).
        const std::uint64_t* seen_bits = options.seen ? options.seen->brick_bits(brick) : nullptr;
        const Eigen::Vector3i first = (Eigen::Vector3i(bx, by, bz) * kBrickEdge).cwiseMax(lo);
        const Eigen::Vector3i last = (Eigen::Vector3i(bx, by, bz) * kBrickEdge +
                                      Eigen::Vector3i::Constant(kBrickEdge - 1)).cwiseMin(hi);
        if (!may_hold_candidates(world.centre(first), world.centre(last))) continue;
        // A brick all behind a surface holds no visible candidate; one all in front of every surface needs no
        // per-voxel verdict.
        const auto brick_verdict =
            bounds ? bounds->box_verdict(first, last) : OcclusionBounds::Verdict::unsettled;
        if (brick_verdict == OcclusionBounds::Verdict::hidden) continue;
        for (int z = first.z(); z <= last.z(); ++z)
          for (int y = first.y(); y <= last.y(); ++y) {
            const auto [span_first, span_last] =
                row_spans[std::size_t(z - lo.z()) * std::size_t(ny) + std::size_t(y - lo.y())];
            const int row_offset = World::brick_offset({0, y, z});
            for (int x = std::max(first.x(), span_first); x <= std::min(last.x(), span_last); ++x) {
              const int offset = row_offset + (x & (kBrickEdge - 1));
              const bool unknown = (cells ? cells[offset] : fill).label == Label::unknown;
              const float weight = weighted ? (weights ? weights[offset] : 0.0f) : (unknown ? 1.0f : 0.0f);
              if (!unknown && weight == 0.0f) continue;
              if (seen_bits && SeenVoxels::bit(seen_bits, offset)) continue;
              // Field by field: building an Eigen::Vector3i and copying it in stalled on store forwarding (a
              // seventh of this loop's time in a profile).
              VolumetricCandidate candidate;
              candidate.voxel.x() = x;
              candidate.voxel.y() = y;
              candidate.voxel.z() = z;
              candidate.centre = world.centre(candidate.voxel);
              const Eigen::Vector3d p = camera_R_world * (candidate.centre - eye);
              if (!in_frustum(camera, p)) continue;
              const double range = p.norm();
              if (range < camera.min_range || range > camera.max_range) continue;
              candidate.range = range;
              candidate.unknown = unknown;
              candidate.weight = weight;
              // Without occlusion every candidate counts and no bounds are made: each is added here, in the order
              // the batch used to add them all, so the sums are the same to the last bit.
              const auto verdict = !options.occlusion ? OcclusionBounds::Verdict::visible
                                   : brick_verdict != OcclusionBounds::Verdict::unsettled ? brick_verdict
                                   : bounds ? bounds->verdict(candidate.voxel, &candidate.free_until)
                                            : OcclusionBounds::Verdict::unsettled;
              if (verdict == OcclusionBounds::Verdict::visible) {
                add(candidate);
              } else if (verdict == OcclusionBounds::Verdict::unsettled) {
                batch.push_back(candidate);
                if (!bounds_tried && batch.size() == candidates_before_bounds) make_bounds();
                if (batch.size() == kBatch) flush();
              }
            }
          }
      }
  flush();
}

PointVisibility point_visibility_of_pose(const World& world, const Camera& camera, const Pose& pose,
                                         std::span<const Eigen::Vector3d> points, const EyeVisibilityTest& is_visible) {
  PointVisibility result;
  result.status = classify_pose(world, pose);
  result.in_view.assign(points.size(), 0);
  result.hidden.assign(points.size(), 0);
  if (result.status != PoseStatus::ok) return result;
  const Eigen::Matrix3d camera_R_world = pose.linear().transpose();
  const Eigen::Vector3d eye = pose.translation();
  const bool weighted = world.has_weights();
  std::vector<VolumetricCandidate> candidates;
  std::vector<std::size_t> point_of;  // candidate → index into `points`
  candidates.reserve(points.size());
  point_of.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::optional<Eigen::Vector3i> voxel = world.voxel_at(points[k]);
    if (!voxel) continue;
    result.in_view[k] = in_frustum(camera, camera_R_world * (points[k] - eye));
    VolumetricCandidate candidate;
    candidate.voxel = *voxel;
    candidate.centre = world.centre(*voxel);
    candidate.range = (candidate.centre - eye).norm();
    candidate.unknown = world.at(*voxel).label == Label::unknown;
    candidate.weight = weighted ? world.weight(*voxel) : (candidate.unknown ? 1.0f : 0.0f);
    candidates.push_back(candidate);
    point_of.push_back(k);
  }
  std::vector<std::uint8_t> visible(candidates.size(), 1);
  if (!candidates.empty()) is_visible(eye, candidates, visible);
  for (std::size_t c = 0; c < candidates.size(); ++c) result.hidden[point_of[c]] = visible[c] ? 0 : 1;
  return result;
}

}  // namespace vantage
