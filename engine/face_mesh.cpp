#include "engine/face_mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace vantage {

namespace {

bool is_heavy(Cell cell, FaceSet set) { return set == FaceSet::visible ? !cell.is_free() : cell.is_solid(); }

// A plane-mask entry: 0 = no face, otherwise the heavy cell packed (its label is never free, so the key is never 0).
using FaceKey = std::uint32_t;
FaceKey key_of(Cell cell) { return (FaceKey(cell.label) << 16) | cell.landmark_id; }
// Occluder faces also key the heavy side (below the plane), so a merged occluder quad is one-sided.
constexpr FaceKey kHeavyBelow = FaceKey(1) << 31;
Cell cell_of(FaceKey key) { return {Label((key & ~kHeavyBelow) >> 16), std::uint16_t(key & 0xffff)}; }

FaceKey face_key(Cell below, Cell above, FaceSet set) {
  const bool heavy_below = is_heavy(below, set), heavy_above = is_heavy(above, set);
  if (heavy_below == heavy_above) return 0;
  return key_of(heavy_below ? below : above) | (set == FaceSet::occluders && heavy_below ? kHeavyBelow : 0);
}

// The uniform cells of the chunk's bricks and of the brick layers just below it, asked of the world once each:
// uniform_cell scans a dense brick, and every plane of a brick layer needs the same answer.
class BrickUniformity {
 public:
  BrickUniformity(const World& world, const Eigen::Vector3i& chunk)
      : world_(world), first_(chunk * kChunkBricks - Eigen::Vector3i::Ones()) {}

  const std::optional<Cell>& at(const Eigen::Vector3i& brick) {
    const Eigen::Vector3i local = brick - first_;
    const int slot = (local.z() * kSpan + local.y()) * kSpan + local.x();
    if (!known_[slot]) {
      uniform_[slot] = world_.uniform_cell(world_.brick_index(brick));
      known_[slot] = true;
    }
    return uniform_[slot];
  }

 private:
  static constexpr int kSpan = kChunkBricks + 1;
  const World& world_;
  Eigen::Vector3i first_;
  std::array<bool, kSpan * kSpan * kSpan> known_{};
  std::array<std::optional<Cell>, kSpan * kSpan * kSpan> uniform_{};
};

}  // namespace

Eigen::Vector3i chunk_dims(const World& world) {
  return (world.dims() + Eigen::Vector3i::Constant(kChunkEdge - 1)) / kChunkEdge;
}

std::int64_t chunk_count(const World& world) {
  const Eigen::Vector3i d = chunk_dims(world);
  return std::int64_t(d.x()) * d.y() * d.z();
}

std::int64_t chunk_index(const World& world, const Eigen::Vector3i& chunk) {
  const Eigen::Vector3i d = chunk_dims(world);
  return (std::int64_t(chunk.z()) * d.y() + chunk.y()) * d.x() + chunk.x();
}

Eigen::Vector3i chunk_coords(const World& world, std::int64_t index) {
  const Eigen::Vector3i d = chunk_dims(world);
  const int x = int(index % d.x());
  const std::int64_t rest = index / d.x();
  return {x, int(rest % d.y()), int(rest / d.y())};
}

