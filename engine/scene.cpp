// Scene files (YAML) → labelled World.
//
// Schema (also in assets/scenes/README.md). Lengths in metres, angles in degrees (rpy_deg only).
//
//   resolution: 0.05                          # required, > 0
//   bounds: {min: [x, y, z], max: [x, y, z]}  # required, min < max; world = World::covering(bounds, resolution)
//   default: free                             # optional (free): free | unknown, label of everything not covered
//   objects:                                  # optional; applied in order, later ones overwrite earlier ones
//     - name: table                           # optional, for the reader
//       box: {size: [sx, sy, sz]}             # exactly one shape: box, centred at position
//       cylinder: {radius: r, height: h}      #   or a cylinder, axis = local z, centred at position
//       sphere: {radius: r}                   #   or a sphere, centred at position
//       mesh: {file: ../meshes/x.obj, scale: 1.0}  # or a closed mesh (path relative to this file, scale
//                                             #   optional, default 1); the mesh's own origin goes to position
//       pose: {position: [x, y, z], rpy_deg: [roll, pitch, yaw]}  # optional, both keys optional (zeros);
//                                             #   rotation = Rz(yaw)·Ry(pitch)·Rx(roll), about fixed world axes
//       label: occupied                       # required: occupied | unknown | free | landmark
//       id: 7                                 # required for landmark (1..65535), forbidden otherwise
//       texture: noise                        # optional (noise) for occupied and landmark, forbidden otherwise:
//                                             #   noise | plain, how the grey render shades its surface
//   unknown_regions: [{min: [..], max: [..]}, ...]  # optional; marked unknown after the objects
//   landmarks:                                # optional; applied last, onto occupied voxels
//     points: [{position: [x, y, z], id: 3}, ...]   # the voxel containing the point must be occupied
//     random: {count: 20, seed: 1, first_id: 1,     # ids first_id.. on distinct exposed occupied voxels
//              within: {min: [..], max: [..]}}      #   (occupied with a free 6-neighbour); within optional
//                                             # landmarks keep the texture of the voxel they mark
//
// A voxel belongs to a shape when its centre is inside it (boundary included). Meshes are voxelised as solids
// by parity along vertical lines through the voxel centres, so they must be closed. Unknown keys, repeated keys,
// non-finite numbers and shapes that miss the world bounds entirely are errors: a typo must not pass silently.
#include "engine/scene.h"

#include "engine/error.h"
#include "engine/yaml_fields.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <tuple>
#include <vector>

namespace vantage {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3i;

// Brick tables beyond this (about 400 MB) are far more than any scene needs; refusing them turns a unit slip
// (resolution in millimetres) into an error instead of an out-of-memory kill.
constexpr double kMaxBricks = double(1 << 24);

// Built by append: operator+ chains trip a false -Wrestrict in GCC 12's libstdc++.
std::string quote_point(const Vector3d& p) {
  std::string text = "(";
  text.append(quote_number(p.x())).append(", ").append(quote_number(p.y())).append(", ");
  return text.append(quote_number(p.z())).append(")");
}

// What an object writes into the voxels it covers: its cell and its texture (noise for free and unknown objects,
// so that a voxel carved out of a plain object and filled again by a noise one reads noise).
struct Paint {
  Cell cell;
  Texture texture = Texture::noise;
};

void paint(World& world, const Vector3i& lo, const Vector3i& hi, const Paint& paint) {
  world.fill(lo, hi, paint.cell);
  world.fill_texture(lo, hi, paint.texture);
}

// --- voxel index arithmetic ---

// Indices [first, last] of the voxels along `axis` whose centres lie in [lo, hi], clipped to the world.
struct IndexRange {
  int first = 0, last = -1;
  bool empty() const { return first > last; }
};

IndexRange centres_within(const World& world, int axis, double lo, double hi) {
  const double origin = world.origin()[axis], resolution = world.resolution();
  const double first = std::ceil((lo - origin) / resolution - 0.5);
  const double last = std::floor((hi - origin) / resolution - 0.5);
  if (std::isnan(first) || std::isnan(last)) return {};
  // Clamped in floating point first: a far-away triangle must not overflow the int conversion.
  const double count = world.dims()[axis];
  return {int(std::clamp(first, 0.0, count)), int(std::clamp(last, -1.0, count - 1))};
}

// centres_within made exact: centres_within estimates the indices in floating point, and its rounding may gain or
// lose an edge voxel; from that estimate this steps until each voxel's own centre (World::centre) passes the test
// AlignedBox::contains makes on every axis, lo <= centre <= hi. NaN bounds give an empty range.
IndexRange exact_centres_within(const World& world, int axis, double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi)) return {};
  const auto centre = [&](int index) {
    Vector3i voxel = Vector3i::Zero();
    voxel[axis] = index;
    return world.centre(voxel)[axis];
  };
  const int size = world.dims()[axis];
  IndexRange range = centres_within(world, axis, lo, hi);
  range.first = std::min(range.first, size);
  while (range.first > 0 && centre(range.first - 1) >= lo) --range.first;
  while (range.first < size && centre(range.first) < lo) ++range.first;
  range.last = std::max(range.last, -1);
  while (range.last < size - 1 && centre(range.last + 1) <= hi) ++range.last;
  while (range.last >= 0 && centre(range.last) > hi) --range.last;
  return range;
}

