#include "engine/surface_texture.h"

#include "engine/splitmix.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

// The noise must give the same grey level on every machine: only +, −, ×, ÷, sqrt, abs and floor on doubles (all
// correctly rounded), each rounded on its own (CMakeLists.txt builds this file with -ffp-contract=off, so no fused
// multiply–add changes a rounding), written out in scalar code so that no vectorised library reorders a sum.

namespace vantage {
namespace {

// --- the noise ---

// A fixed rotation (0.6 rad about (0.31, 0.74, 0.6)) turns the noise lattice off the voxel axes, so that the
// lattice's own grain never lines up with the faces.
constexpr double kLatticeRotation[3][3] = {
    {0.84205898584439975, -0.29824015997426312, 0.44943238794865131},
    {0.37808076959809456, 0.92062924575102556, -0.097451134051946914},
    {-0.3846967585239231, 0.25198134622710455, 0.88798299822393145},
};

struct Octave {
  double cell;        // lattice spacing, m
  double amplitude;   // relative weight
  std::uint64_t key;  // mixed into the lattice hash, so that the octaves are independent
  double shift[3];    // lattice offset, in cells, so that no octave has a lattice point at the world origin
};

// 16 cm gives a surface its large-scale grain, 4 cm the texture a far view (5 m: 4 px per cell at f = 525) matches
// on, 1.5 cm the texture a near view (0.4 m: 20 px per cell) matches on. Finer cells would alias at 5 m.
constexpr Octave kOctaves[] = {
    {0.16, 1.0, 0x243F6A8885A308D3ull, {0.31, 0.77, 0.13}},
    {0.04, 0.8, 0x13198A2E03707344ull, {0.59, 0.21, 0.83}},
    {0.015, 0.65, 0xA4093822299F31D0ull, {0.47, 0.91, 0.37}},
};

// Grey levels per unit of the summed noise (standard deviation about 0.37), then compressed smoothly into
// ±kNoiseLimit: a standard deviation of about 38 levels, and no clipping at 0 or 255, whose flat patches would
// leave a matcher nothing to match. (Measured once, not tested here: OpenCV's StereoSGBM with 5 px blocks matches
// 93 to 99.8 % of the textured pixels of search_room views to within 1 px at 320 × 240 and 640 × 480 from 0.4 to
// 5 m; 150 or 220 levels per unit give the same, so the contrast is not what limits it.)
constexpr double kNoiseGain = 200.0;
constexpr double kNoiseLimit = 100.0;
constexpr double kNoiseMean = 128.0;

constexpr std::uint64_t mix(std::uint64_t h) { return splitmix64_finalise(h); }

// Perlin's improved noise ("Improving Noise", SIGGRAPH 2002): one of 12 cube-edge gradients per lattice point.
double gradient_dot(std::uint64_t hash, double x, double y, double z) {
  switch (hash & 15) {
    case 0: case 12: return x + y;
    case 1: case 13: return -x + y;
    case 2: return x - y;
    case 3: return -x - y;
    case 4: return x + z;
    case 5: return -x + z;
    case 6: return x - z;
    case 7: return -x - z;
    case 8: return y + z;
    case 9: case 14: return -y + z;
    case 10: return y - z;
    default: return -y - z;  // 11, 15
  }
}

double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
double lerp(double a, double b, double t) { return a + t * (b - a); }

// Gradient noise in about [−1, 1], zero mean, smooth (C²) across cells.
double gradient_noise(double x, double y, double z, std::uint64_t key) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = std::int64_t(fx), iy = std::int64_t(fy), iz = std::int64_t(fz);
  const double dx = x - fx, dy = y - fy, dz = z - fz;
  // The hash of lattice point (x, y, z) is mix(mix(mix(key ^ x) ^ y) ^ z); of the cell's 8 corners, those that
  // share x (and y) share its first stages: 14 mixes instead of 24.
  std::uint64_t along_x[2], along_xy[4];
  for (int cx = 0; cx < 2; ++cx) along_x[cx] = mix(key ^ std::uint64_t(ix + cx));
  for (int c = 0; c < 4; ++c) along_xy[c] = mix(along_x[c & 1] ^ std::uint64_t(iy + (c >> 1)));
  double corner[8];
  for (int c = 0; c < 8; ++c) {
    const int cx = c & 1, cy = (c >> 1) & 1, cz = (c >> 2) & 1;
    corner[c] = gradient_dot(mix(along_xy[c & 3] ^ std::uint64_t(iz + cz)), dx - cx, dy - cy, dz - cz);
  }
  const double u = fade(dx), v = fade(dy), w = fade(dz);
  const double x00 = lerp(corner[0], corner[1], u), x10 = lerp(corner[2], corner[3], u);
  const double x01 = lerp(corner[4], corner[5], u), x11 = lerp(corner[6], corner[7], u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

// How much of an octave a pixel whose footprint on the surface is `footprint` m across can show: all of it from two
// pixels per lattice cell, none at one or less (a camera's pixel integrates over its footprint, so finer noise
// averages out instead of aliasing into grain that moves as the view moves), smoothly in between.
double octave_weight(double cell, double footprint) {
  const double t = std::clamp(cell / footprint - 1.0, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double octave_sum(const Eigen::Vector3d& point, double footprint) {
  double rotated[3];
  for (int row = 0; row < 3; ++row) {
    const double* r = kLatticeRotation[row];
    rotated[row] = r[0] * point.x() + r[1] * point.y() + r[2] * point.z();
  }
  double sum = 0.0;
  for (const Octave& octave : kOctaves) {
    const double weight = footprint > 0.0 ? octave_weight(octave.cell, footprint) : 1.0;
    if (weight == 0.0) continue;
    sum += weight * octave.amplitude * gradient_noise(rotated[0] / octave.cell + octave.shift[0],
                                             rotated[1] / octave.cell + octave.shift[1],
                                             rotated[2] / octave.cell + octave.shift[2], octave.key);
  }
  return sum;
}

// Shade per face orientation: 24 · (n · l) for a light from l ≈ (0.30, 0.50, 0.81), above and to one side, so that
// the faces meeting at an edge or a corner differ by 5 to 31 levels.
constexpr int kFaceShade[6] = {7, -7, 12, -12, 19, -19};  // indexed by Face

std::uint8_t to_grey(double level) { return std::uint8_t(std::clamp(std::floor(level + 0.5), 0.0, 255.0)); }

// --- the face a pixel's depth lands on ---

// How far (in voxels) a face may lie from the hit point and still be the one it lands on: far more than any
// backend's depth error (1e-5 m) at centimetre voxels, far less than a voxel.
constexpr double kFaceTolerance = 0.02;

struct FaceHit {
  Eigen::Vector3d point;  // on the face plane
  double depth;           // along the ray to that point (the ray's own parameter, not the backend's depth)
  Eigen::Vector3i voxel;  // the non-free voxel whose face it is
  Face face;
};

// eye + t · ray, scalar (see the top of the file).
Eigen::Vector3d along_ray(const Eigen::Vector3d& eye, const Eigen::Vector3d& ray, double t) {
  return {eye.x() + t * ray.x(), eye.y() + t * ray.y(), eye.z() + t * ray.z()};
}

// The world ray of pixel (i, j), t along it being the depth; scalar, in a fixed order (see the top of the file).
Eigen::Vector3d pixel_ray(const Camera& camera, const Pose& pose, int i, int j) {
  const Eigen::Vector3d d = camera.ray_direction(i, j);
  const Eigen::Matrix3d& r = pose.linear();
  Eigen::Vector3d ray;
  for (int row = 0; row < 3; ++row) ray[row] = r(row, 0) * d.x() + r(row, 1) * d.y() + r(row, 2) * d.z();
  return ray;
}

// The surface face (between a non-free voxel and a free one, or the world's edge) that the ray's hit at `depth`
// lies on: of the faces of the non-free voxels around the hit point, the one nearest it, within kFaceTolerance;
// faces turned towards the camera win over faces turned away from it, which a camera sees only from inside a solid
// (a near plane inside a wall). The point is then recomputed on that face's plane, so that it depends on the
// backend's depth only through the choice of face, and backends that agree on the face agree on the point.
std::optional<FaceHit> face_hit(const World& world, const Eigen::Vector3d& eye, const Eigen::Vector3d& ray,
                                double depth) {
  const Eigen::Vector3d hit = along_ray(eye, ray, depth);
  const double resolution = world.resolution(), tolerance = kFaceTolerance * resolution;
  Eigen::Vector3i first, last;  // the voxels whose box lies within the tolerance of the hit point
  for (int axis = 0; axis < 3; ++axis) {
    const double local = (hit[axis] - world.origin()[axis]) / resolution;
    if (!std::isfinite(local)) return std::nullopt;
    first[axis] = int(std::clamp(std::floor(local - kFaceTolerance), 0.0, double(world.dims()[axis] - 1)));
    last[axis] = int(std::clamp(std::floor(local + kFaceTolerance), 0.0, double(world.dims()[axis] - 1)));
  }
  struct Best {
    double distance_squared = INFINITY;
    Eigen::Vector3i voxel;
    int axis = -1;
    bool positive = false;
  } best[2];  // [0]: faces towards the camera, [1]: faces away from it
  for (int z = first.z(); z <= last.z(); ++z)
    for (int y = first.y(); y <= last.y(); ++y)
      for (int x = first.x(); x <= last.x(); ++x) {
        const Eigen::Vector3i voxel(x, y, z);
        if (world.at(voxel).is_free()) continue;
        const Eigen::Vector3d low = world.origin() + voxel.cast<double>() * resolution;
        // Squared distance from the hit point to the voxel's box along each axis.
        double outside[3];
        for (int axis = 0; axis < 3; ++axis) {
          const double below = low[axis] - hit[axis], above = hit[axis] - (low[axis] + resolution);
          const double gap = std::max({below, above, 0.0});
          outside[axis] = gap * gap;
        }
        for (int axis = 0; axis < 3; ++axis) {
          if (ray[axis] == 0.0) continue;  // the ray runs along the face's plane
          for (const bool positive : {false, true}) {
            Eigen::Vector3i neighbour = voxel;
            neighbour[axis] += positive ? 1 : -1;
            if (world.contains(neighbour) && !world.at(neighbour).is_free()) continue;  // inside a solid: no face
            const double plane = low[axis] + (positive ? resolution : 0.0);
            const double across = hit[axis] - plane;
            double distance_squared = across * across;
            for (int other = 0; other < 3; ++other)
              if (other != axis) distance_squared += outside[other];
            Best& slot = best[(ray[axis] > 0) == positive ? 1 : 0];
            if (distance_squared < slot.distance_squared) slot = {distance_squared, voxel, axis, positive};
          }
        }
      }
  for (const Best& candidate : best) {
    if (!(candidate.distance_squared <= tolerance * tolerance)) continue;
    const int axis = candidate.axis;
    const int plane_index = candidate.voxel[axis] + (candidate.positive ? 1 : 0);
    const double plane = world.origin()[axis] + double(plane_index) * resolution;
    FaceHit result;
    result.depth = (plane - eye[axis]) / ray[axis];
    result.point = along_ray(eye, ray, result.depth);
    result.point[axis] = plane;
    result.voxel = candidate.voxel;
    result.face = Face(2 * axis + (candidate.positive ? 0 : 1));
    return result;
  }
  return std::nullopt;
}

// The face a ray meets when no voxel face can be found (a depth that disagrees with the world): the one facing the
// camera across the ray's dominant axis.
Face facing_face(const Eigen::Vector3d& ray) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(ray[a]) > std::abs(ray[axis])) axis = a;
  return Face(2 * axis + (ray[axis] > 0 ? 1 : 0));
}

// The longer side of a pixel's footprint on a face: the pixel's ray `ray` (z = 1 in the camera, `step_x` and
// `step_y` the change of the world ray from one pixel to the next along the image's x and y) meets the face's plane
// at depth `depth`; moving the ray by a pixel moves that point by depth · (δr − r (n·δr)/(n·r)).
double pixel_footprint(const Eigen::Vector3d& ray, const Eigen::Vector3d& step_x, const Eigen::Vector3d& step_y,
                       double depth, Face face) {
  const int axis = int(face) / 2;
  if (ray[axis] == 0.0) return INFINITY;  // along the plane: the pixel spans the whole face
  const auto across = [&](const Eigen::Vector3d& step) {
    const double slide = step[axis] / ray[axis];
    double squared = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = depth * (step[a] - ray[a] * slide);
      squared += d * d;
    }
    return std::sqrt(squared);
  };
  return std::max(across(step_x), across(step_y));
}

std::uint8_t shade_hit(const World& world, const Eigen::Vector3d& eye, const Eigen::Vector3d& ray,
                       const Eigen::Vector3d& step_x, const Eigen::Vector3d& step_y, float depth) {
  if (!std::isfinite(depth)) return kBackgroundGrey;
  const std::optional<FaceHit> hit = face_hit(world, eye, ray, double(depth));
  // A depth that lands on no face (a backend's error at a silhouette, or a world changed since the render) still
  // shows a surface: the texture at the point itself.
  if (!hit) {
    const Face face = facing_face(ray);
    return noise_grey(along_ray(eye, ray, double(depth)), face, pixel_footprint(ray, step_x, step_y, depth, face));
  }
  const Cell cell = world.at(hit->voxel);
  if (!cell.is_solid()) return kUnknownGrey;
  if (world.texture(hit->voxel) == Texture::plain) return plain_grey(hit->face);
  // The footprint from the face's own depth, so that backends that agree on the face agree on the grey.
  return noise_grey(hit->point, hit->face, pixel_footprint(ray, step_x, step_y, hit->depth, hit->face));
}

}  // namespace

// Plain faces have nothing but their shade to tell them apart, so it is doubled: 10 to 62 levels between faces that
// meet, all of them between 106 and 182.
std::uint8_t plain_grey(Face face) { return to_grey(144.0 + 2.0 * kFaceShade[int(face)]); }

std::uint8_t noise_grey(const Eigen::Vector3d& point, Face face, double footprint) {
  const double level = kNoiseGain * octave_sum(point, footprint);
  return to_grey(kNoiseMean + kFaceShade[int(face)] + level / (1.0 + std::abs(level) / kNoiseLimit));
}

GreyImage shade_texture(const World& world, const Camera& camera, const Pose& pose, const LabelImage& image) {
  const std::size_t pixels = std::size_t(std::max(camera.width, 0)) * std::size_t(std::max(camera.height, 0));
  if (image.width != camera.width || image.height != camera.height || image.classes.size() != pixels ||
      image.depths.size() != pixels)
    throw std::invalid_argument("shade_texture: a " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " render (" + std::to_string(image.classes.size()) +
                                " classes, " + std::to_string(image.depths.size()) + " depths) for a " +
                                std::to_string(camera.width) + " x " + std::to_string(camera.height) + " camera");
  GreyImage grey{camera.width, camera.height, std::vector<std::uint8_t>(pixels, kBackgroundGrey)};
  const Eigen::Vector3d eye = pose.translation();
  const Eigen::Vector3d step_x = pose.linear().col(0) / camera.fx, step_y = pose.linear().col(1) / camera.fy;
  // Rows in parallel (a VGA image is about 0.15 s on one core); each pixel is computed on its own, so the image
  // does not depend on the split.
  tbb::parallel_for(0, camera.height, [&](int j) {
    for (int i = 0; i < camera.width; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(camera.width) + std::size_t(i);
      switch (image.classes[k]) {
        case PixelClass::background: grey.pixels[k] = kBackgroundGrey; break;
        case PixelClass::unknown: grey.pixels[k] = kUnknownGrey; break;
        case PixelClass::occupied:
        case PixelClass::landmark:
        case PixelClass::out_of_range:
          grey.pixels[k] = shade_hit(world, eye, pixel_ray(camera, pose, i, j), step_x, step_y, image.depths[k]);
          break;
      }
    }
  });
  return grey;
}

GreyImage render_grey(Evaluator& evaluator, const World& world, const Camera& camera, const Pose& pose) {
  return shade_texture(world, camera, pose, evaluator.render(camera, pose));
}

}  // namespace vantage
