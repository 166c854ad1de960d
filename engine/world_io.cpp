#include "engine/world_io.h"

#include "engine/error.h"
#include "engine/octomap_io.h"
#include "engine/pose_io.h"
#include "engine/scene.h"

#include <algorithm>
#include <cctype>

namespace vantage {



World load_world(const std::string& path, const std::optional<Eigen::AlignedBox3d>& bounds) {
  const std::string extension = lower_case_extension(path);
  if (extension == ".bt" || extension == ".ot") return load_octomap(path, bounds);
  if (extension == ".yaml" || extension == ".yml") {
    if (bounds)
      throw InputError(path, 0, "--bounds", "given for a scene file",
                       "bounds only for OctoMap worlds (.bt, .ot); a scene file sets its own bounds");
    return load_scene(path);
  }
  throw InputError(path, 0, "extension", extension.empty() ? path : extension,
                   "a world file ending in .bt or .ot (OctoMap) or .yaml or .yml (scene)");
}

Eigen::AlignedBox3d parse_bounds(std::string_view text, const std::string& source) {
  static const char* kNames[6] = {"xmin", "ymin", "zmin", "xmax", "ymax", "zmax"};
  double values[6];
  int count = 0;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const auto cell = text.substr(start, comma == std::string_view::npos ? comma : comma - start);
    if (count == 6)
      throw InputError(source, 0, "bounds", std::string(text), "6 numbers xmin,ymin,zmin,xmax,ymax,zmax");
    values[count] = parse_finite_number(cell, source, 0, kNames[count]);
    ++count;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (count != 6) throw InputError(source, 0, "bounds", std::string(text), "6 numbers xmin,ymin,zmin,xmax,ymax,zmax");
  for (int axis = 0; axis < 3; ++axis)
    if (!(values[axis] < values[axis + 3]))
      throw InputError(source, 0, kNames[axis + 3], quote_number(values[axis + 3]),
                       std::string("a value greater than ") + kNames[axis] + " = " + quote_number(values[axis]));
  return Eigen::AlignedBox3d(Eigen::Vector3d(values[0], values[1], values[2]),
                             Eigen::Vector3d(values[3], values[4], values[5]));
}

std::string lower_case_extension(const std::string& path) {
  const auto slash = path.rfind('/');
  const auto dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string extension = path.substr(dot);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return extension;
}

}  // namespace vantage
