#include "engine/image_io.h"

#include "engine/figure.h"
#include "engine/output_file.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <csetjmp>
#include <iostream>
#include <limits>
#include <optional>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace vantage {

namespace {

// ---------------------------------------------------------------------------------------------------------
// PNG encoding into memory. libpng reports errors by longjmp; everything with a destructor is created before
// setjmp, so the jump never skips one.

struct PngSink {
  std::string bytes;
  std::string error;
};

void append_to_sink(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->bytes.append(reinterpret_cast<const char*>(data), length);
}
void flush_nothing(png_structp) {}

[[noreturn]] void record_error_and_jump(png_structp png, png_const_charp message) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  sink->error = message;
  png_longjmp(png, 1);
}
void ignore_warning(png_structp, png_const_charp) {}

// rows: one pointer per image row, each width × channels × bit_depth / 8 bytes (16-bit samples big-endian).
bool encode_png_rows(PngSink& sink, int width, int height, int bit_depth, int colour_type,
                     std::vector<png_bytep>& rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, record_error_and_jump, ignore_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, append_to_sink, flush_nothing);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bit_depth, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

std::string encode_png(int width, int height, int bit_depth, int colour_type, std::vector<std::uint8_t>& pixels) {
  const std::size_t row_bytes = pixels.size() / std::size_t(height);
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) rows[std::size_t(y)] = pixels.data() + std::size_t(y) * row_bytes;
  PngSink sink;
  if (!encode_png_rows(sink, width, height, bit_depth, colour_type, rows))
    throw std::runtime_error("libpng failed to encode a " + std::to_string(width) + "x" + std::to_string(height) +
                             " image: " + (sink.error.empty() ? std::string("out of memory") : sink.error));
  return sink.bytes;
}

void check_image(const LabelImage& image) {
  const std::size_t pixels = std::size_t(std::max(image.width, 0)) * std::size_t(std::max(image.height, 0));
  const auto check = [&](std::size_t size, const char* name) {
    if (size != pixels)
      throw std::invalid_argument(std::string("LabelImage.") + name + " has " + std::to_string(size) +
                                  " entries, width x height = " + std::to_string(image.width) + " x " +
                                  std::to_string(image.height) + " = " + std::to_string(pixels));
  };
  if (image.width <= 0 || image.height <= 0)
    throw std::invalid_argument("LabelImage is " + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + ", expected at least 1 x 1");
  check(image.classes.size(), "classes");
  check(image.landmark_ids.size(), "landmark_ids");
  check(image.depths.size(), "depths");
}

// ---------------------------------------------------------------------------------------------------------
// Label renders: each class in a colour of the colour-blind-safe palette, lit by its surface's normal and dimmed
// with depth, the view scaled up by a whole factor (nearest neighbour: a label never blends into another), a
// legend of every class and id below it.

// Base colours as OpenCV's BGR, and each landmark id's in turn from the rest of the palette.
cv::Scalar class_colour(PixelClass pixel_class, std::uint16_t landmark_id) {
  namespace c = figure::colour;
  switch (pixel_class) {
    case PixelClass::background: return c::black;
    case PixelClass::unknown: return c::orange;
    case PixelClass::occupied: return cv::Scalar(205, 205, 205);
    case PixelClass::out_of_range: return c::sky_blue;
    case PixelClass::landmark: {
      const cv::Scalar cycle[] = {c::bluish_green, c::vermillion, c::reddish_purple, c::blue, c::yellow};
      return cycle[std::size_t(landmark_id > 0 ? landmark_id - 1 : 0) % 5];
    }
  }
  return cv::Scalar(255, 0, 255);
}

// Light on each pixel in [0.3, 1]: a key light from above (so that floor, walls facing different ways and the
// tops of objects read apart) plus a headlight, from the normal of the surface through the pixel's world points
// and its neighbours'; then dimmed by up to 35 % from the nearest to the farthest hit. Without a camera and pose,
// depth alone.
// A camera of another size than the image did not render it: its rays would give the wrong normals.
bool shading_applies(const LabelImage& image, const std::optional<LabelShading>& shading) {
  return shading && shading->camera.width == image.width && shading->camera.height == image.height;
}