// Sets the voxels of column (x, y) whose centres have z in [z_lo, z_hi].
// Returns how many voxels it painted.
std::int64_t fill_column(World& world, int x, int y, double z_lo, double z_hi, const Paint& with) {
  const IndexRange zs = centres_within(world, 2, z_lo, z_hi);
  if (zs.empty()) return 0;
  paint(world, {x, y, zs.first}, {x + 1, y + 1, zs.last + 1}, with);
  return zs.last - zs.first + 1;
}

double column_centre(const World& world, int axis, int index) {
  return world.origin()[axis] + (index + 0.5) * world.resolution();
}

// --- convex primitives ---

// A parameter interval [enter, exit] along a line.
struct Interval {
  double enter, exit;
};

std::optional<Interval> intersect(std::optional<Interval> a, std::optional<Interval> b) {
  if (!a || !b) return std::nullopt;
  const Interval both{std::max(a->enter, b->enter), std::min(a->exit, b->exit)};
  if (both.enter > both.exit) return std::nullopt;
  return both;
}

// The t with lo <= origin + t·direction <= hi along one axis.
std::optional<Interval> slab(double origin, double direction, double lo, double hi) {
  if (direction == 0) {
    if (origin < lo || origin > hi) return std::nullopt;
    return Interval{-INFINITY, INFINITY};
  }
  const double t0 = (lo - origin) / direction, t1 = (hi - origin) / direction;
  return Interval{std::min(t0, t1), std::max(t0, t1)};
}

