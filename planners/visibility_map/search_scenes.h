// Rooms of the object search's kind (paper 000) made from a seed, so that the search is measured on scenes it
// was never tuned on: a room of 5-10 m a side with walls 1.5-2 m high, a wall layout (a partition with a doorway,
// free-standing panels, an alcove), furniture (tables, shelves and cabinets against the walls, pillars), clutter
// (2-6 boxes and cans of 10-30 cm on the floor and the furniture, which the search must tell from the target) and
// the target (landmark 1, a 15 cm cube) resting on a support surface: the floor, a table top, a shelf board or a
// cabinet top. Everything lies on the 5 cm voxel grid, so the scene voxelises exactly as written.
//
// The robot enters at the search's default start (start_x, start_y = 0.8, 2.0 m, facing +x), which every room
// keeps clear; the target is placed at a seeded spot on its support, so it is sometimes in view from the start,
// usually not. `vantage search --scene generated:SEED` runs in one and writes it to the output folder as
// scene.yaml; assets/scenes/search_room.yaml stays the paper's own scene.
#pragma once

#include "engine/world.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace vantage::planners::visibility_map {

struct SearchSceneSpec {
  double min_side = 5.0, max_side = 10.0;   // m, the room's x and y sides are drawn from this range
  Eigen::Vector2d start{0.8, 2.0};           // m, kept clear: the search's default start
  double start_clearance = 1.2;              // m, half side of the square around the start nothing stands in
};

struct GeneratedSearchScene {
  std::string yaml;             // the scene file's text (load_scene_text reads it)
  double floor_area = 0;        // m², the room's floor (x side × y side)
  Eigen::Vector3d target{0, 0, 0};  // the target's centre
  std::string support;          // what the target rests on: floor, table, shelf or cabinet
};

GeneratedSearchScene generate_search_scene(std::uint64_t seed, const SearchSceneSpec& spec = {});

// The seed of a scene name "generated:SEED"; nullopt for any other name (a file). Throws InputError (field
// "scene") for "generated:" followed by anything but a decimal seed.
std::optional<std::uint64_t> generated_scene_seed(const std::string& name);

// The ground truth a search runs in: a scene file, or generated:SEED (whose text goes to `generated_yaml` when
// given, else "" stays there). InputError as generated_scene_seed and load_scene.
World load_search_scene(const std::string& name, std::string* generated_yaml = nullptr);

}  // namespace vantage::planners::visibility_map
