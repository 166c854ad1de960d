#include "engine/occlusion_bounds.h"

#include "engine/segment_visibility.h"
#include "engine/thread_scratch.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage {
namespace {

constexpr int kTilePixels = 2;          // tile edge; smaller tiles give tighter bounds for more work per quad
constexpr double kPixelMargin = 1e-4;   // how far (pixels) a projection may be off, generously
constexpr double kDepthMargin = 1e-9;   // relative
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Sutherland–Hodgman: the part of a convex polygon with z ≥ clip.
int clip_polygon(const Eigen::Vector3d* in, int count, double clip, Eigen::Vector3d* out) {
  int n = 0;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d& a = in[k];
    const Eigen::Vector3d& b = in[(k + 1) % count];
    const bool a_in = a.z() >= clip, b_in = b.z() >= clip;
    if (a_in) out[n++] = a;
    if (a_in != b_in) out[n++] = a + (b - a) * ((clip - a.z()) / (b.z() - a.z()));
  }
  return n;
}

}  // namespace

OcclusionBounds::OcclusionBounds(const World& world, const FaceMesh& occluders, const Camera& camera,
                                 const Pose& pose, const Eigen::AlignedBox3d& region, double max_depth)
    : world_(world), camera_(camera), camera_R_world_(pose.linear().transpose()), max_depth_(max_depth),
      eye_(eye_on_lattice(world, pose.translation())) {
  // The segments start at the lattice-rounded eye, so the bounds are made from there.
  const double res = world.resolution();
  Eigen::Vector3i eye_voxel;
  double clearance = kInfinity;  // distance from the eye to its voxel's faces
  for (int a = 0; a < 3; ++a) {
    eye_voxel[a] = int(eye_[a] / kEyeLattice);
    const std::int64_t inside = eye_[a] % kEyeLattice;
    clearance = std::min(clearance, double(std::min(inside, kEyeLattice - inside)) / double(kEyeLattice) * res);
  }
  // The bounds project occluders as a pinhole does; a distorted camera's candidates are all walked.
  if (camera.distorted()) return;
  // On a voxel face the eye touches the neighbour, which may be solid: then no bound holds, walk everything.
  if (!(clearance > 0.0) || !world.contains(eye_voxel) || world.at(eye_voxel).label != Label::free) return;
  // Every point of the view at depth z lies within z·√(1 + tan²x + tan²y) of the eye; below half the clearance
  // over that factor it is inside the eye's free voxel. Clipping quads there loses no solid point of the view.
  const double tan_x = (std::max(camera.cx + 0.5, camera.width - 0.5 - camera.cx) + 1.0) / camera.fx;
  const double tan_y = (std::max(camera.cy + 0.5, camera.height - 0.5 - camera.cy) + 1.0) / camera.fy;
  clip_depth_ = 0.5 * clearance / std::sqrt(1.0 + tan_x * tan_x + tan_y * tan_y);
  usable_ = true;

  columns_ = (camera.width + kTilePixels - 1) / kTilePixels;
  rows_ = (camera.height + kTilePixels - 1) / kTilePixels;
  tiles_.assign(std::size_t(columns_) * std::size_t(rows_), Tile{kInfinity, kInfinity});

  // The chunks that meet the region: a chunk's quads lie in its closed box.
  const Eigen::Vector3i chunks = chunk_dims(world);
  const Eigen::Vector3d lo = (region.min() - world.origin()) / (res * kChunkEdge);
  const Eigen::Vector3d hi = (region.max() - world.origin()) / (res * kChunkEdge);
  const Eigen::Vector3i first = (lo.array().floor().cast<int>() - 1).max(0).matrix();
  const Eigen::Vector3i last = hi.array().floor().cast<int>().min(chunks.array() - 1).matrix();
  side_normals_ = image_side_normals(camera, 1.0);  // widened by a pixel
  // The quads of the chunks in view, in the camera frame, nearest first: a quad behind a tile's cover changes
  // nothing there (the near bound is below the cover), so once the near quads have covered a tile the far ones
  // skip it.
  struct QuadsInViewTag;
  std::vector<ViewQuad>& quads_in_view = thread_scratch<QuadsInViewTag, std::vector<ViewQuad>>();  // reused: no allocation per view
  quads_in_view.clear();
  for (int z = first.z(); z <= last.z(); ++z)
    for (int y = first.y(); y <= last.y(); ++y)
      for (int x = first.x(); x <= last.x(); ++x) {
        const std::vector<FaceQuad>& quads = occluders.chunk_quads(chunk_index(world, {x, y, z}));
        if (quads.empty()) continue;
        Eigen::Vector3d box[8];
        for (int k = 0; k < 8; ++k)
          box[k] = from_eye(LatticePoint(x + (k & 1), y + ((k >> 1) & 1), z + (k >> 2)) *
                            (kChunkEdge * kEyeLattice));
        if (outside_view(box, 8)) continue;
        for (const FaceQuad& quad : quads) {
          ViewQuad view{quad.axis, kInfinity, {}};
          for (int k = 0; k < 4; ++k) {
            // Quad corners lie on voxel corners: their indices are exact.
            const Eigen::Vector3d index = ((quad.corners[k] - world.origin()) / res).array().round();
            view.corners[k] = from_eye(index.cast<std::int64_t>() * kEyeLattice);
            view.depth = std::min(view.depth, view.corners[k].z());
          }
          if (!outside_view(view.corners, 4)) quads_in_view.push_back(view);
        }
      }
  std::sort(quads_in_view.begin(), quads_in_view.end(),
            [](const ViewQuad& a, const ViewQuad& b) { return a.depth < b.depth; });
  for (const ViewQuad& quad : quads_in_view) add_quad(quad);
}