// The t with a·t² + 2·b·t + c <= 0, for a >= 0.
std::optional<Interval> inside_quadric(double a, double b, double c) {
  if (a == 0) {
    if (c > 0) return std::nullopt;
    return Interval{-INFINITY, INFINITY};
  }
  const double discriminant = b * b - a * c;
  if (discriminant < 0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  return Interval{(-b - root) / a, (-b + root) / a};
}

struct ConvexSolid {
  enum class Shape { box, cylinder, sphere } shape;
  Vector3d half_size = Vector3d::Zero();  // box
  double radius = 0, half_height = 0;     // cylinder (axis = local z), sphere (radius)
  Eigen::Isometry3d world_T_local = Eigen::Isometry3d::Identity();

  Eigen::AlignedBox3d world_box() const {
    const Eigen::Matrix3d& rotation = world_T_local.linear();
    const Vector3d centre = world_T_local.translation();
    Vector3d extent = Vector3d::Zero();
    switch (shape) {
      case Shape::box: extent = rotation.cwiseAbs() * half_size; break;
      case Shape::sphere: extent.setConstant(radius); break;
      case Shape::cylinder:
        for (int axis = 0; axis < 3; ++axis) {
          const double along = std::abs(rotation(axis, 2));
          extent[axis] = along * half_height + radius * std::sqrt(std::max(0.0, 1.0 - along * along));
        }
        break;
    }
    return {centre - extent, centre + extent};
  }

  // The world heights z at which the vertical line through (x, y) is inside the solid.
  std::optional<Interval> heights_inside(double x, double y) const {
    const Eigen::Matrix3d local_R_world = world_T_local.linear().transpose();
    const Vector3d o = local_R_world * (Vector3d(x, y, 0) - world_T_local.translation());
    const Vector3d d = local_R_world.col(2);  // the world's +z in the local frame, so t is the world height
    switch (shape) {
      case Shape::box: {
        std::optional<Interval> t = slab(o.x(), d.x(), -half_size.x(), half_size.x());
        t = intersect(t, slab(o.y(), d.y(), -half_size.y(), half_size.y()));
        return intersect(t, slab(o.z(), d.z(), -half_size.z(), half_size.z()));
      }
      case Shape::sphere: return inside_quadric(d.squaredNorm(), o.dot(d), o.squaredNorm() - radius * radius);
      case Shape::cylinder: {
        const Vector2d o2 = o.head<2>(), d2 = d.head<2>();
        return intersect(inside_quadric(d2.squaredNorm(), o2.dot(d2), o2.squaredNorm() - radius * radius),
                         slab(o.z(), d.z(), -half_height, half_height));
      }
    }
    return std::nullopt;
  }
};

// Returns how many voxels it painted (those whose centres lie inside the solid).
std::int64_t fill_convex(World& world, const ConvexSolid& solid, const Paint& with) {
  const Eigen::AlignedBox3d box = solid.world_box();
  const IndexRange xs = centres_within(world, 0, box.min().x(), box.max().x());
  const IndexRange ys = centres_within(world, 1, box.min().y(), box.max().y());
  if (xs.empty() || ys.empty()) return 0;
  if (solid.shape == ConvexSolid::Shape::box && solid.world_T_local.linear() == Eigen::Matrix3d::Identity()) {
    // One fill keeps whole bricks uniform (floors, walls, big unknown blocks stay cheap).
    const IndexRange zs = centres_within(world, 2, box.min().z(), box.max().z());
    if (zs.empty()) return 0;
    paint(world, {xs.first, ys.first, zs.first}, {xs.last + 1, ys.last + 1, zs.last + 1}, with);
    return std::int64_t(xs.last - xs.first + 1) * (ys.last - ys.first + 1) * (zs.last - zs.first + 1);
  }
  std::int64_t painted = 0;
  for (int y = ys.first; y <= ys.last; ++y)
    for (int x = xs.first; x <= xs.last; ++x)
      if (const auto heights = solid.heights_inside(column_centre(world, 0, x), column_centre(world, 1, y)))
        painted += fill_column(world, x, y, heights->enter, heights->exit, with);
  return painted;
}

// --- meshes ---

struct Triangle {
  Vector3d a, b, c;
};

// Which side of the directed edge u → v the point p lies on, +1 or -1, never 0. The edge is evaluated with its
// endpoints in a canonical order, so the two triangles sharing an edge get exactly opposite answers; a point
// exactly on the line is decided as if it were moved by (ε, ε²), the same for every triangle. Together these make
// a vertical line through a shared edge or vertex cross exactly one of the triangles around it.
int side_of_edge(const Vector2d& u, const Vector2d& v, const Vector2d& p) {
  const bool swapped = std::tie(v.x(), v.y()) < std::tie(u.x(), u.y());
  const Vector2d& a = swapped ? v : u;
  const Vector2d& b = swapped ? u : v;
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  double w = dx * (p.y() - a.y()) - dy * (p.x() - a.x());
  if (w == 0) w = dy != 0 ? -dy : dx;
  const int side = w > 0 ? 1 : -1;
  return swapped ? -side : side;
}

double edge_value(const Vector2d& u, const Vector2d& v, const Vector2d& p) {
  return (v.x() - u.x()) * (p.y() - u.y()) - (v.y() - u.y()) * (p.x() - u.x());
}

// The height at which the vertical line through p crosses the triangle, if it does.
std::optional<double> crossing_height(const Triangle& t, const Vector2d& p) {
  const Vector2d a = t.a.head<2>(), b = t.b.head<2>(), c = t.c.head<2>();
  const int side = side_of_edge(a, b, p);
  if (side_of_edge(b, c, p) != side || side_of_edge(c, a, p) != side) return std::nullopt;
  // Barycentric weights from the (unperturbed) edge values; a sliver too thin for them gets its mean height.
  const double wa = edge_value(b, c, p), wb = edge_value(c, a, p), wc = edge_value(a, b, p);
  const double sum = wa + wb + wc;
  const double z = sum != 0 ? (wa * t.a.z() + wb * t.b.z() + wc * t.c.z()) / sum : (t.a.z() + t.b.z() + t.c.z()) / 3;
  return std::clamp(z, std::min({t.a.z(), t.b.z(), t.c.z()}), std::max({t.a.z(), t.b.z(), t.c.z()}));
}

using MeshFailure = std::function<void(const std::string& value, const std::string& expected)>;

std::vector<Triangle> read_mesh(const std::filesystem::path& file, const Eigen::Affine3d& world_T_mesh,
                                const MeshFailure& fail) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) fail(file.string(), "an existing mesh file");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode)
    fail(file.string(), std::string("a mesh file assimp can read (assimp: ") + importer.GetErrorString() + ")");

  std::vector<Triangle> triangles;
  // Node transforms matter for glTF (and any format with a node hierarchy); OBJ, PLY and STL have identity nodes.
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 scene_T_node = parent * node->mTransformation;
    Eigen::Affine3d node_transform;
    node_transform.matrix() << scene_T_node.a1, scene_T_node.a2, scene_T_node.a3, scene_T_node.a4,
        scene_T_node.b1, scene_T_node.b2, scene_T_node.b3, scene_T_node.b4, scene_T_node.c1, scene_T_node.c2,
        scene_T_node.c3, scene_T_node.c4, 0, 0, 0, 1;
    const Eigen::Affine3d world_T_node = world_T_mesh * node_transform;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      std::vector<Vector3d> vertices(mesh->mNumVertices);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& p = mesh->mVertices[v];
        const Vector3d local(p.x, p.y, p.z);
        if (!local.allFinite())
          fail(file.string(), "finite vertex coordinates (vertex " + std::to_string(v) + " of mesh " +
                                  std::to_string(node->mMeshes[m]) + " is " + quote_point(local) + ")");
        vertices[v] = world_T_node * local;
        if (!vertices[v].allFinite())
          fail(file.string(), "a transform that keeps vertex coordinates finite");
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines bound no volume
        triangles.push_back({vertices[face.mIndices[0]], vertices[face.mIndices[1]], vertices[face.mIndices[2]]});
      }
    }
    for (unsigned child = 0; child < node->mNumChildren; ++child) visit(node->mChildren[child], scene_T_node);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  if (triangles.empty()) fail(file.string(), "a mesh with at least one triangle");
  return triangles;
}

