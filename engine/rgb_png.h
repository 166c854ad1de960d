// An 8-bit RGB image encoded as PNG in memory (libpng), for planners' pictures (heat maps, maps), to be written
// with write_files_atomically. Rows run top to bottom.
#pragma once

#include "engine/image_io.h"

#include <string>
#include <vector>

namespace vantage {

// Throws std::invalid_argument when pixels.size() != width × height.
std::string encode_rgb_png(int width, int height, const std::vector<Rgb>& pixels);

}  // namespace vantage
