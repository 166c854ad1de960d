// OctoMap files (.bt binary, .ot full) to and from the labelled world, through liboctomap.
//
// Occupied and free come from the tree; cells inside the bounds that the tree never observed are unknown. The
// world's grid is the tree's grid (voxel faces on multiples of the resolution).
#pragma once

#include "engine/world.h"

#include <optional>
#include <string>

namespace vantage {

// bounds: the region to load; default = the tree's metric bounding box. Throws InputError (naming the file,
// and the byte offset or header line) for a missing, truncated, malformed or hostile file.
World load_octomap(const std::string& path, const std::optional<Eigen::AlignedBox3d>& bounds = std::nullopt);

// Writes occupied (and landmark) voxels as occupied and free voxels as free leaves; unknown voxels stay
// unobserved. The extension picks the format (.bt or .ot).
void save_octomap(const World& world, const std::string& path);

}  // namespace vantage