// Parity fill: each vertical line through voxel centres enters and leaves the closed surface in turn.
void fill_mesh(World& world, const std::vector<Triangle>& triangles, const Paint& with, const MeshFailure& fail,
               const std::string& file) {
  struct Crossing {
    std::int64_t column;
    double z;
    bool operator<(const Crossing& other) const { return std::tie(column, z) < std::tie(other.column, other.z); }
  };
  const std::int64_t row_length = world.dims().x();
  std::vector<Crossing> crossings;
  for (const Triangle& t : triangles) {
    const IndexRange xs = centres_within(world, 0, std::min({t.a.x(), t.b.x(), t.c.x()}),
                                         std::max({t.a.x(), t.b.x(), t.c.x()}));
    const IndexRange ys = centres_within(world, 1, std::min({t.a.y(), t.b.y(), t.c.y()}),
                                         std::max({t.a.y(), t.b.y(), t.c.y()}));
    for (int y = ys.first; y <= ys.last; ++y)
      for (int x = xs.first; x <= xs.last; ++x)
        if (const auto z = crossing_height(t, {column_centre(world, 0, x), column_centre(world, 1, y)}))
          crossings.push_back({std::int64_t(y) * row_length + x, *z});
  }
  std::sort(crossings.begin(), crossings.end());
  for (std::size_t begin = 0; begin < crossings.size();) {
    std::size_t end = begin;
    while (end < crossings.size() && crossings[end].column == crossings[begin].column) ++end;
    const int x = int(crossings[begin].column % row_length), y = int(crossings[begin].column / row_length);
    if ((end - begin) % 2 != 0)
      fail(file, "a closed (watertight) mesh; the vertical line at (x, y) = (" +
                     quote_number(column_centre(world, 0, x)) + ", " + quote_number(column_centre(world, 1, y)) +
                     ") crosses its surface an odd number of times");
    for (std::size_t i = begin; i < end; i += 2) fill_column(world, x, y, crossings[i].z, crossings[i + 1].z, with);
    begin = end;
  }
}

