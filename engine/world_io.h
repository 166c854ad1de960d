// Loading a world by file name: OctoMap trees (.bt, .ot) or scene descriptions (.yaml, .yml).
#pragma once

#include "engine/world.h"

#include <optional>
#include <string>
#include <string_view>

namespace vantage {

// .bt/.ot → load_octomap (bounds: the region to load; default the tree's bounding box); .yaml/.yml → load_scene,
// whose file sets its own bounds, so passing bounds with a scene is an InputError rather than being ignored.
// Any other extension is an InputError.
World load_world(const std::string& path, const std::optional<Eigen::AlignedBox3d>& bounds = std::nullopt);

// "xmin,ymin,zmin,xmax,ymax,zmax" in metres; each value finite and min < max on every axis. `source` names the
// text in errors (e.g. "--bounds").
Eigen::AlignedBox3d parse_bounds(std::string_view text, const std::string& source = "--bounds");

// The lower-case extension of a path including the dot ("" when the file name has none).
std::string lower_case_extension(const std::string& path);

}  // namespace vantage