Eigen::Vector3d OcclusionBounds::from_eye(const LatticePoint& lattice_point) const {
  // The difference in integers, so that a world far from the origin loses no precision.
  return camera_R_world_ * ((lattice_point - eye_).cast<double>() * (world_.resolution() / double(kEyeLattice)));
}

Eigen::Vector3d OcclusionBounds::centre_from_eye(const Eigen::Vector3i& voxel) const {
  return from_eye(voxel.cast<std::int64_t>() * kEyeLattice + LatticePoint::Constant(kEyeLattice / 2));
}

bool OcclusionBounds::outside_view(const Eigen::Vector3d* points, int count) const {
  auto all = [&](auto&& outside) {
    for (int k = 0; k < count; ++k)
      if (!outside(points[k])) return false;
    return true;
  };
  if (all([&](const Eigen::Vector3d& p) { return p.z() < clip_depth_; })) return true;
  for (const Eigen::Vector3d& normal : side_normals_)
    if (all([&](const Eigen::Vector3d& p) { return normal.dot(p) < 0.0; })) return true;
  return false;
}

int OcclusionBounds::tile_column(double u) const { return int(std::floor((u + 0.5) / kTilePixels)); }
int OcclusionBounds::tile_row(double v) const { return int(std::floor((v + 0.5) / kTilePixels)); }

