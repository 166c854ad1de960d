// PNG dumps of rendered views (libpng).
//
// - label image: false colours per pixel class, landmark ids in distinct hashed colours, and a legend drawn
//   below the view (colour swatch, class name, pixel count; one row per landmark id seen) in an embedded 5×7
//   bitmap font, so no font file is read at run time;
// - depth image: 16-bit grey, camera-frame depth in millimetres, 0 = no hit;
// - raw label image: 8-bit RGB, R = PixelClass code, G = landmark id >> 8, B = landmark id & 255, for tools;
// - any 8-bit RGB picture (planners' heat maps and maps), rows top to bottom;
// - any 8-bit grey picture (the grey render of engine/surface_texture.h), rows top to bottom.
//
// The write_* functions go through write_file_atomically, so a failure leaves no partial file. The encode_*
// functions return the PNG bytes, for callers that write several files together (write_files_atomically).
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// The false colour of a pixel: a fixed grey level per class, a saturated colour per landmark id.
Rgb label_colour(PixelClass pixel_class, std::uint16_t landmark_id = 0);

// The depth a 16-bit millimetre PNG can hold: 1 mm to 65.535 m (0 means no hit).
inline constexpr double kMaxPngDepthMetres = 65.535;

struct DepthPng {
  std::string bytes;
  // Hits whose depth does not fit (beyond 65.535 m, or under 0.5 mm so that it would read as "no hit"); they
  // are written as 0 and the caller must report them.
  std::int64_t unrepresentable_px = 0;
};

// Each throws std::invalid_argument when the image's arrays do not match width × height.
std::string encode_label_png(const LabelImage& image);
DepthPng encode_depth_png(const LabelImage& image);
std::string encode_raw_label_png(const LabelImage& image);
// Throws std::invalid_argument when a side is not positive or pixels.size() != width × height.
std::string encode_rgb_png(int width, int height, const std::vector<Rgb>& pixels);
std::string encode_grey_png(int width, int height, const std::vector<std::uint8_t>& pixels);

// Height of the legend strip that encode_label_png adds below a view of this image (for readers of the file).
int label_legend_height(const LabelImage& image);

// The one-line warning for depths written as 0 (empty when there are none).
std::string unrepresentable_depth_warning(std::int64_t unrepresentable_px, const std::string& path);

// Atomic writes; write_depth_png prints unrepresentable_depth_warning on stderr and returns the count.
void write_label_png(const LabelImage& image, const std::string& path);
std::int64_t write_depth_png(const LabelImage& image, const std::string& path);
void write_raw_label_png(const LabelImage& image, const std::string& path);

}  // namespace vantage