// The depths of the nearest and the farthest hit of the view; (0, 0) when nothing was hit.
std::pair<float, float> hit_depth_range(const LabelImage& image) {
  float nearest = std::numeric_limits<float>::infinity(), farthest = 0;
  for (std::size_t k = 0; k < image.classes.size(); ++k)
    if (image.classes[k] != PixelClass::background && std::isfinite(image.depths[k]))
      nearest = std::min(nearest, image.depths[k]), farthest = std::max(farthest, image.depths[k]);
  if (!(farthest >= nearest)) return {0.0f, 0.0f};
  return {nearest, farthest};
}

std::vector<double> pixel_light(const LabelImage& image, std::optional<LabelShading> shading) {
  const int w = image.width, h = image.height;
  std::vector<double> light(image.classes.size(), 1.0);
  const auto [nearest, farthest] = hit_depth_range(image);
  const auto hit = [&](int i, int j) {
    const std::size_t k = std::size_t(j) * std::size_t(w) + std::size_t(i);
    return image.classes[k] != PixelClass::background && std::isfinite(image.depths[k]);
  };
  std::vector<Eigen::Vector3d> points;
  if (!shading_applies(image, shading)) shading = std::nullopt;
  if (shading) {
    points.resize(image.classes.size());
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        if (hit(i, j)) {
          const std::size_t k = std::size_t(j) * std::size_t(w) + std::size_t(i);
          points[k] = shading->pose * (shading->camera.ray_direction(i, j) * double(image.depths[k]));
        }
  }
  const Eigen::Vector3d key = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(w) + std::size_t(i);
      if (!hit(i, j)) continue;
      double lit = 0.8;
      if (shading) {
        // A neighbour on the same surface: a hit within 3 % in depth (one across a depth edge would tilt it).
        const auto along = [&](int di, int dj) -> std::optional<Eigen::Vector3d> {
          for (const int sign : {1, -1}) {
            const int ni = i + sign * di, nj = j + sign * dj;
            if (ni < 0 || nj < 0 || ni >= w || nj >= h || !hit(ni, nj)) continue;
            const std::size_t n = std::size_t(nj) * std::size_t(w) + std::size_t(ni);
            if (std::abs(image.depths[n] - image.depths[k]) > 0.03f * image.depths[k]) continue;
            return (points[n] - points[k]) * double(sign);
          }
          return std::nullopt;
        };
        const auto dx = along(1, 0), dy = along(0, 1);
        if (dx && dy) {
          Eigen::Vector3d normal = dx->cross(*dy);
          const Eigen::Vector3d to_eye = shading->pose.translation() - points[k];
          if (normal.squaredNorm() > 0) {
            normal.normalize();
            if (normal.dot(to_eye) < 0) normal = -normal;
            // Two-sided: a wall facing away from the key light is lit by its opposite, so that walls facing
            // x and y differ whichever way they face.
            lit = 0.3 + 0.45 * std::abs(normal.dot(key)) + 0.25 * std::abs(normal.dot(to_eye.normalized()));
          }
        }
      }
      const double fog = farthest > nearest ? 0.35 * (image.depths[k] - nearest) / (farthest - nearest) : 0.0;
      light[k] = std::clamp(lit * (1.0 - fog), 0.3, 1.0);
    }
  return light;
}