void OcclusionBounds::add_quad(const ViewQuad& quad) {
  const Eigen::Vector3d* corners = quad.corners;
  Eigen::Vector3d polygon[8];
  const int count = clip_polygon(corners, 4, clip_depth_, polygon);
  if (count < 3) return;
  const Camera& c = camera_;
  double u[8], v[8], u_min = kInfinity, u_max = -kInfinity, v_min = kInfinity, v_max = -kInfinity, z_min = kInfinity;
  for (int k = 0; k < count; ++k) {
    u[k] = c.fx * polygon[k].x() / polygon[k].z() + c.cx;
    v[k] = c.fy * polygon[k].y() / polygon[k].z() + c.cy;
    u_min = std::min(u_min, u[k]);
    u_max = std::max(u_max, u[k]);
    v_min = std::min(v_min, v[k]);
    v_max = std::max(v_max, v[k]);
    z_min = std::min(z_min, polygon[k].z());
  }
  // Beyond the deepest candidate a quad can neither touch a segment nor hide a centre (a voxel of slack for the
  // rounded eye, from which depths differ by a thousandth of a voxel).
  if (z_min > max_depth_ + world_.resolution()) return;
  const int col_first = std::max(0, tile_column(u_min - kPixelMargin));
  const int col_last = std::min(columns_ - 1, tile_column(u_max + kPixelMargin));
  const int row_first = std::max(0, tile_row(v_min - kPixelMargin));
  const int row_last = std::min(rows_ - 1, tile_row(v_max + kPixelMargin));
  if (col_first > col_last || row_first > row_last) return;

  // The quad's plane in the camera frame, n·p = d: along the ray r = ((u − cx)/fx, (v − cy)/fy, 1) it lies at
  // depth d / (n·r). 1/depth is linear in (u, v), so over a tile the depth runs between its values at the corners.
  const Eigen::Vector3d normal = camera_R_world_.col(quad.axis);
  const double d = normal.dot(corners[0]);
  double orientation = 0.0;  // sign of the projected polygon's area, for the inside test
  for (int k = 0; k < count; ++k) {
    const int n = (k + 1) % count;
    orientation += u[k] * v[n] - u[n] * v[k];
  }
  // Each edge as a line a·u + b·v + c, positive inside at the distance in pixels.
  double edge_a[8], edge_b[8], edge_c[8];
  bool coverable = orientation != 0.0;
  for (int e = 0; e < count && coverable; ++e) {
    const int n = (e + 1) % count;
    const double length = std::hypot(u[n] - u[e], v[n] - v[e]);
    if (!(length > 0.0)) {
      coverable = false;
      break;
    }
    const double sign = orientation > 0 ? 1.0 : -1.0;
    edge_a[e] = -sign * (v[n] - v[e]) / length;
    edge_b[e] = sign * (u[n] - u[e]) / length;
    edge_c[e] = -(edge_a[e] * u[e] + edge_b[e] * v[e]);
  }
  // n·r along the ray through (u, v) is linear: α·u + β·v + γ.
  const double alpha = normal.x() / c.fx, beta = normal.y() / c.fy;
  const double gamma = normal.z() - alpha * c.cx - beta * c.cy;
  for (int row = row_first; row <= row_last; ++row)
    for (int col = col_first; col <= col_last; ++col) {
      Tile& tile = tiles_[std::size_t(row) * std::size_t(columns_) + std::size_t(col)];
      if (z_min >= tile.cover) continue;
      const double tile_u[2] = {col * kTilePixels - 0.5 - kPixelMargin,
                                std::min((col + 1) * kTilePixels, c.width) - 0.5 + kPixelMargin};
      const double tile_v[2] = {row * kTilePixels - 0.5 - kPixelMargin,
                                std::min((row + 1) * kTilePixels, c.height) - 0.5 + kPixelMargin};
      bool plane_ahead = d != 0.0;
      double depth_lo = kInfinity, depth_hi = 0.0;
      bool covered = plane_ahead && coverable;
      for (int k = 0; k < 4; ++k) {
        const double tu = tile_u[k & 1], tv = tile_v[k >> 1];
        const double s = alpha * tu + beta * tv + gamma;
        // The plane must be ahead along every corner ray, or the depth is not monotonic over the tile.
        if (!(s != 0.0 && (s > 0) == (d > 0))) plane_ahead = false;
        if (plane_ahead) {
          depth_lo = std::min(depth_lo, d / s);
          depth_hi = std::max(depth_hi, d / s);
        }
        // The tile corner must lie inside the projected polygon, a margin away from every edge.
        for (int e = 0; covered && e < count; ++e)
          covered = edge_a[e] * tu + edge_b[e] * tv + edge_c[e] >= kPixelMargin;
      }
      const double near = plane_ahead ? std::max(z_min, depth_lo) : z_min;
      tile.near = std::min(tile.near, near * (1.0 - kDepthMargin));
      if (covered && plane_ahead) {
        const double cover = depth_hi * (1.0 + kDepthMargin);
        tile.cover = std::min(tile.cover, cover);
      }
    }
}