// --- landmarks ---

bool is_exposed_occupied(const World& world, const Vector3i& voxel) {
  if (world.at(voxel).label != Label::occupied) return false;
  for (int axis = 0; axis < 3; ++axis)
    for (int step : {-1, 1}) {
      Vector3i neighbour = voxel;
      neighbour[axis] += step;
      if (world.contains(neighbour) && world.at(neighbour).is_free()) return true;
    }
  return false;
}

// In (z, y, x) order, so that the choice below depends on the scene only, not on the brick layout.
std::vector<Vector3i> exposed_occupied_voxels(const World& world, const std::optional<Eigen::AlignedBox3d>& within) {
  // Only the voxels whose centres lie in `within` are looked at, in the order of the result (no sort), and only in
  // the bricks that can hold one, found once per brick: a uniform brick of anything but occupied holds none, and of a
  // uniformly occupied one only the voxels on its faces can be exposed (the others have their six neighbours in it).
  // Scanning and sorting every voxel of the world was most of the time of loading a large scene with landmarks.
  Vector3i lo = Vector3i::Zero(), hi = world.dims() - Vector3i::Ones();  // inclusive
  if (within)
    for (int axis = 0; axis < 3; ++axis) {
      const IndexRange range = exact_centres_within(world, axis, within->min()[axis], within->max()[axis]);
      lo[axis] = range.first;
      hi[axis] = range.last;
    }
  const auto on_brick_face = [](int index) {
    return (index & (kBrickEdge - 1)) == 0 || (index & (kBrickEdge - 1)) == kBrickEdge - 1;
  };
  std::vector<Vector3i> voxels;
  if ((lo.array() > hi.array()).any()) return voxels;
  const Vector3i brick_lo = lo / kBrickEdge, brick_hi = hi / kBrickEdge;
  std::vector<std::vector<int>> bricks_of_row(std::size_t(brick_hi.y() - brick_lo.y() + 1));  // bx per by, of a layer
  for (int bz = brick_lo.z(); bz <= brick_hi.z(); ++bz) {
    for (int by = brick_lo.y(); by <= brick_hi.y(); ++by) {
      std::vector<int>& row = bricks_of_row[std::size_t(by - brick_lo.y())];
      row.clear();
      for (int bx = brick_lo.x(); bx <= brick_hi.x(); ++bx) {
        const std::int64_t brick = world.brick_index({bx, by, bz});
        if (world.brick_cells(brick) || world.brick_fill(brick).label == Label::occupied) row.push_back(bx);
      }
    }
    for (int z = std::max(lo.z(), bz * kBrickEdge); z <= std::min(hi.z(), bz * kBrickEdge + kBrickEdge - 1); ++z)
      for (int by = brick_lo.y(); by <= brick_hi.y(); ++by)
        for (int y = std::max(lo.y(), by * kBrickEdge); y <= std::min(hi.y(), by * kBrickEdge + kBrickEdge - 1); ++y) {
          const bool row_on_face = on_brick_face(y) || on_brick_face(z);
          for (const int bx : bricks_of_row[std::size_t(by - brick_lo.y())]) {
            const Cell* cells = world.brick_cells(world.brick_index({bx, by, bz}));
            for (int x = std::max(lo.x(), bx * kBrickEdge); x <= std::min(hi.x(), bx * kBrickEdge + kBrickEdge - 1); ++x) {
              const Vector3i voxel(x, y, z);
              if (cells ? cells[World::brick_offset(voxel)].label != Label::occupied : !(row_on_face || on_brick_face(x)))
                continue;
              if (is_exposed_occupied(world, voxel)) voxels.push_back(voxel);
            }
          }
        }
  }
  return voxels;
}