cv::Mat label_picture(const LabelImage& image, const std::optional<LabelShading>& shading) {
  check_image(image);
  const std::vector<double> light = pixel_light(image, shading);
  cv::Mat view(image.height, image.width, CV_8UC3);
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i) {
      const std::size_t k = std::size_t(j) * std::size_t(image.width) + std::size_t(i);
      const cv::Scalar base = class_colour(image.classes[k], image.landmark_ids[k]);
      view.at<cv::Vec3b>(j, i) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(base[0] * light[k]),
                                           cv::saturate_cast<std::uint8_t>(base[1] * light[k]),
                                           cv::saturate_cast<std::uint8_t>(base[2] * light[k]));
    }
  const int scale = label_view_scale(image);
  cv::Mat scaled;
  cv::resize(view, scaled, cv::Size(), scale, scale, cv::INTER_NEAREST);

  std::array<std::uint64_t, 5> class_px{};
  std::map<std::uint16_t, std::uint64_t> landmark_px;
  for (std::size_t k = 0; k < image.classes.size(); ++k) {
    ++class_px[std::size_t(image.classes[k])];
    if (image.classes[k] == PixelClass::landmark) ++landmark_px[image.landmark_ids[k]];
  }
  const double total = double(image.classes.size());
  const auto text = [&](const std::string& name, std::uint64_t px) {
    char numbers[64];
    std::snprintf(numbers, sizeof numbers, ": %llu px (%.1f %%)", static_cast<unsigned long long>(px), 100.0 * double(px) / total);
    return name + numbers;
  };
  using Mark = figure::LegendItem::Mark;
  std::vector<figure::LegendItem> items = {
      {Mark::swatch, class_colour(PixelClass::unknown, 0), text("unknown", class_px[std::size_t(PixelClass::unknown)])},
      {Mark::swatch, class_colour(PixelClass::occupied, 0), text("occupied", class_px[std::size_t(PixelClass::occupied)])},
      {Mark::swatch, class_colour(PixelClass::out_of_range, 0),
       text("out of range", class_px[std::size_t(PixelClass::out_of_range)])},
      {Mark::swatch, class_colour(PixelClass::background, 0), text("background", class_px[std::size_t(PixelClass::background)])},
  };
  // Every id seen gets its own entry: a legend that hid some ids would misreport the view.
  for (const auto& [id, px] : landmark_px)
    items.push_back({Mark::swatch, class_colour(PixelClass::landmark, id), text("landmark " + std::to_string(id), px)});
  items.push_back({Mark::none, figure::colour::white,
                   shading_applies(image, shading) ? "shading: surface normal (light from above) and depth"
                                                   : "shading: depth (darker = farther)"});
  cv::Mat legend = figure::legend_strip(items, scaled.cols), out;
  cv::vconcat(scaled, legend, out);
  return out;
}

}  // namespace

Rgb label_colour(PixelClass pixel_class, std::uint16_t landmark_id) {
  const cv::Scalar bgr = class_colour(pixel_class, landmark_id);
  return {std::uint8_t(bgr[2]), std::uint8_t(bgr[1]), std::uint8_t(bgr[0])};
}

int label_view_scale(const LabelImage& image) {
  // Wide enough for the legend's text, by a whole factor of at most 8.
  return std::min(figure::readable_scale(image.width), 8);
}

int label_legend_height(const LabelImage& image, const std::optional<LabelShading>& shading) {
  return label_picture(image, shading).rows - image.height * label_view_scale(image);
}

std::string encode_label_png(const LabelImage& image, const std::optional<LabelShading>& shading) {
  return figure::encode_png(label_picture(image, shading));
}

std::string encode_depth_preview_png(const LabelImage& image) {
  check_image(image);
  const auto [nearest, farthest] = hit_depth_range(image);
  cv::Mat view(image.height, image.width, CV_8UC3);
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i) {
      const float d = image.depths[std::size_t(j) * std::size_t(image.width) + std::size_t(i)];
      view.at<cv::Vec3b>(j, i) = std::isfinite(d) ? figure::viridis(farthest > nearest ? (d - nearest) / (farthest - nearest) : 0.0)
                                                  : cv::Vec3b(0, 0, 0);
    }
  const int scale = label_view_scale(image);
  cv::Mat scaled;
  cv::resize(view, scaled, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const cv::Mat bar = figure::colour_bar(scaled.rows - 34, nearest, farthest, "depth (m)");
  cv::Mat page(std::max(scaled.rows, bar.rows), scaled.cols + bar.cols + 6, CV_8UC3, figure::colour::white);
  scaled.copyTo(page(cv::Rect(0, 0, scaled.cols, scaled.rows)));
  bar.copyTo(page(cv::Rect(scaled.cols + 6, 0, bar.cols, bar.rows)));
  cv::Mat legend = figure::legend_strip({{figure::LegendItem::Mark::swatch, figure::colour::black, "no hit"}}, page.cols), out;
  cv::vconcat(page, legend, out);
  return figure::encode_png(out);
}

