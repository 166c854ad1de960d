#include "engine/image_io.h"

#include "engine/output_file.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <csetjmp>
#include <iostream>
#include <map>
#include <stdexcept>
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
// A 5×7 bitmap font for the legend: exactly the characters the legend prints.

struct Glyph {
  char character;
  const char* rows;  // 7 rows of 5 columns, '1' = ink
};

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;

constexpr Glyph kFont[] = {
    {' ', "00000" "00000" "00000" "00000" "00000" "00000" "00000"},
    {'#', "01010" "01010" "11111" "01010" "11111" "01010" "01010"},
    {'0', "01110" "10001" "10011" "10101" "11001" "10001" "01110"},
    {'1', "00100" "01100" "00100" "00100" "00100" "00100" "01110"},
    {'2', "01110" "10001" "00001" "00010" "00100" "01000" "11111"},
    {'3', "11111" "00010" "00100" "00010" "00001" "10001" "01110"},
    {'4', "00010" "00110" "01010" "10010" "11111" "00010" "00010"},
    {'5', "11111" "10000" "11110" "00001" "00001" "10001" "01110"},
    {'6', "00110" "01000" "10000" "11110" "10001" "10001" "01110"},
    {'7', "11111" "00001" "00010" "00100" "01000" "01000" "01000"},
    {'8', "01110" "10001" "10001" "01110" "10001" "10001" "01110"},
    {'9', "01110" "10001" "10001" "01111" "00001" "00010" "01100"},
    {'A', "01110" "10001" "10001" "11111" "10001" "10001" "10001"},
    {'B', "11110" "10001" "10001" "11110" "10001" "10001" "11110"},
    {'C', "01110" "10001" "10000" "10000" "10000" "10001" "01110"},
    {'D', "11110" "10001" "10001" "10001" "10001" "10001" "11110"},
    {'E', "11111" "10000" "10000" "11110" "10000" "10000" "11111"},
    {'F', "11111" "10000" "10000" "11110" "10000" "10000" "10000"},
    {'G', "01110" "10001" "10000" "10111" "10001" "10001" "01111"},
    {'I', "01110" "00100" "00100" "00100" "00100" "00100" "01110"},
    {'K', "10001" "10010" "10100" "11000" "10100" "10010" "10001"},
    {'L', "10000" "10000" "10000" "10000" "10000" "10000" "11111"},
    {'M', "10001" "11011" "10101" "10101" "10001" "10001" "10001"},
    {'N', "10001" "10001" "11001" "10101" "10011" "10001" "10001"},
    {'O', "01110" "10001" "10001" "10001" "10001" "10001" "01110"},
    {'P', "11110" "10001" "10001" "11110" "10000" "10000" "10000"},
    {'R', "11110" "10001" "10001" "11110" "10100" "10010" "10001"},
    {'T', "11111" "00100" "00100" "00100" "00100" "00100" "00100"},
    {'U', "10001" "10001" "10001" "10001" "10001" "10001" "01110"},
    {'W', "10001" "10001" "10001" "10101" "10101" "10101" "01010"},
    {'X', "10001" "10001" "01010" "00100" "01010" "10001" "10001"},
};

const Glyph& glyph_for(char character) {
  for (const auto& glyph : kFont)
    if (glyph.character == character) return glyph;
  // The legend's text is composed here from fixed words and digits; a missing glyph is a bug in this file.
  throw std::logic_error(std::string("legend font has no glyph for '") + character + "'");
}

class RgbCanvas {
 public:
  RgbCanvas(int width, int height, Rgb fill)
      : width_(width), height_(height), pixels_(std::size_t(width) * std::size_t(height) * 3) {
    fill_rect(0, 0, width, height, fill);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  std::vector<std::uint8_t>& pixels() { return pixels_; }

  void set(int x, int y, Rgb colour) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    auto* pixel = &pixels_[(std::size_t(y) * std::size_t(width_) + std::size_t(x)) * 3];
    pixel[0] = colour.r;
    pixel[1] = colour.g;
    pixel[2] = colour.b;
  }
  void fill_rect(int x0, int y0, int w, int h, Rgb colour) {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) set(x, y, colour);
  }
  void draw_text(int x0, int y0, const std::string& text, int scale, Rgb colour) {
    for (std::size_t k = 0; k < text.size(); ++k) {
      const Glyph& glyph = glyph_for(text[k]);
      const int left = x0 + int(k) * kGlyphAdvance * scale;
      for (int row = 0; row < kGlyphHeight; ++row)
        for (int column = 0; column < kGlyphWidth; ++column)
          if (glyph.rows[row * kGlyphWidth + column] == '1')
            fill_rect(left + column * scale, y0 + row * scale, scale, scale, colour);
    }
  }

 private:
  int width_, height_;
  std::vector<std::uint8_t> pixels_;
};

// ---------------------------------------------------------------------------------------------------------
// Legend layout.

struct LegendEntry {
  Rgb colour;
  std::string text;
};

constexpr Rgb kLegendPaper{255, 255, 255};
constexpr Rgb kLegendInk{0, 0, 0};

int legend_scale(int image_width) { return std::max(1, image_width / 320); }

