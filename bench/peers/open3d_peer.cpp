#include "bench/peers/open3d_peer.h"

#include "engine/face_mesh.h"
#include "engine/view_counting.h"

#include <open3d/core/Tensor.h>
#include <open3d/t/geometry/RaycastingScene.h>

#include <cmath>
#include <limits>
#include <vector>

namespace vantage::peers {

struct Open3dPeer::Impl {
  const World* world = nullptr;
  std::vector<Cell> triangle_cells;
  std::unique_ptr<open3d::t::geometry::RaycastingScene> scene;
};

Open3dPeer::Open3dPeer(const World& world) : impl_(std::make_unique<Impl>()) {
  impl_->world = &world;
  const std::vector<FaceQuad> quads = mesh_world(world, FaceSet::visible);
  std::vector<float> vertices;
  std::vector<std::uint32_t> triangles;
  vertices.reserve(quads.size() * 12);
  triangles.reserve(quads.size() * 6);
  impl_->triangle_cells.reserve(quads.size() * 2);
  for (const FaceQuad& quad : quads) {
    const auto first = std::uint32_t(vertices.size() / 3);
    for (const auto& corner : quad.corners)
      for (int axis = 0; axis < 3; ++axis) vertices.push_back(float(corner[axis]));
    for (std::uint32_t index : {0u, 1u, 2u, 0u, 2u, 3u}) triangles.push_back(first + index);
    impl_->triangle_cells.push_back(quad.cell);
    impl_->triangle_cells.push_back(quad.cell);
  }
  using open3d::core::Tensor;
  const auto n_vertices = std::int64_t(vertices.size() / 3), n_triangles = std::int64_t(triangles.size() / 3);
  impl_->scene = std::make_unique<open3d::t::geometry::RaycastingScene>();
  if (n_triangles > 0)
    impl_->scene->AddTriangles(Tensor(vertices, {n_vertices, 3}, open3d::core::Float32),
                               Tensor(triangles, {n_triangles, 3}, open3d::core::UInt32));
}

Open3dPeer::~Open3dPeer() = default;

std::string Open3dPeer::self_test() {
  using open3d::core::Tensor;
  open3d::t::geometry::RaycastingScene scene;
  scene.AddTriangles(Tensor(std::vector<float>{0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1}, {4, 3}, open3d::core::Float32),
                     Tensor(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}, {2, 3}, open3d::core::UInt32));
  const Tensor rays(std::vector<float>{0.5f, 0.5f, 0, 0, 0, 1, 0.25f, 0.75f, 0, 0, 0, 1}, {2, 6}, open3d::core::Float32);
  auto result = scene.CastRays(rays, 1);
  const Tensor t_hit = result["t_hit"].Contiguous();
  const float* t = t_hit.GetDataPtr<float>();
  if (std::abs(t[0] - 1.0f) < 1e-5f && std::abs(t[1] - 1.0f) < 1e-5f) return "";
  return "RaycastingScene::CastRays misses a unit quad straight ahead (t_hit " + std::to_string(t[0]) + ", " +
         std::to_string(t[1]) + " instead of 1, 1)";
}

std::size_t Open3dPeer::triangle_count() const { return impl_->triangle_cells.size(); }

ViewCounts Open3dPeer::counts(const Camera& camera, const Pose& pose, int threads) const {
  ViewCounts counts;
  counts.status = classify_pose(*impl_->world, pose);
  if (counts.status != PoseStatus::ok) return counts;
  const std::int64_t n = camera.pixel_count();
  // Unnormalised pixel directions, as Vantage casts them, so Open3D's t_hit is the depth.
  std::vector<float> rays(std::size_t(n) * 6);
  const Eigen::Vector3d eye = pose.translation();
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const Eigen::Vector3d d = pixel_ray_world(camera, pose, i, j);
      float* ray = &rays[(std::size_t(j) * camera.width + i) * 6];
      for (int axis = 0; axis < 3; ++axis) {
        ray[axis] = float(eye[axis]);
        ray[3 + axis] = float(d[axis]);
      }
    }
  const open3d::core::Tensor tensor(rays, {n, 6}, open3d::core::Float32);
  auto result = impl_->scene->CastRays(tensor, threads);
  const open3d::core::Tensor t_hit = result["t_hit"].Contiguous();
  const open3d::core::Tensor ids = result["primitive_ids"].Contiguous();
  const float* t = t_hit.GetDataPtr<float>();
  const std::uint32_t* primitive = ids.GetDataPtr<std::uint32_t>();
  const std::uint32_t invalid = open3d::t::geometry::RaycastingScene::INVALID_ID();
  PixelTally tally;
  for (std::int64_t k = 0; k < n; ++k) {
    const int i = int(k % camera.width), j = int(k / camera.width);
    const bool hit = primitive[k] != invalid && std::isfinite(t[k]) && t[k] <= camera.far;
    const Cell cell = hit ? impl_->triangle_cells[primitive[k]] : Cell::free();
    const double norm = camera.ray_direction(i, j).norm();
    tally.add(classify_pixel(camera, hit, t[k], norm, cell), cell.landmark_id);
  }
  tally.finish(EvaluateOptions{}, counts);
  return counts;
}

}  // namespace vantage::peers
