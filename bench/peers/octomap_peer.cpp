#include "bench/peers/octomap_peer.h"

#include "engine/view_counting.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <thread>

namespace vantage::peers {

ViewCounts castray_counts(const octomap::OcTree& tree, const World& world, const Camera& camera, const Pose& pose,
                          int threads) {
  ViewCounts counts;
  counts.status = classify_pose(world, pose);
  if (counts.status != PoseStatus::ok) return counts;
  const Eigen::Vector3d eye = pose.translation();
  const octomap::point3d origin(float(eye.x()), float(eye.y()), float(eye.z()));
  std::vector<std::array<std::uint64_t, 3>> rows(std::size_t(camera.height), {0, 0, 0});
  auto cast_row = [&](int j) {
    auto& row = rows[std::size_t(j)];
    for (int i = 0; i < camera.width; ++i) {
      const Eigen::Vector3d d = pixel_ray_world(camera, pose, i, j).normalized();
      octomap::point3d end;
      // castRay is const and keeps no state between calls, so rows may be cast concurrently.
      const bool occupied = tree.castRay(origin, octomap::point3d(float(d.x()), float(d.y()), float(d.z())), end,
                                         /*ignoreUnknownCells=*/false, /*maxRange=*/-1.0);
      if (occupied)
        ++row[0];
      else if (world.voxel_at(Eigen::Vector3d(end.x(), end.y(), end.z())))
        ++row[1];
      else
        ++row[2];
    }
  };
  const int workers = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  if (workers == 1) {
    for (int j = 0; j < camera.height; ++j) cast_row(j);
  } else {
    tbb::task_arena arena(workers);
    arena.execute([&] { tbb::parallel_for(0, camera.height, cast_row); });
  }
  for (const auto& row : rows) {
    counts.occupied_px += row[0];
    counts.unknown_px += row[1];
    counts.background_px += row[2];
  }
  return counts;
}

ViewCounts as_castray_classes(const ViewCounts& counts) {
  ViewCounts collapsed = counts;
  collapsed.occupied_px += collapsed.landmark_px;
  collapsed.landmark_px = 0;
  collapsed.landmark_px_by_id.clear();
  return collapsed;
}

}  // namespace vantage::peers
