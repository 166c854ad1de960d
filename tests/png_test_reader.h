// Reads PNG files back with libpng's own reader, for tests of what Vantage writes.
#pragma once

#include <png.h>

#include <cstdint>
#include <cstdio>
#include <csetjmp>
#include <string>
#include <vector>

namespace vantage::test {

struct DecodedPng {
  bool ok = false;
  int width = 0, height = 0, bit_depth = 0, colour_type = 0, channels = 0;
  std::vector<std::vector<std::uint8_t>> rows;

  // Sample `channel` of pixel (x, y), 16-bit samples assembled from PNG's big-endian bytes.
  unsigned sample(int x, int y, int channel) const {
    const auto& row = rows[std::size_t(y)];
    if (bit_depth == 16) {
      const std::size_t at = (std::size_t(x) * std::size_t(channels) + std::size_t(channel)) * 2;
      return (unsigned(row[at]) << 8) | row[at + 1];
    }
    return row[std::size_t(x) * std::size_t(channels) + std::size_t(channel)];
  }
};

namespace detail {
// Everything with a destructor lives in `result`, created by the caller before setjmp.
inline bool read_png_into(std::FILE* file, DecodedPng& result) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  result.width = int(png_get_image_width(png, info));
  result.height = int(png_get_image_height(png, info));
  result.bit_depth = png_get_bit_depth(png, info);
  result.colour_type = png_get_color_type(png, info);
  result.channels = png_get_channels(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  png_bytepp rows = png_get_rows(png, info);
  result.rows.resize(std::size_t(result.height));
  for (int y = 0; y < result.height; ++y) result.rows[std::size_t(y)].assign(rows[y], rows[y] + row_bytes);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}
}  // namespace detail

inline DecodedPng read_png(const std::string& path) {
  DecodedPng result;
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return result;
  result.ok = detail::read_png_into(file, result);
  std::fclose(file);
  return result;
}

}  // namespace vantage::test