std::vector<LegendEntry> legend_entries(const LabelImage& image) {
  std::array<std::uint64_t, 5> class_px{};
  std::map<std::uint16_t, std::uint64_t> landmark_px;
  for (std::size_t k = 0; k < image.classes.size(); ++k) {
    ++class_px[std::size_t(image.classes[k])];
    if (image.classes[k] == PixelClass::landmark) ++landmark_px[image.landmark_ids[k]];
  }
  const auto row = [](const std::string& name, std::uint64_t px) {
    std::string text = name;
    text.resize(std::max<std::size_t>(text.size() + 1, 14), ' ');
    return text + std::to_string(px) + " PX";
  };
  std::vector<LegendEntry> entries = {
      {label_colour(PixelClass::unknown), row("UNKNOWN", class_px[std::size_t(PixelClass::unknown)])},
      {label_colour(PixelClass::occupied), row("OCCUPIED", class_px[std::size_t(PixelClass::occupied)])},
      {label_colour(PixelClass::background), row("BACKGROUND", class_px[std::size_t(PixelClass::background)])},
      {label_colour(PixelClass::out_of_range), row("OUT OF RANGE", class_px[std::size_t(PixelClass::out_of_range)])},
  };
  // Every id seen gets its own row: a legend that hid some ids would misreport the view.
  for (const auto& [id, px] : landmark_px)
    entries.push_back({label_colour(PixelClass::landmark, id), row("LANDMARK #" + std::to_string(id), px)});
  return entries;
}

struct LegendGeometry {
  int scale, margin, row_height, swatch, text_left;
};

LegendGeometry legend_geometry(int image_width) {
  const int scale = legend_scale(image_width);
  return {scale, 4 * scale, (kGlyphHeight + 4) * scale, (kGlyphHeight + 2) * scale, 4 * scale + (kGlyphHeight + 6) * scale};
}

Rgb hsv_to_rgb(double hue, double saturation, double value) {
  const double h = hue * 6.0;
  const int sector = int(h) % 6;
  const double f = h - std::floor(h);
  const double p = value * (1 - saturation), q = value * (1 - saturation * f), t = value * (1 - saturation * (1 - f));
  double r = value, g = t, b = p;
  switch (sector) {
    case 1: r = q, g = value, b = p; break;
    case 2: r = p, g = value, b = t; break;
    case 3: r = p, g = q, b = value; break;
    case 4: r = t, g = p, b = value; break;
    case 5: r = value, g = p, b = q; break;
    default: break;
  }
  return {std::uint8_t(std::lround(r * 255)), std::uint8_t(std::lround(g * 255)), std::uint8_t(std::lround(b * 255))};
}

}  // namespace

Rgb label_colour(PixelClass pixel_class, std::uint16_t landmark_id) {
  switch (pixel_class) {
    case PixelClass::background: return {0, 0, 0};
    case PixelClass::out_of_range: return {64, 64, 64};
    case PixelClass::unknown: return {128, 128, 128};
    case PixelClass::occupied: return {208, 208, 208};
    case PixelClass::landmark: {
      // Greys are the other classes, so landmarks are always saturated. The hue comes from a hash of the id
      // (Knuth's multiplicative hash), so that neighbouring ids get far-apart hues; saturation and value vary a
      // little with further hash bits to separate ids whose hues land close.
      const std::uint32_t hash = std::uint32_t(landmark_id + 1u) * 2654435761u;
      const double hue = double(hash >> 16) / 65536.0;
      const double saturation = 0.7 + 0.3 * double((hash >> 8) & 0xff) / 255.0;
      const double value = 0.8 + 0.2 * double(hash & 0xff) / 255.0;
      return hsv_to_rgb(hue, saturation, value);
    }
  }
  return {255, 0, 255};
}

int label_legend_height(const LabelImage& image) {
  const LegendGeometry geometry = legend_geometry(image.width);
  return 2 * geometry.margin + int(legend_entries(image).size()) * geometry.row_height;
}

std::string encode_label_png(const LabelImage& image) {
  check_image(image);
  const LegendGeometry geometry = legend_geometry(image.width);
  const auto entries = legend_entries(image);
  std::size_t longest_text = 0;
  for (const auto& entry : entries) longest_text = std::max(longest_text, entry.text.size());
  const int legend_width = geometry.text_left + int(longest_text) * kGlyphAdvance * geometry.scale + geometry.margin;
  const int width = std::max(image.width, legend_width);
  RgbCanvas canvas(width, image.height + label_legend_height(image), kLegendPaper);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::size_t k = std::size_t(y) * std::size_t(image.width) + std::size_t(x);
      canvas.set(x, y, label_colour(image.classes[k], image.landmark_ids[k]));
    }
  int top = image.height + geometry.margin;
  for (const auto& entry : entries) {
    canvas.fill_rect(geometry.margin, top, geometry.swatch, geometry.swatch, kLegendInk);
    canvas.fill_rect(geometry.margin + geometry.scale, top + geometry.scale, geometry.swatch - 2 * geometry.scale,
                     geometry.swatch - 2 * geometry.scale, entry.colour);
    canvas.draw_text(geometry.text_left, top + geometry.scale, entry.text, geometry.scale, kLegendInk);
    top += geometry.row_height;
  }
  return encode_png(canvas.width(), canvas.height(), 8, PNG_COLOR_TYPE_RGB, canvas.pixels());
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

void write_label_png(const LabelImage& image, const std::string& path) {
  write_file_atomically(path, encode_label_png(image));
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
