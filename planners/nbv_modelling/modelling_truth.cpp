#include "planners/nbv_modelling/modelling_truth.h"

#include "planners/nbv_modelling/feasibility.h"
#include "planners/nbv_modelling/object_modelling.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

namespace vantage::planners::nbv_modelling {

World initial_belief(const World& truth, const ModellingParameters& parameters) {
  World belief(truth.origin(), truth.resolution(), truth.dims(), Cell::free());
  for (int z = 0; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x)
        if (const Cell c = truth.at({x, y, z}); !c.is_free()) belief.set({x, y, z}, c.is_solid() ? Cell::occupied() : c);
  const auto [lo, hi] = grid_voxels(truth, parameters.grid);
  belief.fill(lo, hi, Cell::unknown());
  return belief;
}

namespace {

bool solid_at(const World& world, const Eigen::Vector3i& v) { return world.contains(v) && world.at(v).is_solid(); }

}  // namespace

std::vector<std::uint8_t> observable_surface(Evaluator& truth_renderer, const World& truth,
                                             const robots::RobotDescription& robot, const ModellingParameters& parameters) {
  std::vector<Pose> poses;
  for (const PoseVector& view : feasible_view_sample(robot, parameters, truth)) poses.push_back(pose_from_vector(view));
  // The head camera at half its resolution (the rating camera's scaling, with the head's own depth limits): at
  // 1.4 m a pixel still spans 5 mm, a quarter of a 2 cm voxel.
  const Camera& head = robot.stereo.camera;
  Camera camera = robots::rating_camera(robot, (head.width + 1) / 2, (head.height + 1) / 2);
  camera.near = head.near;
  camera.far = head.far;
  camera.min_range = head.min_range;
  camera.max_range = head.max_range;
  const double step = 0.25 * truth.resolution();
  const auto [lo, hi] = grid_voxels(truth, parameters.grid);
  std::vector<std::uint8_t> seen(std::size_t(truth.voxel_count()), 0);
  for (const Pose& pose : poses) {
    const LabelImage image = truth_renderer.render(camera, pose);
    for (int j = 0; j < image.height; ++j)
      for (int i = 0; i < image.width; ++i) {
        const float depth = image.depths[std::size_t(j) * std::size_t(image.width) + std::size_t(i)];
        if (!std::isfinite(depth)) continue;
        const Eigen::Vector3d ray = camera.ray_direction(i, j);  // camera z = 1
        const Eigen::Vector3d hit = pose * (ray * depth + ray.normalized() * step);
        const auto voxel = truth.voxel_at(hit);
        if (!voxel || (voxel->array() < lo.array()).any() || (voxel->array() >= hi.array()).any()) continue;
        if (truth.at(*voxel).is_solid() && has_free_neighbour(truth, *voxel))
          seen[std::size_t(truth.voxel_index(*voxel))] = 1;
      }
  }
  return seen;
}

ModellingScorer::ModellingScorer(const World& truth, const ModellingParameters& parameters,
                                 std::vector<std::uint8_t> observable)
    : truth_(truth) {
  std::tie(lo_, hi_) = grid_voxels(truth, parameters.grid);
  for (int z = lo_.z(); z < hi_.z(); ++z)
    for (int y = lo_.y(); y < hi_.y(); ++y)
      for (int x = lo_.x(); x < hi_.x(); ++x)
        if (truth.at({x, y, z}).is_solid() && has_free_neighbour(truth, {x, y, z})) {
          surface_.emplace_back(x, y, z);
          if (!observable.empty())
            observable_.push_back(observable[std::size_t(truth.voxel_index({x, y, z}))]);
        }
}

bool ModellingScorer::observed_within_one_voxel(const World& belief, const Eigen::Vector3i& v) const {
  if (belief.at(v).is_solid()) return true;
  for (const auto& f : kFaceSteps) {
    const Eigen::Vector3i d(f[0], f[1], f[2]);
    if (!truth_.contains(v + d) || !truth_.at(v + d).is_free()) continue;  // not an open face of v
    // One voxel out through the open face, or one voxel in behind it unless that is surface itself (the far side
    // of a part two voxels thick is not seen by seeing the near side).
    if (solid_at(belief, v + d)) return true;
    const Eigen::Vector3i behind = v - d;
    if (solid_at(belief, behind) && !has_free_neighbour(truth_, behind)) return true;
  }
  return false;
}

TrueCoverage ModellingScorer::coverage(const World& belief) const {
  TrueCoverage c;
  c.surface_voxels = std::int64_t(surface_.size());
  for (std::size_t k = 0; k < surface_.size(); ++k) {
    const Eigen::Vector3i& v = surface_[k];
    const bool observed = observed_within_one_voxel(belief, v);
    c.observed_exact += belief.at(v).is_solid();
    c.observed += observed;
    c.missed_unknown += !observed && belief.at(v).label == Label::unknown;
    if (!observable_.empty() && observable_[k]) {
      ++c.observable_voxels;
      c.observed_observable += observed;
    }
  }
  for (int z = lo_.z(); z < hi_.z(); ++z)
    for (int y = lo_.y(); y < hi_.y(); ++y)
      for (int x = lo_.x(); x < hi_.x(); ++x) {
        const Eigen::Vector3i v(x, y, z);
        if (!belief.at(v).is_solid() || truth_.at(v).is_solid()) continue;
        ++c.falsely_occupied;
        bool near_truth = false;  // a solid truth voxel among the 26 neighbours
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) near_truth = near_truth || solid_at(truth_, v + Eigen::Vector3i(dx, dy, dz));
        c.false_surface += !near_truth;
      }
  return c;
}

nlohmann::json ModellingScorer::score(const nlohmann::json&, const robots::BeliefMap& map) const {
  const TrueCoverage c = coverage(map.world());
  return {{"true_surface_voxels", c.surface_voxels},
          {"observed_true_surface", c.fraction()},
          {"observed_true_surface_exact", c.exact_fraction()},
          {"observable_surface_voxels", c.observable_voxels},
          {"observed_observable_surface", c.observable_fraction()},
          {"missed_unknown_voxels", c.missed_unknown},
          {"falsely_occupied_voxels", c.falsely_occupied},
          {"false_surface_voxels", c.false_surface}};
}

}  // namespace vantage::planners::nbv_modelling