std::vector<FaceQuad> mesh_chunk(const World& world, FaceSet set, const Eigen::Vector3i& chunk) {
  std::vector<FaceQuad> quads;
  const Eigen::Vector3i& dims = world.dims();
  const Eigen::Vector3i lo = chunk * kChunkEdge;
  const Eigen::Vector3i hi = (lo + Eigen::Vector3i::Constant(kChunkEdge)).cwiseMin(dims);
  const double res = world.resolution();
  const Eigen::Vector3d& origin = world.origin();
  BrickUniformity uniformity(world, chunk);
  std::array<FaceKey, kChunkEdge * kChunkEdge> mask;

  for (int axis = 0; axis < 3; ++axis) {
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    const int nu = hi[u_axis] - lo[u_axis], nv = hi[v_axis] - lo[v_axis];
    // Plane 0 and plane dims[axis] are the world's outer faces.
    for (int plane = std::max(lo[axis], 1); plane < std::min(hi[axis], dims[axis]); ++plane) {
      std::fill(mask.begin(), mask.begin() + nu * nv, FaceKey(0));
      bool any_face = false;
      Eigen::Vector3i brick_below, brick_above;
      brick_below[axis] = (plane - 1) / kBrickEdge;
      brick_above[axis] = plane / kBrickEdge;
      for (int v0 = 0; v0 < nv; v0 += kBrickEdge)
        for (int u0 = 0; u0 < nu; u0 += kBrickEdge) {
          brick_below[u_axis] = brick_above[u_axis] = (lo[u_axis] + u0) / kBrickEdge;
          brick_below[v_axis] = brick_above[v_axis] = (lo[v_axis] + v0) / kBrickEdge;
          const std::optional<Cell> below = uniformity.at(brick_below);
          const std::optional<Cell> above = uniformity.at(brick_above);
          const int u_end = std::min(u0 + kBrickEdge, nu), v_end = std::min(v0 + kBrickEdge, nv);
          if (below && above) {  // a whole tile of faces, or none
            const FaceKey key = face_key(*below, *above, set);
            if (key == 0) continue;
            for (int v = v0; v < v_end; ++v) std::fill(&mask[v * nu + u0], &mask[v * nu + u_end], key);
            any_face = true;
            continue;
          }
          Eigen::Vector3i voxel_below, voxel_above;
          voxel_below[axis] = plane - 1;
          voxel_above[axis] = plane;
          for (int v = v0; v < v_end; ++v)
            for (int u = u0; u < u_end; ++u) {
              voxel_below[u_axis] = voxel_above[u_axis] = lo[u_axis] + u;
              voxel_below[v_axis] = voxel_above[v_axis] = lo[v_axis] + v;
              const FaceKey key = face_key(world.at(voxel_below), world.at(voxel_above), set);
              mask[v * nu + u] = key;
              any_face |= key != 0;
            }
        }
      if (!any_face) continue;

      for (int v = 0; v < nv; ++v)
        for (int u = 0; u < nu; ++u) {
          const FaceKey key = mask[v * nu + u];
          if (key == 0) continue;
          int width = 1;
          while (u + width < nu && mask[v * nu + u + width] == key) ++width;
          int height = 1;
          for (; v + height < nv; ++height) {
            const FaceKey* row = &mask[(v + height) * nu + u];
            if (!std::all_of(row, row + width, [key](FaceKey k) { return k == key; })) break;
          }
          for (int dv = 0; dv < height; ++dv) std::fill(&mask[(v + dv) * nu + u], &mask[(v + dv) * nu + u + width], 0);

          FaceQuad quad;
          quad.axis = axis;
          quad.plane = plane;
          quad.cell = cell_of(key);
          const double u_lo = origin[u_axis] + (lo[u_axis] + u) * res, u_hi = u_lo + width * res;
          const double v_lo = origin[v_axis] + (lo[v_axis] + v) * res, v_hi = v_lo + height * res;
          const double uv[4][2] = {{u_lo, v_lo}, {u_hi, v_lo}, {u_hi, v_hi}, {u_lo, v_hi}};
          for (int c = 0; c < 4; ++c) {
            quad.corners[c][axis] = origin[axis] + plane * res;
            quad.corners[c][u_axis] = uv[c][0];
            quad.corners[c][v_axis] = uv[c][1];
          }
          quads.push_back(quad);
          u += width - 1;
        }
    }
  }
  return quads;
}

std::vector<FaceQuad> mesh_world(const World& world, FaceSet set) {
  std::vector<FaceQuad> quads;
  for (std::int64_t chunk = 0; chunk < chunk_count(world); ++chunk) {
    const std::vector<FaceQuad> chunk_quads = mesh_chunk(world, set, chunk_coords(world, chunk));
    quads.insert(quads.end(), chunk_quads.begin(), chunk_quads.end());
  }
  return quads;
}

std::vector<std::int64_t> chunks_touched_by(const World& world, std::span<const std::int64_t> changed_bricks) {
  const Eigen::Vector3i dims = chunk_dims(world);
  std::vector<std::int64_t> chunks;
  for (const std::int64_t brick : changed_bricks) {
    const Eigen::Vector3i b = world.brick_coords(brick);
    const Eigen::Vector3i chunk = b / kChunkBricks;
    chunks.push_back(chunk_index(world, chunk));
    for (int axis = 0; axis < 3; ++axis) {
      if (b[axis] % kChunkBricks != kChunkBricks - 1 || chunk[axis] + 1 >= dims[axis]) continue;
      Eigen::Vector3i next = chunk;
      ++next[axis];
      chunks.push_back(chunk_index(world, next));
    }
  }
  std::sort(chunks.begin(), chunks.end());
  chunks.erase(std::unique(chunks.begin(), chunks.end()), chunks.end());
  return chunks;
}

std::vector<std::int64_t> FaceMesh::update(const World& world) {
  std::vector<std::int64_t> stale;
  if (!built_version_ || chunks_.size() != std::size_t(vantage::chunk_count(world))) {
    chunks_.assign(std::size_t(vantage::chunk_count(world)), {});
    stale.resize(chunks_.size());
    for (std::size_t i = 0; i < stale.size(); ++i) stale[i] = std::int64_t(i);
  } else if (*built_version_ != world.version()) {
    stale = chunks_touched_by(world, world.changed_bricks_since(*built_version_));
  }
  tbb::parallel_for(std::size_t(0), stale.size(), [&](std::size_t i) {
    chunks_[std::size_t(stale[i])] = mesh_chunk(world, set_, chunk_coords(world, stale[i]));
  });
  built_version_ = world.version();
  return stale;
}

std::size_t FaceMesh::quad_count() const {
  std::size_t count = 0;
  for (const auto& quads : chunks_) count += quads.size();
  return count;
}

std::vector<FaceQuad> FaceMesh::all_quads() const {
  std::vector<FaceQuad> quads;
  quads.reserve(quad_count());
  for (const auto& chunk_quads : chunks_) quads.insert(quads.end(), chunk_quads.begin(), chunk_quads.end());
  return quads;
}

}  // namespace vantage
