#include "robots/stereo.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace vantage::robots {

SimulatedStereo::SimulatedStereo(const World& truth, const RobotDescription& robot, std::uint64_t seed,
                                 int pixel_stride)
    : robot_(robot), evaluator_(make_evaluator("embree", truth)), rng_(seed), stride_(std::max(1, pixel_stride)) {}

StereoFrame SimulatedStereo::capture(const HeadConfiguration& configuration) {
  return capture(left_camera_pose(robot_, configuration), right_camera_pose(robot_, configuration));
}

StereoFrame SimulatedStereo::capture(const Pose& left_pose) {
  return capture(left_pose, left_pose * Eigen::Translation3d(robot_.stereo.baseline, 0, 0));
}

StereoFrame SimulatedStereo::capture(const Pose& left_pose, const Pose& right_pose) {
  const Camera& camera = robot_.stereo.camera;
  StereoFrame frame;
  frame.left_pose = left_pose;
  frame.left = evaluator_->render(camera, frame.left_pose);
  const LabelImage right = evaluator_->render(camera, right_pose);
  const Pose right_from_left = right_pose.inverse() * frame.left_pose;
  const double fb = camera.fx * robot_.stereo.baseline;
  std::normal_distribution<double> noise(0.0, robot_.stereo.disparity_noise_px);
  // A match needs the right camera to see the same surface: its depth there must agree within this.
  const double match_tolerance = 0.05;
  for (int j = 0; j < camera.height; j += stride_) {
    for (int i = 0; i < camera.width; i += stride_) {
      const std::size_t k = std::size_t(j) * camera.width + i;
      const double z = frame.left.depths[k];
      const Eigen::Vector3d ray = camera.ray_direction(i, j);
      if (!std::isfinite(z)) {
        frame.free_directions.push_back((frame.left_pose.linear() * ray).normalized());
        continue;
      }
      const Eigen::Vector3d in_right = right_from_left * (ray * z);
      const int u = int(std::lround(camera.fx * in_right.x() / in_right.z() + camera.cx));
      const int v = int(std::lround(camera.fy * in_right.y() / in_right.z() + camera.cy));
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
      const double right_depth = right.depths[std::size_t(v) * camera.width + u];
      if (!std::isfinite(right_depth) || std::abs(right_depth - in_right.z()) > match_tolerance) continue;
      const double disparity = fb / z + noise(rng_);
      if (!(disparity > 0)) continue;
      const double noisy_z = fb / disparity;
      if (noisy_z < robot_.stereo.min_depth || noisy_z > robot_.stereo.max_depth) continue;
      frame.points.push_back(frame.left_pose * (ray * noisy_z));
      frame.point_landmarks.push_back(frame.left.classes[k] == PixelClass::landmark ? frame.left.landmark_ids[k] : 0);
    }
  }
  return frame;
}

std::vector<Eigen::Vector3i> traverse_segment(const World& world, const Eigen::Vector3d& from,
                                              const Eigen::Vector3d& to) {
  std::vector<Eigen::Vector3i> voxels;
  const Eigen::Vector3d d = to - from;
  const double length = d.norm();
  // Clip the segment to the world box so that the walk starts inside.
  double t0 = 0, t1 = 1;
  const Eigen::AlignedBox3d box = world.bounds();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (from[a] < box.min()[a] || from[a] > box.max()[a]) return voxels;
      continue;
    }
    double ta = (box.min()[a] - from[a]) / d[a], tb = (box.max()[a] - from[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || length == 0) {
    if (auto v = world.voxel_at(from)) voxels.push_back(*v);
    return voxels;
  }
  const double res = world.resolution();
  const Eigen::Vector3d start = from + d * t0;
  Eigen::Vector3i voxel = ((start - world.origin()) / res).array().floor().cast<int>();
  voxel = voxel.cwiseMax(Eigen::Vector3i::Zero()).cwiseMin(world.dims() - Eigen::Vector3i::Ones());
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int a = 0; a < 3; ++a) {
    step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
    if (step[a] == 0) {
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      continue;
    }
    const double boundary = world.origin()[a] + (voxel[a] + (step[a] > 0 ? 1 : 0)) * res;
    t_max[a] = (boundary - from[a]) / d[a];
    t_delta[a] = res / std::abs(d[a]);
  }
  while (world.contains(voxel)) {
    voxels.push_back(voxel);
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    if (t_max[a] > t1) break;
    voxel[a] += step[a];
    t_max[a] += t_delta[a];
  }
  return voxels;
}

