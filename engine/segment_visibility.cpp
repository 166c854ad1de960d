#include "engine/segment_visibility.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vantage {

LatticePoint eye_on_lattice(const World& world, const Eigen::Vector3d& eye) {
  LatticePoint lattice;
  for (int axis = 0; axis < 3; ++axis)
    lattice[axis] = std::llround((eye[axis] - world.origin()[axis]) / world.resolution() * double(kEyeLattice));
  return lattice;
}

bool centre_visible(const World& world, const LatticePoint& eye, const Eigen::Vector3i& target,
                    std::uint32_t free_until) {
  // Along each axis the segment eye + t·d (t from 0 to 1) crosses voxel boundaries, which lie on multiples of
  // kEyeLattice. `distance[a]` is how far (along a) the next boundary is from the eye, so the walk crosses it at
  // t = distance[a] / |d[a]|; two crossings are ordered by comparing distance[a]·|d[b]| with distance[b]·|d[a]|
  // (products below 2^62).
  std::int64_t voxel[3], distance[3], length[3];
  int step[3];
  for (int a = 0; a < 3; ++a) {
    const std::int64_t d = target[a] * kEyeLattice + kEyeLattice / 2 - eye[a];
    step[a] = d > 0 ? 1 : (d < 0 ? -1 : 0);
    length[a] = d < 0 ? -d : d;
    // The voxel the segment enters first: an eye on a boundary belongs to the voxel on the segment's side. With
    // d = 0 the eye shares the centre's coordinate, which is never on a boundary.
    voxel[a] = eye[a] / kEyeLattice;  // eye[a] ≥ 0 inside the world
    if (d < 0 && eye[a] % kEyeLattice == 0) --voxel[a];
    distance[a] = d > 0 ? (voxel[a] + 1) * kEyeLattice - eye[a] : eye[a] - voxel[a] * kEyeLattice;
  }
  // Makes every crossing at t ≤ numerator / denominator (both positive) at once, as stepping would: along each axis
  // the k ≥ 0 with (distance + k·lattice)·denominator ≤ numerator·length. Products stay below 2^62.
  auto cross_until = [&](std::int64_t numerator, std::int64_t denominator) {
    for (int a = 0; a < 3; ++a) {
      if (step[a] == 0) continue;
      const std::int64_t slack = numerator * length[a] - distance[a] * denominator;
      const std::int64_t crossings = slack < 0 ? 0 : slack / (kEyeLattice * denominator) + 1;
      voxel[a] += step[a] * crossings;
      distance[a] += crossings * kEyeLattice;
    }
  };
  // Each crossing brings one coordinate one voxel closer to the target's, so the walk ends after at most this many.
  std::int64_t steps_left = 1;
  for (int a = 0; a < 3; ++a) steps_left += std::abs(target[a] - voxel[a]);
  // Where the caller knows the segment touches nothing solid, the walk starts: no voxel passed before is solid.
  if (free_until > 0) cross_until(free_until, std::int64_t(1) << kFreeUntilBits);

  // One pass of this loop per brick the walk enters: each pass leaves its brick (or ends the walk).
  while (voxel[0] != target[0] || voxel[1] != target[1] || voxel[2] != target[2]) {
    if (--steps_left < 0 || !world.contains(Eigen::Vector3i{int(voxel[0]), int(voxel[1]), int(voxel[2])}))
      throw std::logic_error("centre_visible: the walk to voxel (" + std::to_string(target[0]) + ", " +
                             std::to_string(target[1]) + ", " + std::to_string(target[2]) + ") missed it");
    const Eigen::Vector3i v{int(voxel[0]), int(voxel[1]), int(voxel[2])};
    const Eigen::Vector3i lo = (v / kBrickEdge) * kBrickEdge;  // v ≥ 0
    const std::int64_t brick = world.brick_index(lo / kBrickEdge);
    const Cell* cells = world.brick_cells(brick);
    if ((cells ? cells[World::brick_offset(v)] : world.brick_fill(brick)).is_solid()) return false;
    if (!cells) {
      // A uniform non-solid brick holds no solid voxel. If it holds the target, the rest of the segment lies in it
      // (a box is convex): visible. Otherwise jump to where the walk leaves it, crossing for crossing the state
      // that stepping voxel by voxel would reach: first the exit, the earliest of the brick's far faces...
      if ((target.array() >= lo.array()).all() && (target.array() < lo.array() + kBrickEdge).all()) return true;
      std::int64_t exit[3];
      int exit_axis = -1;
      for (int a = 0; a < 3; ++a) {
        if (step[a] == 0) continue;
        exit[a] = distance[a] + (step[a] > 0 ? lo[a] + kBrickEdge - 1 - voxel[a] : voxel[a] - lo[a]) * kEyeLattice;
        if (exit_axis < 0 || exit[a] * length[exit_axis] < exit[exit_axis] * length[a]) exit_axis = a;
      }
      // ...then along each axis every crossing up to and including that t = exit / length (ties cross together).
      cross_until(exit[exit_axis], length[exit_axis]);
      continue;
    }
    // A dense brick: step through it voxel by voxel with its cells at hand. The order of two axes' next crossings
    // is the sign of e_ab = distance[a]·length[b] − distance[b]·length[a] (negative: a first, zero: together),
    // kept up to date by additions as the walk steps. An axis the segment runs along has length 0, so it never
    // comes first. Passing an edge or a corner exactly steps diagonally, past the voxels that only touch the
    // segment there.
    std::int64_t e01 = distance[0] * length[1] - distance[1] * length[0];
    std::int64_t e02 = distance[0] * length[2] - distance[2] * length[0];
    std::int64_t e12 = distance[1] * length[2] - distance[2] * length[1];
    for (;;) {
      // The first crossing, the lowest axis among equals; the higher axes that cross with it.
      const int first = e01 <= 0 ? (e02 <= 0 ? 0 : 2) : (e12 <= 0 ? 1 : 2);
      const bool cross[3] = {first == 0, first == 1 || (first == 0 && step[1] != 0 && e01 == 0),
                             first == 2 || (step[2] != 0 && (first == 0 ? e02 == 0 : first == 1 && e12 == 0))};
      if (cross[0]) {
        voxel[0] += step[0];
        distance[0] += kEyeLattice;
        e01 += kEyeLattice * length[1];
        e02 += kEyeLattice * length[2];
      }
      if (cross[1]) {
        voxel[1] += step[1];
        distance[1] += kEyeLattice;
        e01 -= kEyeLattice * length[0];
        e12 += kEyeLattice * length[2];
      }
      if (cross[2]) {
        voxel[2] += step[2];
        distance[2] += kEyeLattice;
        e02 -= kEyeLattice * length[0];
        e12 -= kEyeLattice * length[1];
      }
      const Eigen::Vector3i local = Eigen::Vector3i{int(voxel[0]), int(voxel[1]), int(voxel[2])} - lo;
      if ((local.array() < 0).any() || (local.array() >= kBrickEdge).any()) break;  // on into the next brick
      if (voxel[0] == target[0] && voxel[1] == target[1] && voxel[2] == target[2]) return true;
      if (--steps_left < 0) break;  // the check at the top of the walk reports it
      if (cells[World::brick_offset(local)].is_solid()) return false;
    }
  }
  return true;
}

void centre_visibility(const World& world, const Eigen::Vector3d& eye, std::span<const VolumetricCandidate> candidates,
                       std::span<std::uint8_t> visible) {
  const LatticePoint lattice = eye_on_lattice(world, eye);
  for (std::size_t c = 0; c < candidates.size(); ++c)
    visible[c] = centre_visible(world, lattice, candidates[c].voxel, candidates[c].free_until);
}

}  // namespace vantage
