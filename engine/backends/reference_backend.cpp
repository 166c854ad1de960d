// The reference backend: an exact per-pixel voxel traversal (Amanatides & Woo, "A Fast Voxel Traversal
// Algorithm for Ray Tracing", 1987). It is the oracle the other backends are tested against, so it stays short
// and obviously correct rather than fast: it visits every voxel along every ray and knows nothing of bricks.
#include "engine/backends/backends.h"
#include "engine/error.h"
#include "engine/segment_visibility.h"
#include "engine/view_counting.h"
#include "engine/voxel_walk.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <thread>

namespace vantage {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct RayHit {
  bool hit = false;
  double t = kInfinity;
  Cell cell;
};

// The first crossing of a free/non-free boundary at t in [near, far] (see DESIGN.md and evaluator.h).
RayHit first_surface(const World& world, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                     double near, double far) {
  VoxelWalk walk(world, origin, direction);
  Cell current = world.at(walk.voxel());
  for (;;) {
    const double t = walk.exit_t();
    if (t > far) return {};
    if (!walk.advance()) return {};  // the ray leaves the world
    const Cell next = world.at(walk.voxel());
    if (current.is_free() != next.is_free() && t >= near) return {true, t, current.is_free() ? next : current};
    current = next;
  }
}

class ReferenceEvaluator final : public Evaluator {
 public:
  ReferenceEvaluator(const World& world, int threads)
      : world_(world), threads_(threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()))),
        arena_(threads_) {}

  std::string name() const override { return "reference"; }
  std::string description() const override {
    return "exact voxel traversal (Amanatides-Woo), " + std::to_string(threads_) + " threads";
  }

  std::vector<ViewCounts> evaluate(const Camera& camera, std::span<const Pose> poses,
                                   const EvaluateOptions& options) override {
    camera.validate();
    std::vector<ViewCounts> results(poses.size());
    arena_.execute([&] {
      tbb::parallel_for(std::size_t(0), poses.size(), [&](std::size_t i) {
        results[i] = evaluate_one(camera, poses[i], options);
      });
    });
    return results;
  }

  LabelImage render(const Camera& camera, const Pose& pose) override {
    LabelImage image = background_image(world_, camera, pose);
    for (int j = 0; j < camera.height; ++j)
      for (int i = 0; i < camera.width; ++i) {
        const std::size_t k = std::size_t(j) * camera.width + i;
        const Eigen::Vector3d direction = pixel_ray_world(camera, pose, i, j);
        const RayHit hit = first_surface(world_, pose.translation(), direction, camera.near, camera.far);
        image.classes[k] = classify_pixel(camera, hit.hit, hit.t, direction.norm(), hit.cell);
        if (!hit.hit) continue;
        image.depths[k] = float(hit.t);
        image.ranges[k] = float(hit.t * direction.norm());
        if (image.classes[k] == PixelClass::landmark) image.landmark_ids[k] = hit.cell.landmark_id;
      }
    return image;
  }

  std::vector<PointVisibility> point_visibility(const Camera& camera, std::span<const Pose> poses,
                                                std::span<const Eigen::Vector3d> points) override {
    camera.validate();
    std::vector<PointVisibility> results(poses.size());
    arena_.execute([&] {
      tbb::parallel_for(std::size_t(0), poses.size(), [&](std::size_t i) {
        results[i] = point_visibility_of_pose(world_, camera, poses[i], points, [&](const Eigen::Vector3d& eye,
                                              std::span<const VolumetricCandidate> candidates,
                                              std::span<std::uint8_t> visible) {
          centre_visibility(world_, eye, candidates, visible);
        });
      });
    });
    return results;
  }

 private:
  ViewCounts evaluate_one(const Camera& camera, const Pose& pose, const EvaluateOptions& options) const {
    ViewCounts counts;
    counts.status = classify_pose(world_, pose);
    if (counts.status != PoseStatus::ok) return counts;
    if (options.pixel_counts) {
      PixelTally tally;
      for (int j = 0; j < camera.height; ++j)
        for (int i = 0; i < camera.width; ++i) {
          const Eigen::Vector3d direction = pixel_ray_world(camera, pose, i, j);
          const RayHit hit = first_surface(world_, pose.translation(), direction, camera.near, camera.far);
          tally.add(classify_pixel(camera, hit.hit, hit.t, direction.norm(), hit.cell), hit.cell.landmark_id);
        }
      tally.finish(options, counts);
    }
    if (options.volumetric) {
      const Eigen::Vector3d eye = pose.translation();
      count_volumetric(world_, camera, pose, options,
                       [&](std::span<const VolumetricCandidate> candidates, std::span<std::uint8_t> visible) {
                         centre_visibility(world_, eye, candidates, visible);
                       },
                       counts);
    }
    return counts;
  }

  const World& world_;
  int threads_;
  tbb::task_arena arena_;
};

}  // namespace

std::unique_ptr<Evaluator> make_reference_evaluator(const World& world, const BackendOptions& options) {
  return std::make_unique<ReferenceEvaluator>(world, options.threads);
}

}  // namespace vantage