OccupancyLogOdds::OccupancyLogOdds(const World& belief) : values_(std::size_t(belief.voxel_count()), 0.0f) {
  for (int z = 0; z < belief.dims().z(); ++z)
    for (int y = 0; y < belief.dims().y(); ++y)
      for (int x = 0; x < belief.dims().x(); ++x) {
        const Cell c = belief.at({x, y, z});
        if (c.label != Label::unknown) at(belief, {x, y, z}) = c.is_free() ? clamp_min : clamp_max;
      }
}

MapUpdate integrate_frame(World& belief, const StereoFrame& frame, double max_depth, OccupancyLogOdds* evidence) {
  MapUpdate update;
  const Eigen::Vector3d origin = frame.left_pose.translation();
  const auto key = [&](const Eigen::Vector3i& v) {
    return (std::int64_t(v.z()) * belief.dims().y() + v.y()) * belief.dims().x() + v.x();
  };
  std::vector<Eigen::Vector3i> hits, misses;
  for (const Eigen::Vector3d& point : frame.points) {
    const auto voxels = traverse_segment(belief, origin, point);
    const auto end = belief.voxel_at(point);
    const bool hit = end && !voxels.empty() && voxels.back() == *end;
    misses.insert(misses.end(), voxels.begin(), voxels.end() - (hit ? 1 : 0));
    if (hit) hits.push_back(*end);
  }
  for (const Eigen::Vector3d& direction : frame.free_directions) {
    // max_depth is a camera-z limit; along the ray the range to the depth plane is longer, but the nearer
    // sphere is the safe bound.
    const auto voxels = traverse_segment(belief, origin, origin + direction * max_depth);
    misses.insert(misses.end(), voxels.begin(), voxels.end());
  }
  // Hits first, so that a voxel both hit and crossed in this frame counts as hit (occupied wins, as in OctoMap).
  std::unordered_set<std::int64_t> seen;
  for (const Eigen::Vector3i& voxel : hits) {
    if (!seen.insert(key(voxel)).second) continue;
    const Cell before = belief.at(voxel);
    bool occupied = true;
    if (evidence) {
      float& l = evidence->at(belief, voxel);
      l = std::min(OccupancyLogOdds::clamp_max, l + OccupancyLogOdds::hit);
      occupied = l > 0;
    }
    if (occupied && !before.is_solid()) {
      belief.set(voxel, Cell::occupied());
      ++update.newly_occupied;
    } else if (!occupied && before.label == Label::unknown) {
      belief.set(voxel, Cell::free());
      ++update.newly_free;
    }
    update.hit_voxels.push_back(voxel);
    update.hit_ranges.push_back((belief.centre(voxel) - origin).norm());
  }
  for (const Eigen::Vector3i& voxel : misses) {
    if (!seen.insert(key(voxel)).second) continue;
    const Cell before = belief.at(voxel);
    if (!evidence) {
      if (before.label == Label::unknown) {
        belief.set(voxel, Cell::free());
        ++update.newly_free;
      }
      continue;
    }
    float& l = evidence->at(belief, voxel);
    l = std::max(OccupancyLogOdds::clamp_min, l + OccupancyLogOdds::miss);
    if (l <= 0 && !before.is_free()) {
      belief.set(voxel, Cell::free());
      ++update.newly_free;
    }
  }
  return update;
}

}  // namespace vantage::robots
