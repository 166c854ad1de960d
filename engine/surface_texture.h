// Grey-level images of a rendered view, for stereo matching on simulated cameras (e.g. OpenCV's StereoSGBM on a
// left and a right render of the ground truth).
//
// Every solid surface carries a texture fixed to world coordinates, so that two cameras see the same pattern at
// the same world point and a matcher finds the true disparity:
// - noise (the default): band-limited 3-D gradient noise of the world point, three octaves (16 cm, 4 cm and 1.5 cm
//   cells) so that there is texture at every pixel scale from 0.4 m to 5 m for VGA-class cameras; hashed from the
//   integer lattice point, no random generator, and computed with IEEE double operations in a fixed order, so it
//   is identical on every machine. A pixel shows it averaged over the pixel's footprint on the face: octaves whose
//   cells span fewer than two footprints fade out (none below one), as a camera's pixel integrates, so that far
//   and grazing surfaces do not alias into grain that changes as the view moves. A mild shade per face orientation
//   (a fixed light from above) makes faces read apart where they meet.
// - plain: one grey per face orientation, no texture, so a matcher finds nothing inside a face (only its edges).
// Pixels that show no solid surface are constants: background kBackgroundGrey, unknown voxels kUnknownGrey
// (nothing is known of their surface). out_of_range pixels are shaded as the surface they hit: the recognition
// range limits the detector, not the camera.
//
// The shading reads only the render's depth and classes, so it works on every backend that renders: the hit
// point is recomputed from the pixel's ray and depth, snapped onto the voxel face the depth lands on, and shaded
// from the world. Backends whose depths agree to well within a voxel therefore give the same grey image.
#pragma once

#include "engine/camera.h"
#include "engine/evaluator.h"
#include "engine/world.h"

#include <cstdint>
#include <vector>

namespace vantage {

// Row-major, width × height grey levels.
struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

// A voxel face by its outward normal.
enum class Face : std::uint8_t { pos_x = 0, neg_x = 1, pos_y = 2, neg_y = 3, pos_z = 4, neg_z = 5 };

inline constexpr std::uint8_t kBackgroundGrey = 0;
inline constexpr std::uint8_t kUnknownGrey = 96;

// The grey level of a plain face.
std::uint8_t plain_grey(Face face);
// The grey level of the noise texture at world point `point` on a face, seen by a pixel whose footprint on the face
// is `footprint` m across (its longer side): octaves whose cells span fewer than two footprints fade out, none is
// left below one, as a camera's pixel averages them; 0 gives every octave (a point, not a pixel).
std::uint8_t noise_grey(const Eigen::Vector3d& point, Face face, double footprint = 0.0);

// The grey image of a view from its render. `image` must be `camera`'s size (std::invalid_argument otherwise) and
// rendered from `world` at `pose`: for each pixel that hit, the world point pose · (ray_direction(i, j) · depth)
// decides the voxel and face it lies on.
GreyImage shade_texture(const World& world, const Camera& camera, const Pose& pose, const LabelImage& image);

// render + shade_texture. `world` must be the world `evaluator` renders. Works on every backend that renders, as
// the shading uses only the render's own depth. Throws InputError for a pose that cannot see, as render does.
GreyImage render_grey(Evaluator& evaluator, const World& world, const Camera& camera, const Pose& pose);

}  // namespace vantage
