// Per-view bounds that settle most volumetric visibility tests without a walk, and settle them exactly as
// centre_visible (engine/segment_visibility.h) would.
//
// The segment from the (lattice-rounded) eye to a voxel centre is one ray from the eye, so it sees what the image
// sees along that ray. The image is cut into tiles, and each tile gets from the solid/non-solid boundary faces
// (FaceMesh with FaceSet::occluders) projected into it:
//   - near: a lower bound on the depth at which any ray of the tile first touches a solid voxel. A centre in front
//     of it is visible: nothing solid lies on its segment at all.
//   - cover: where one boundary quad covers the whole tile, an upper bound on the depth at which every ray of the
//     tile crosses it. Occluder quads are one-sided (engine/face_mesh.h), so crossing one inside enters solid: a
//     centre well behind it (by more than a voxel's diagonal, so the solid voxel entered is not its own) is hidden.
// Everything else (centres near a surface, near depth discontinuities or behind mixed tiles) is left unsettled,
// for the walk. The bounds are conservative by construction: projections are in double with margins of 1e-4 pixel
// and relative depth margins of 1e-9, and quads are clipped against a plane close to the eye that no solid point of
// the view can lie in front of (the eye's own voxel is free).
#pragma once

#include "engine/camera.h"
#include "engine/face_mesh.h"
#include "engine/segment_visibility.h"
#include "engine/view_counting.h"
#include "engine/world.h"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <vector>

namespace vantage {

class OcclusionBounds {
 public:
  enum class Verdict : std::uint8_t { visible, hidden, unsettled };

  // `occluders` must be a FaceSet::occluders mesh up to date with `world`. Only the quads of chunks that meet
  // `region` (the box around the frustum) and come nearer than `max_depth` (the deepest a counted centre can lie)
  // are projected; centres outside the region or deeper must not be asked about.
  OcclusionBounds(const World& world, const FaceMesh& occluders, const Camera& camera, const Pose& pose,
                  const Eigen::AlignedBox3d& region, double max_depth);

  // The verdict for the centre of `voxel`. When unsettled, `free_until` (if given) receives how much of the
  // segment from the eye is known to touch nothing solid (VolumetricCandidate::free_until).
  Verdict verdict(const Eigen::Vector3i& voxel, std::uint32_t* free_until = nullptr) const;
  // A verdict that holds for the centres of every voxel in [first, last] (unsettled when it may differ between
  // them, or some of their segments leave the image).
  Verdict box_verdict(const Eigen::Vector3i& first, const Eigen::Vector3i& last) const;

  // Whether any bound could be made: false when the rounded eye lies on a voxel boundary or outside a free voxel
  // (every verdict is then unsettled).
  bool usable() const { return usable_; }

 private:
  struct Tile {
    double near;   // lower bound on the depth of the first solid contact of every ray of the tile
    double cover;  // upper bound on the depth at which every ray crosses a quad covering the tile (infinity: none)
  };
  // An occluder quad in the camera frame at the rounded eye.
  struct ViewQuad {
    int axis;      // the axis the quad is normal to
    double depth;  // its nearest corner's depth
    Eigen::Vector3d corners[4];
  };
  void add_quad(const ViewQuad& quad);
  // Whether all these camera-frame points lie behind the clip plane or beyond one side of the (widened) image.
  bool outside_view(const Eigen::Vector3d* points, int count) const;
  // A lattice point (engine/segment_visibility.h), resp. a voxel's centre, in the camera frame at the rounded eye.
  Eigen::Vector3d from_eye(const LatticePoint& lattice_point) const;
  Eigen::Vector3d centre_from_eye(const Eigen::Vector3i& voxel) const;
  int tile_column(double u) const;
  int tile_row(double v) const;

  const World& world_;
  const Camera& camera_;
  Eigen::Matrix3d camera_R_world_;
  double max_depth_;
  LatticePoint eye_;  // the rounded eye, in lattice units
  double clip_depth_ = 0.0;
  std::array<Eigen::Vector3d, 4> side_normals_;
  bool usable_ = false;
  int columns_ = 0, rows_ = 0;
  std::vector<Tile> tiles_;
};

}  // namespace vantage
