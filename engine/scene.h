// Scene files (YAML): resolution, bounds, primitives and meshes voxelised as solids, unknown regions, landmarks.
#pragma once

#include "engine/world.h"

#include <string>

namespace vantage {

// Throws InputError naming the file, the YAML line, the field and its value for anything malformed (and for
// meshes with no faces or non-finite vertices, naming the mesh file).
World load_scene(const std::string& path);
// A scene held in memory (a generated one); `name` stands for the file in errors, and mesh paths are relative to
// its folder.
World load_scene_text(const std::string& text, const std::string& name);

}  // namespace vantage