// Uniform in [0, bound) from the raw 64-bit stream (std::uniform_int_distribution differs between libraries, and
// the same seed must give the same landmarks everywhere).
std::uint64_t uniform_below(std::mt19937_64& engine, std::uint64_t bound) {
  const std::uint64_t reject_below = (0 - bound) % bound;  // 2^64 mod bound: the biased low end
  std::uint64_t draw;
  do draw = engine();
  while (draw < reject_below);
  return draw % bound;
}

// --- the reader ---

class SceneReader {
 public:
  explicit SceneReader(std::string path) : path_(std::move(path)) {
    directory_ = std::filesystem::path(path_).parent_path();
  }

  // The scene in `text` when given, else in the file.
  World read(const std::optional<std::string>& text = std::nullopt) {
    const YamlValue root = text ? load_yaml_text(*text, path_, "YAML scene") : load_yaml_file(path_, "YAML scene file");
    try {
      return build(root);
    } catch (const YAML::Exception& e) {  // a yaml-cpp contract this reader missed; still bad input
      throw InputError(path_, e.mark.line + 1, "yaml", e.msg, "a well-formed scene");
    } catch (const InputError& e) {  // the world's own checks (its memory budget) know no file
      throw in_file(e, path_);
    }
  }

 private:
  static Eigen::AlignedBox3d min_max_box(const YamlValue& value) {
    const YamlMap box = value.mapping({"min", "max"});
    const YamlValue min = box.required("min"), max = box.required("max");
    const Vector3d lo = min.vector3(), hi = max.vector3();
    for (int axis = 0; axis < 3; ++axis)
      if (!(lo[axis] < hi[axis])) max.fail("max > min on every axis (min is " + min.text() + ")");
    return {lo, hi};
  }