DepthPng encode_depth_png(const LabelImage& image) {
  check_image(image);
  DepthPng result;
  std::vector<std::uint8_t> pixels(image.classes.size() * 2, 0);
  for (std::size_t k = 0; k < image.classes.size(); ++k) {
    const double depth = image.depths[k];
    if (image.classes[k] == PixelClass::background || !std::isfinite(depth)) continue;
    const double millimetres = std::round(depth * 1000.0);
    if (!(millimetres >= 1.0 && millimetres <= 65535.0)) {
      ++result.unrepresentable_px;
      continue;
    }
    const auto value = std::uint16_t(millimetres);
    pixels[2 * k] = std::uint8_t(value >> 8);  // PNG stores 16-bit samples big-endian
    pixels[2 * k + 1] = std::uint8_t(value & 0xff);
  }
  result.bytes = encode_png(image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, pixels);
  return result;
}

std::string encode_raw_label_png(const LabelImage& image) {
  check_image(image);
  std::vector<std::uint8_t> pixels(image.classes.size() * 3);
  for (std::size_t k = 0; k < image.classes.size(); ++k) {
    const std::uint16_t id = image.classes[k] == PixelClass::landmark ? image.landmark_ids[k] : 0;
    pixels[3 * k] = std::uint8_t(image.classes[k]);
    pixels[3 * k + 1] = std::uint8_t(id >> 8);
    pixels[3 * k + 2] = std::uint8_t(id & 0xff);
  }
  return encode_png(image.width, image.height, 8, PNG_COLOR_TYPE_RGB, pixels);
}

std::string encode_rgb_png(int width, int height, const std::vector<Rgb>& pixels) {
  static_assert(sizeof(Rgb) == 3, "pixels are handed to libpng as packed RGB");
  if (width <= 0 || height <= 0 || pixels.size() != std::size_t(width) * std::size_t(height))
    throw std::invalid_argument("encode_rgb_png: " + std::to_string(pixels.size()) + " pixels for " +
                                std::to_string(width) + " x " + std::to_string(height));
  std::vector<std::uint8_t> bytes(pixels.size() * sizeof(Rgb));
  std::memcpy(bytes.data(), pixels.data(), bytes.size());
  return encode_png(width, height, 8, PNG_COLOR_TYPE_RGB, bytes);
}

std::string encode_grey_png(int width, int height, const std::vector<std::uint8_t>& pixels) {
  if (width <= 0 || height <= 0 || pixels.size() != std::size_t(width) * std::size_t(height))
    throw std::invalid_argument("encode_grey_png: " + std::to_string(pixels.size()) + " pixels for " +
                                std::to_string(width) + " x " + std::to_string(height));
  std::vector<std::uint8_t> bytes = pixels;  // libpng takes non-const rows
  return encode_png(width, height, 8, PNG_COLOR_TYPE_GRAY, bytes);
}

std::string unrepresentable_depth_warning(std::int64_t unrepresentable_px, const std::string& path) {
  if (unrepresentable_px == 0) return "";
  return "vantage: warning: " + std::to_string(unrepresentable_px) + " pixel(s) of " + path +
         " hit deeper than 65.535 m (or nearer than 0.5 mm), which 16-bit millimetres cannot hold; written as 0";
}

void write_label_png(const LabelImage& image, const std::string& path, const std::optional<LabelShading>& shading) {
  write_file_atomically(path, encode_label_png(image, shading));
}

std::int64_t write_depth_png(const LabelImage& image, const std::string& path) {
  const DepthPng depth = encode_depth_png(image);
  write_file_atomically(path, depth.bytes);
  if (depth.unrepresentable_px > 0) std::cerr << unrepresentable_depth_warning(depth.unrepresentable_px, path) << '\n';
  return depth.unrepresentable_px;
}

void write_raw_label_png(const LabelImage& image, const std::string& path) {
  write_file_atomically(path, encode_raw_label_png(image));
}

}  // namespace vantage
