#include "planners/active_classification/tabletop_scenes.h"

#include "engine/assets.h"
#include "engine/scene.h"

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

namespace vantage::planners::active_classification {
namespace {

constexpr double pi = std::numbers::pi;

// The radius of a disc that holds the shape's footprint at any yaw, for keeping objects apart.
double footprint_radius(TabletopShape shape) {
  switch (shape) {
    case TabletopShape::mug: return 0.081;  // the handle reaches 8.05 cm from the axis
    case TabletopShape::box: return 0.05;
    case TabletopShape::can: return 0.033;
    case TabletopShape::wedge: return 0.056;
    case TabletopShape::pyramid: return 0.071;
  }
  return 0.1;
}

// One object as a scene entry: its pose puts the footprint centre at `position` on the table top.
void write_item(std::ostream& out, const TabletopItem& item, int id) {
  const double c = std::cos(item.yaw), s = std::sin(item.yaw);
  // Meshes with their origin at a corner of the footprint are shifted so that the footprint's centre lands there.
  const auto corner_mesh = [&](const char* file, double half_x, double half_y) {
    const double x = item.position.x() - (c * half_x - s * half_y), y = item.position.y() - (s * half_x + c * half_y);
    out << "    mesh: {file: ../meshes/" << file << ", scale: 0.25}\n"
        << "    pose: {position: [" << x << ", " << y << ", " << table_top_height << "], rpy_deg: [0, 0, "
        << item.yaw * 180 / pi << "]}\n";
  };
  out << "  - name: " << to_string(item.shape) << "_" << id << "\n";
  switch (item.shape) {
    case TabletopShape::mug:
      out << "    mesh: {file: ../meshes/mug.obj}\n"
          << "    pose: {position: [" << item.position.x() << ", " << item.position.y() << ", " << table_top_height
          << "], rpy_deg: [0, 0, " << item.yaw * 180 / pi << "]}\n";
      break;
    case TabletopShape::box:
      out << "    box: {size: [0.06, 0.08, 0.11]}\n"
          << "    pose: {position: [" << item.position.x() << ", " << item.position.y() << ", "
          << table_top_height + 0.055 << "], rpy_deg: [0, 0, " << item.yaw * 180 / pi << "]}\n";
      break;
    case TabletopShape::can:
      out << "    cylinder: {radius: 0.033, height: 0.12}\n"
          << "    pose: {position: [" << item.position.x() << ", " << item.position.y() << ", "
          << table_top_height + 0.06 << "]}\n";
      break;
    case TabletopShape::wedge: corner_mesh("wedge.ply", 0.05, 0.025); break;
    case TabletopShape::pyramid: corner_mesh("pyramid.stl", 0.05, 0.05); break;
  }
  out << "    label: landmark\n    id: " << id << "\n";
}

}  // namespace

std::string to_string(TabletopShape shape) {
  switch (shape) {
    case TabletopShape::mug: return "mug";
    case TabletopShape::box: return "box";
    case TabletopShape::can: return "can";
    case TabletopShape::wedge: return "wedge";
    case TabletopShape::pyramid: return "pyramid";
  }
  return "?";
}

const std::vector<TabletopShape>& all_shapes() {
  static const std::vector<TabletopShape> shapes = {TabletopShape::mug, TabletopShape::box, TabletopShape::can,
                                                    TabletopShape::wedge, TabletopShape::pyramid};
  return shapes;
}

TabletopShape shape_from_string(const std::string& name) {
  for (const TabletopShape shape : all_shapes())
    if (to_string(shape) == name) return shape;
  throw std::invalid_argument("unknown object \"" + name + "\" (mug, box, can, wedge or pyramid)");
}

std::vector<TabletopShape> ObjectSet::all() const {
  std::vector<TabletopShape> shapes = {interest};
  shapes.insert(shapes.end(), distractors.begin(), distractors.end());
  return shapes;
}

std::vector<std::string> hypothesis_names() {
  std::vector<std::string> names;
  for (int k = 0; k < yaw_hypotheses; ++k) names.push_back("yaw_" + std::to_string(60 * k));
  names.push_back("absent");
  return names;
}

double hypothesis_yaw(int hypothesis) { return hypothesis * pi / 3; }

Eigen::Vector3d view_sphere_centre() { return {0, 0, table_top_height + 0.05}; }

std::string tabletop_yaml(const TabletopScene& scene) {
  std::ostringstream out;
  out.precision(9);
  // The world holds the whole view sphere (radius 1 m about the middle, upper half) so that the sensor is inside it;
  // below the table top only its top slab is modelled.
  out << "# A tabletop scene of `vantage classify` (paper 004): the middle object is landmark 1.\n"
      << "resolution: " << scene.resolution << "\n"
      << "bounds: {min: [-1.1, -1.1, " << table_top_height - 0.06 << "], max: [1.1, 1.1, "
      << table_top_height + 1.15 << "]}\n"
      << "default: free\nobjects:\n"
      << "  - name: table_top\n    box: {size: [1.0, 0.8, 0.04]}\n    pose: {position: [0, 0, "
      << table_top_height - 0.02 << "]}\n    label: occupied\n";
  for (std::size_t i = 0; i < scene.items.size(); ++i) write_item(out, scene.items[i], static_cast<int>(i) + 1);
  return out.str();
}

World tabletop_world(const TabletopScene& scene) {
  // Named as a file of assets/scenes/, so that the meshes' relative paths resolve.
  return load_scene_text(tabletop_yaml(scene), asset_path("scenes/generated_tabletop.yaml").string());
}

TabletopScene generate_tabletop_scene(int hypothesis, std::uint64_t seed, const ObjectSet& objects) {
  if (hypothesis < 0 || hypothesis > absent_hypothesis) throw std::invalid_argument("no such hypothesis");
  if (objects.distractors.empty()) throw std::invalid_argument("a tabletop scene needs at least one distractor");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto& distractors = objects.distractors;
  const auto any_distractor = [&] {
    return distractors[std::uniform_int_distribution<std::size_t>(0, distractors.size() - 1)(rng)];
  };
  TabletopScene scene;
  TabletopItem middle;
  if (hypothesis < yaw_hypotheses) {
    middle.shape = objects.interest;
    middle.yaw = hypothesis_yaw(hypothesis);
  } else {
    middle.shape = any_distractor();
    middle.yaw = 2 * pi * unit(rng);
  }
  scene.items.push_back(middle);
  const int clutter = std::uniform_int_distribution<int>(2, 4)(rng);
  for (int attempt = 0; attempt < 200 && static_cast<int>(scene.items.size()) < clutter + 1; ++attempt) {
    TabletopItem item;
    item.shape = any_distractor();
    item.yaw = 2 * pi * unit(rng);
    const double radius = 0.12 + 0.18 * unit(rng), bearing = 2 * pi * unit(rng);
    item.position = {radius * std::cos(bearing), radius * std::sin(bearing)};
    bool clear = true;
    for (const TabletopItem& other : scene.items)
      clear = clear && (item.position - other.position).norm() >
                           footprint_radius(item.shape) + footprint_radius(other.shape) + 0.01;
    if (clear) scene.items.push_back(item);
  }
  return scene;
}

}  // namespace vantage::planners::active_classification
