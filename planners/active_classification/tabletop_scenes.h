// Tabletop scenes of paper 004 (section VIII-A): one object stands at the middle of a table (the object of interest
// at one of six yaws, or, for the hypothesis "absent", a distractor), other objects around it occlude parts of it
// from some viewpoints. The sensor moves on the view sphere centred on the middle object.
//
// Objects (classes), all 7-12 cm, standing on the table top:
//   mug      assets/meshes/mug.obj, handle towards +x at yaw 0: the handle tells the yaw, from behind it hides;
//   box      6 × 8 × 11 cm; can  a cylinder of radius 3.3 cm, 12 cm high (a mug without its handle);
//   wedge    assets/meshes/wedge.ply at scale 0.25 (10 × 5 × 7.5 cm); pyramid  pyramid.stl at 0.25 (10 × 10 × 7.5 cm).
// The middle object is landmark 1 (its points are segmented by that id, as the paper segments the object of
// interest); the clutter are landmarks 2, 3, …; the table is occupied. 5 mm voxels.
#pragma once

#include "engine/world.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace vantage::planners::active_classification {

enum class TabletopShape { mug, box, can, wedge, pyramid };
std::string to_string(TabletopShape shape);
// Throws std::invalid_argument for a name that is none of the shapes.
TabletopShape shape_from_string(const std::string& name);
const std::vector<TabletopShape>& all_shapes();

// The classes of a problem: the object of interest (whose yaws are the hypotheses) and the distractors (the
// "absent" hypothesis' middle object and the clutter).
struct ObjectSet {
  TabletopShape interest = TabletopShape::mug;
  std::vector<TabletopShape> distractors = {TabletopShape::box, TabletopShape::can, TabletopShape::wedge,
                                            TabletopShape::pyramid};
  std::vector<TabletopShape> all() const;  // the object of interest first
};

struct TabletopItem {
  TabletopShape shape = TabletopShape::mug;
  Eigen::Vector2d position{0, 0};  // of the object's footprint centre on the table (m)
  double yaw = 0;                  // rad, about z
};

struct TabletopScene {
  std::vector<TabletopItem> items;  // items[0] stands at the middle; the rest are clutter
  double resolution = 0.005;        // m
};

// The hypotheses of the problem: the object of interest at yaw 60°·k (k = 0..5, "yaw_0" … "yaw_300"), and "absent".
constexpr int yaw_hypotheses = 6;
constexpr int absent_hypothesis = yaw_hypotheses;
std::vector<std::string> hypothesis_names();
double hypothesis_yaw(int hypothesis);  // rad

// The centre of the view sphere: above the middle of the table at half the objects' height.
Eigen::Vector3d view_sphere_centre();
constexpr double table_top_height = 0.76;  // m

// The scene's YAML (engine/scene.h) and its world.
std::string tabletop_yaml(const TabletopScene& scene);
World tabletop_world(const TabletopScene& scene);

// A scene for the hypothesis (0..5: the object of interest at that yaw in the middle; 6: a random distractor at a
// random yaw) with 2-4 clutter objects (distractors) at 12-30 cm from the middle, none overlapping another, all from
// the seed.
TabletopScene generate_tabletop_scene(int hypothesis, std::uint64_t seed, const ObjectSet& objects = {});

}  // namespace vantage::planners::active_classification
