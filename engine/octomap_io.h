// OctoMap files (.bt binary, .ot full) to and from the labelled world, through liboctomap.
//
// Occupied and free come from the tree; cells inside the bounds that the tree never observed are unknown. The
// world's grid is the tree's grid (voxel faces on multiples of the resolution).
//
// An OcTree keeps occupancy only, so landmark voxels travel beside it: MAP.landmarks.csv (e.g. map.bt.landmarks.csv)
// holds a header `x,y,z,id` and one row per landmark voxel, its centre in metres and its id (1 to 65535), after
// optional `#` comment lines. load_octomap reads it whenever it is there (each voxel it names must be occupied in
// the tree); save_octomap writes it for a world with landmarks and removes a stale one otherwise.
#pragma once

#include "engine/world.h"

#include <optional>
#include <string>

namespace vantage {

// bounds: the region to load; default = the tree's metric bounding box. Throws InputError (naming the file,
// and the byte offset or header line) for a missing, truncated, malformed or hostile file.
World load_octomap(const std::string& path, const std::optional<Eigen::AlignedBox3d>& bounds = std::nullopt);

// Where the landmark voxels of the map at `map_path` are kept: map_path + ".landmarks.csv".
std::string landmark_file_of(const std::string& map_path);

// Writes occupied (and landmark) voxels as occupied and free voxels as free leaves; unknown voxels stay
// unobserved. The extension picks the format (.bt or .ot).
void save_octomap(const World& world, const std::string& path);

}  // namespace vantage
