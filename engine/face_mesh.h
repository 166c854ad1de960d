// Greedy meshing of the boundary faces of a labelled voxel world, chunk by chunk.
//
// A face lies on an interior plane between two voxel layers where the two voxels differ in the property of the
// face set (free vs non-free for what a camera sees, solid vs non-solid for what hides a voxel). Its key is the
// cell on the "heavy" side (the non-free, resp. solid, voxel): label and landmark id. For visible faces, which side
// is heavy does not matter — both orientations share one plane mask — so a ray that starts inside solid still finds
// the back faces. Occluder faces are keyed by their heavy side too, so every occluder quad has its solid voxels on
// one side: a segment crossing its inside, on the edges between its unit faces too, enters solid
// (engine/occlusion_bounds.h relies on it). The world's outer faces are never faces.
//
// Faces of equal key on one plane are merged greedily into maximal rectangles, within one chunk (32³ voxels =
// 4³ bricks). A chunk owns the planes inside it and its lower boundary planes, so its faces depend only on its own
// bricks and the last voxel layer of the chunks below it; a change re-meshes only the chunks it can touch.
//
// Independent of any ray tracer, so that the Embree and OpenGL backends share it.
#pragma once

#include "engine/world.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace vantage {

enum class FaceSet {
  visible,    // free vs non-free: the surfaces a pixel can see
  occluders,  // solid (occupied, landmark) vs non-solid (free, unknown): the surfaces that hide a voxel
};

inline constexpr int kChunkBricks = 4;
inline constexpr int kChunkEdge = kChunkBricks * kBrickEdge;  // voxels

// An axis-aligned rectangle of faces on the plane `plane` (a voxel-layer index along `axis`, world coordinate
// origin + plane · resolution). Corners in world coordinates, in order around the rectangle.
struct FaceQuad {
  std::array<Eigen::Vector3d, 4> corners;
  int axis = 0;   // the axis the rectangle is normal to
  int plane = 0;  // the voxels on either side have index plane − 1 and plane along `axis`
  Cell cell;      // the heavy (non-free, resp. solid) voxel's cell

  double area() const { return (corners[1] - corners[0]).norm() * (corners[3] - corners[0]).norm(); }
};

Eigen::Vector3i chunk_dims(const World& world);
std::int64_t chunk_count(const World& world);
std::int64_t chunk_index(const World& world, const Eigen::Vector3i& chunk);
Eigen::Vector3i chunk_coords(const World& world, std::int64_t index);

// The quads owned by one chunk.
std::vector<FaceQuad> mesh_chunk(const World& world, FaceSet set, const Eigen::Vector3i& chunk);

// Every quad of the world, chunk after chunk.
std::vector<FaceQuad> mesh_world(const World& world, FaceSet set);

// The chunks (ascending indices) whose faces a change of these bricks can alter: each brick's own chunk and, for a
// brick on a chunk's upper border, the next chunk along that axis (whose lower boundary plane it touches).
std::vector<std::int64_t> chunks_touched_by(const World& world, std::span<const std::int64_t> changed_bricks);

// The quads of every chunk, kept up to date with a world by re-meshing only the chunks its changes touch.
class FaceMesh {
 public:
  explicit FaceMesh(FaceSet set) : set_(set) {}

  // Brings the mesh up to the world's version; returns the chunks that were re-meshed (all of them on the first
  // call). The world must be the same one (same dims) on every call.
  std::vector<std::int64_t> update(const World& world);

  FaceSet face_set() const { return set_; }
  std::int64_t chunk_count() const { return std::int64_t(chunks_.size()); }
  const std::vector<FaceQuad>& chunk_quads(std::int64_t chunk) const { return chunks_[std::size_t(chunk)]; }
  std::size_t quad_count() const;
  std::vector<FaceQuad> all_quads() const;

 private:
  FaceSet set_;
  std::optional<std::uint64_t> built_version_;
  std::vector<std::vector<FaceQuad>> chunks_;
};

}  // namespace vantage