OcclusionBounds::Verdict OcclusionBounds::box_verdict(const Eigen::Vector3i& first, const Eigen::Vector3i& last) const {
  if (!usable_) return Verdict::unsettled;
  // The centres' box projects inside the bounding box of its corners' projections, at depths between theirs.
  double u_min = kInfinity, u_max = -kInfinity, v_min = kInfinity, v_max = -kInfinity;
  double z_min = kInfinity, z_max = -kInfinity;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3i corner(k & 1 ? last.x() : first.x(), k & 2 ? last.y() : first.y(),
                                 k & 4 ? last.z() : first.z());
    const Eigen::Vector3d p = centre_from_eye(corner);
    if (!(p.z() > clip_depth_)) return Verdict::unsettled;
    const double u = camera_.fx * p.x() / p.z() + camera_.cx, v = camera_.fy * p.y() / p.z() + camera_.cy;
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  // Every ray from the eye to a centre of the box falls in these tiles. Where some fall outside the image (the
  // frustum rule uses the true eye, the segments the rounded one), no tile speaks for them.
  const int col_first = tile_column(u_min - kPixelMargin), col_last = tile_column(u_max + kPixelMargin);
  const int row_first = tile_row(v_min - kPixelMargin), row_last = tile_row(v_max + kPixelMargin);
  if (col_first < 0 || row_first < 0 || col_last >= columns_ || row_last >= rows_) return Verdict::unsettled;
  bool visible = true, hidden = true;
  const double hidden_depth = z_min - std::sqrt(3.0) * world_.resolution();
  for (int row = row_first; row <= row_last && (visible || hidden); ++row)
    for (int col = col_first; col <= col_last; ++col) {
      const Tile& tile = tiles_[std::size_t(row) * std::size_t(columns_) + std::size_t(col)];
      visible = visible && z_max < tile.near;
      hidden = hidden && hidden_depth > tile.cover;
    }
  return visible ? Verdict::visible : hidden ? Verdict::hidden : Verdict::unsettled;
}

OcclusionBounds::Verdict OcclusionBounds::verdict(const Eigen::Vector3i& voxel, std::uint32_t* free_until) const {
  if (free_until) *free_until = 0;
  if (!usable_) return Verdict::unsettled;
  const Eigen::Vector3d p = centre_from_eye(voxel);
  if (!(p.z() > clip_depth_)) return Verdict::unsettled;
  const int col = tile_column(camera_.fx * p.x() / p.z() + camera_.cx);
  const int row = tile_row(camera_.fy * p.y() / p.z() + camera_.cy);
  if (col < 0 || col >= columns_ || row < 0 || row >= rows_) return Verdict::unsettled;
  const Tile& tile = tiles_[std::size_t(row) * std::size_t(columns_) + std::size_t(col)];
  // Nothing solid along the whole segment, the candidate's own voxel included.
  if (p.z() < tile.near) return Verdict::visible;
  // The segment crosses the covering quad inside it (the tile lies inside the quad's projection, a margin from its
  // edges), so it enters a solid voxel there: the quad is one-sided (engine/face_mesh.h), and the segment is not
  // parallel to either in-plane axis at the crossing, since a centre's coordinates are never on a voxel boundary.
  // The voxel's points lie within half a diagonal of its centre, so a crossing a diagonal in front of the centre
  // enters a solid voxel that is not the candidate's.
  if (p.z() - std::sqrt(3.0) * world_.resolution() > tile.cover) return Verdict::hidden;
  // Depth is linear along the segment: up to t = near / depth it touches nothing solid (rounded down; near is
  // finite here, or the centre would be visible).
  if (free_until) *free_until = std::uint32_t(std::min(1.0, tile.near / p.z()) * double(1u << kFreeUntilBits));
  return Verdict::unsettled;
}

}  // namespace vantage
