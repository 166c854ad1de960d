// PNG dumps of rendered views.
//
// - label image (OpenCV): each class in a colour of Okabe and Ito's colour-blind-safe palette (unknown orange,
//   occupied grey, out of range sky blue, background black, landmark ids in turn bluish green, vermillion,
//   reddish purple, blue, yellow), lit by the surface normal when the camera and pose are given (a key light from
//   above and a headlight, so that floor, walls and objects read apart) and dimmed with depth; the view scaled up
//   by a whole factor with nearest-neighbour sampling to about 480 px wide, and below it a legend of every class and
//   id in the view with its pixel count and share;
// - depth image: 16-bit grey, camera-frame depth in millimetres, 0 = no hit, for tools; and a preview of it,
//   colour-mapped (viridis, near to far) with a colour bar in metres;
// - raw label image: 8-bit RGB, R = PixelClass code, G = landmark id >> 8, B = landmark id & 255, for tools;
// - any 8-bit RGB picture (planners' heat maps and maps), rows top to bottom;
// - any 8-bit grey picture (the grey render of engine/surface_texture.h), rows top to bottom.
//
// The write_* functions go through write_file_atomically, so a failure leaves no partial file. The encode_*
// functions return the PNG bytes, for callers that write several files together (write_files_atomically).
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// The base colour of a pixel's class (and landmark id), before shading: lit pixels are this times a factor in
// [0.3, 1].
Rgb label_colour(PixelClass pixel_class, std::uint16_t landmark_id = 0);

// What a label render is shaded with: the camera and pose it was rendered from.
struct LabelShading {
  Camera camera;
  Pose pose;
};

// The depth a 16-bit millimetre PNG can hold: 1 mm to 65.535 m (0 means no hit).
inline constexpr double kMaxPngDepthMetres = 65.535;

struct DepthPng {
  std::string bytes;
  // Hits whose depth does not fit (beyond 65.535 m, or under 0.5 mm so that it would read as "no hit"); they
  // are written as 0 and the caller must report them.
  std::int64_t unrepresentable_px = 0;
};

// Each throws std::invalid_argument when the image's arrays do not match width × height.
std::string encode_label_png(const LabelImage& image, const std::optional<LabelShading>& shading = std::nullopt);
DepthPng encode_depth_png(const LabelImage& image);
std::string encode_depth_preview_png(const LabelImage& image);
std::string encode_raw_label_png(const LabelImage& image);
// Throws std::invalid_argument when a side is not positive or pixels.size() != width × height.
std::string encode_rgb_png(int width, int height, const std::vector<Rgb>& pixels);
std::string encode_grey_png(int width, int height, const std::vector<std::uint8_t>& pixels);

// The whole factor by which encode_label_png scales the view up, and the height of the legend strip it adds
// below the scaled view (for readers of the file).
int label_view_scale(const LabelImage& image);
int label_legend_height(const LabelImage& image, const std::optional<LabelShading>& shading = std::nullopt);

// The one-line warning for depths written as 0 (empty when there are none).
std::string unrepresentable_depth_warning(std::int64_t unrepresentable_px, const std::string& path);

// Atomic writes; write_depth_png prints unrepresentable_depth_warning on stderr and returns the count.
void write_label_png(const LabelImage& image, const std::string& path,
                     const std::optional<LabelShading>& shading = std::nullopt);
std::int64_t write_depth_png(const LabelImage& image, const std::string& path);
void write_raw_label_png(const LabelImage& image, const std::string& path);

}  // namespace vantage