  static Eigen::Isometry3d pose(const YamlValue& value) {
    const YamlMap fields = value.mapping({"position", "rpy_deg"});
    Eigen::Isometry3d world_T_local = Eigen::Isometry3d::Identity();
    if (const auto position = fields.optional("position")) world_T_local.translation() = position->vector3();
    if (const auto rpy = fields.optional("rpy_deg")) {
      const Vector3d radians = rpy->vector3() * (std::numbers::pi / 180.0);
      world_T_local.linear() = (Eigen::AngleAxisd(radians.z(), Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(radians.y(), Vector3d::UnitY()) *
                                Eigen::AngleAxisd(radians.x(), Vector3d::UnitX()))
                                   .toRotationMatrix();
    }
    return world_T_local;
  }

  static Texture texture(const YamlMap& object, Cell cell) {
    const std::optional<YamlValue> value = object.optional("texture");
    if (!value) return Texture::noise;
    // Only solid voxels show a surface; a texture on anything else would be ignored, so it is refused instead.
    if (!cell.is_solid())
      value->fail("no texture unless label is occupied or landmark (label is " + to_string(cell.label) + ")");
    const std::string name = value->string();
    if (name == "noise") return Texture::noise;
    if (name == "plain") return Texture::plain;
    value->fail("noise or plain");
  }

  static Cell label(const YamlMap& object) {
    const YamlValue label_value = object.required("label");
    const std::string name = label_value.string();
    const std::optional<YamlValue> id = object.optional("id");
    if (name == "landmark")
      return Cell::landmark(
          std::uint16_t(object.required("id", "an id (1..65535) for a landmark object").integer(1, 65535)));
    if (id) id->fail("no id unless label is landmark (label is " + name + ")");
    if (name == "occupied") return Cell::occupied();
    if (name == "unknown") return Cell::unknown();
    if (name == "free") return Cell::free();
    label_value.fail("one of occupied | unknown | free | landmark");
  }

  static World make_world(const YamlMap& root) {
    const YamlValue resolution_value = root.required("resolution");
    const double resolution = resolution_value.positive();
    if (!(resolution >= kMinResolution && resolution <= kMaxResolution)) resolution_value.fail(kResolutionRange);
    const YamlValue bounds_value = root.required("bounds");
    const Eigen::AlignedBox3d bounds = min_max_box(bounds_value);
    double bricks = 1;
    for (int axis = 0; axis < 3; ++axis) {
      const double voxels = std::ceil(bounds.max()[axis] / resolution) - std::floor(bounds.min()[axis] / resolution);
      if (!(voxels <= double(1 << 20)))
        bounds_value.fail("at most 1048576 voxels per axis at resolution " + quote_number(resolution));
      bricks *= std::ceil(voxels / kBrickEdge);
    }
    if (bricks > kMaxBricks)
      bounds_value.fail("a world of at most 16777216 bricks of 8³ voxels at resolution " + quote_number(resolution));

    Cell fill = Cell::free();
    if (const auto default_value = root.optional("default")) {
      const std::string name = default_value->string();
      if (name == "unknown") fill = Cell::unknown();
      else if (name != "free") default_value->fail("free or unknown");
    }
    try {
      return World::covering(bounds, resolution, fill);
    } catch (const InputError& e) {
      bounds_value.fail(e.value(), e.expected());
    }
  }

  static void check_overlaps_world(const World& world, const Eigen::AlignedBox3d& box, const YamlValue& value) {
    if (!world.bounds().intersects(box))
      value.fail("extent " + quote_point(box.min()) + " to " + quote_point(box.max()),
                 "a shape that overlaps the world bounds " + quote_point(world.bounds().min()) + " to " +
                     quote_point(world.bounds().max()));
  }

  void apply_object(World& world, const YamlValue& value) const {
    const YamlMap object =
        value.mapping({"name", "box", "cylinder", "sphere", "mesh", "pose", "label", "id", "texture"});
    if (const auto name = object.optional("name")) name->string();
    const Cell cell = label(object);
    const Paint with{cell, texture(object, cell)};
    const auto pose_value = object.optional("pose");
    const Eigen::Isometry3d world_T_local = pose_value ? pose(*pose_value) : Eigen::Isometry3d::Identity();

    std::vector<std::string> shapes;
    for (const char* shape : {"box", "cylinder", "sphere", "mesh"})
      if (object.optional(shape)) shapes.push_back(shape);
    if (shapes.size() != 1)
      value.fail(shapes.empty() ? "no shape" : shapes[0] + " and " + shapes[1],
                 "exactly one of box | cylinder | sphere | mesh");
    const std::string& shape = shapes[0];
    const YamlValue shape_value = object.required(shape);

    if (shape == "mesh") {
      apply_mesh(world, shape_value, world_T_local, with);
      return;
    }
    ConvexSolid solid;
    solid.world_T_local = world_T_local;
    if (shape == "box") {
      solid.shape = ConvexSolid::Shape::box;
      const YamlValue size = shape_value.mapping({"size"}).required("size");
      solid.half_size = size.vector3() / 2;
      for (const YamlValue& side : size.list()) side.positive();
    } else if (shape == "cylinder") {
      solid.shape = ConvexSolid::Shape::cylinder;
      const YamlMap cylinder = shape_value.mapping({"radius", "height"});
      solid.radius = cylinder.required("radius").positive();
      solid.half_height = cylinder.required("height").positive() / 2;
    } else {
      solid.shape = ConvexSolid::Shape::sphere;
      solid.radius = shape_value.mapping({"radius"}).required("radius").positive();
    }
    check_overlaps_world(world, solid.world_box(), shape_value);
    // A voxel is the solid's when its centre lies inside: a shape that holds no centre would vanish from the
    // world without a word (issue 19: a box smaller than a voxel).
    if (fill_convex(world, solid, with) == 0)
      shape_value.fail("extent " + quote_point(solid.world_box().min()) + " to " + quote_point(solid.world_box().max()),
                       "a shape that holds at least one voxel centre at resolution " + quote_number(world.resolution()) +
                           " (smaller ones vanish from the grid)");
  }

  void apply_mesh(World& world, const YamlValue& value, const Eigen::Isometry3d& world_T_local,
                  const Paint& with) const {
    const YamlMap mesh = value.mapping({"file", "scale"});
    const YamlValue file_value = mesh.required("file");
    const std::filesystem::path relative = file_value.string();
    const std::filesystem::path file = relative.is_absolute() ? relative : directory_ / relative;
    const auto scale_value = mesh.optional("scale");
    const double scale = scale_value ? scale_value->positive() : 1.0;

    const MeshFailure fail_here = [&](const std::string& failed, const std::string& expected) {
      file_value.fail(failed, expected);
    };
    const Eigen::Affine3d world_T_mesh = world_T_local * Eigen::Scaling(scale);
    const std::vector<Triangle> triangles = read_mesh(file, world_T_mesh, fail_here);
    Eigen::AlignedBox3d extent;
    for (const Triangle& t : triangles) extent.extend(t.a).extend(t.b).extend(t.c);
    check_overlaps_world(world, extent, value);
    fill_mesh(world, triangles, with, fail_here, file.string());
  }

  static void apply_unknown_regions(World& world, const YamlValue& value) {
    for (const YamlValue& region_value : value.list("a list of {min, max} boxes")) {
      const Eigen::AlignedBox3d box = min_max_box(region_value);
      check_overlaps_world(world, box, region_value);
      ConvexSolid region{ConvexSolid::Shape::box};
      region.half_size = box.sizes() / 2;
      region.world_T_local.translation() = box.center();
      fill_convex(world, region, {Cell::unknown()});
    }
  }

  static void apply_landmark_points(World& world, const YamlValue& value) {
    for (const YamlValue& point_value : value.list("a list of {position, id}")) {
      const YamlMap point = point_value.mapping({"position", "id"});
      const YamlValue position_value = point.required("position");
      const Vector3d position = position_value.vector3();
      const auto id = std::uint16_t(point.required("id").integer(1, 65535));
      const std::optional<Vector3i> voxel = world.voxel_at(position);
      if (!voxel)
        position_value.fail("a point inside the world bounds " + quote_point(world.bounds().min()) + " to " +
                            quote_point(world.bounds().max()));
      const Cell found = world.at(*voxel);
      if (found.label != Label::occupied)
        position_value.fail("a point in an occupied voxel (this one is " + to_string(found.label) + ")");
      world.set(*voxel, Cell::landmark(id));
    }
  }

  static void apply_random_landmarks(World& world, const YamlValue& value) {
    const YamlMap random = value.mapping({"count", "seed", "first_id", "within"});
    const YamlValue count_value = random.required("count");
    const long long count = count_value.integer(1, 65535);
    const auto seed = std::uint64_t(random.required("seed").integer(0, std::numeric_limits<long long>::max()));
    const long long first_id = random.required("first_id").integer(1, 65535);
    if (first_id + count - 1 > 65535)
      count_value.fail("a count that keeps ids first_id.. within 65535 (first_id is " + std::to_string(first_id) + ")");
    std::optional<Eigen::AlignedBox3d> within;
    if (const auto within_value = random.optional("within")) within = min_max_box(*within_value);

    std::vector<Vector3i> candidates = exposed_occupied_voxels(world, within);
    if (candidates.size() < std::size_t(count))
      count_value.fail("at most " + std::to_string(candidates.size()) + ", the number of exposed occupied voxels" +
                       (within ? " within the region" : ""));
    std::mt19937_64 engine(seed);
    for (std::size_t i = 0; i < std::size_t(count); ++i) {  // partial Fisher–Yates: distinct voxels
      const std::size_t pick = i + std::size_t(uniform_below(engine, candidates.size() - i));
      std::swap(candidates[i], candidates[pick]);
      world.set(candidates[i], Cell::landmark(std::uint16_t(first_id + std::int64_t(i))));
    }
  }

  World build(const YamlValue& value) const {
    const YamlMap root =
        value.mapping({"resolution", "bounds", "default", "objects", "unknown_regions", "landmarks"});
    World world = make_world(root);
    if (const auto objects = root.optional("objects"))
      for (const YamlValue& object : objects->list("a list of objects")) apply_object(world, object);
    if (const auto regions = root.optional("unknown_regions")) apply_unknown_regions(world, *regions);
    if (const auto landmarks = root.optional("landmarks")) {
      const YamlMap kinds = landmarks->mapping({"points", "random"});
      if (const auto points = kinds.optional("points")) apply_landmark_points(world, *points);
      if (const auto random = kinds.optional("random")) apply_random_landmarks(world, *random);
    }
    return world;
  }

  std::string path_;
  std::filesystem::path directory_;
};

}  // namespace

World load_scene(const std::string& path) { return SceneReader(path).read(); }

World load_scene_text(const std::string& text, const std::string& name) { return SceneReader(name).read(text); }

}  // namespace vantage
