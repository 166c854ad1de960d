#include "planners/visibility_map/search_scenes.h"

#include "engine/error.h"
#include "engine/scene.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vantage::planners::visibility_map {

namespace {

constexpr double kGrid = 0.05;          // the scene's voxel size: every edge lies on it
constexpr double kFloorTop = 0.05;      // the floor slab is one voxel thick
constexpr double kWall = 0.1;           // wall, partition and panel thickness
constexpr double kTargetSide = 0.15;    // the target cube, three voxels a side
constexpr double kPassage = 0.7;        // free gap kept between furniture and walls: the robot is 0.5 m wide

double snap(double x) { return std::round(x / kGrid) * kGrid; }

// Shortest text of a grid value (no float noise in the file): at most three decimals, no trailing zeros.
std::string number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", std::abs(x) < 1e-9 ? 0.0 : x);
  std::string s = text;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

struct Rect {  // an x, y footprint
  double x0, y0, x1, y1;
  bool overlaps(const Rect& o, double margin) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin;
  }
};

struct Solid {
  std::string name, comment;
  bool cylinder = false;
  Eigen::Vector3d size{0, 0, 0};  // box: full sides; cylinder: (radius, radius, height)
  Eigen::Vector3d centre{0, 0, 0};
  int landmark_id = 0;            // 0: occupied
};

// A horizontal surface the target can rest on.
struct Support {
  std::string kind;  // floor, table, shelf, cabinet
  Rect area;         // where the target's footprint may lie
  double top = 0;    // z of the surface
};

// Which wall a piece of furniture stands against; u runs along the wall, v away from it into the room.
enum class Wall { south, north, east, west };

class RoomBuilder {
 public:
  RoomBuilder(std::uint64_t seed, const SearchSceneSpec& spec) : spec_(spec), rng_(seed), seed_(seed) {
    side_x_ = snap(uniform(spec.min_side, spec.max_side));
    side_y_ = snap(uniform(spec.min_side, spec.max_side));
    height_ = snap(uniform(1.5, 2.0));
    const Eigen::Vector2d s = spec.start;
    const double c = spec.start_clearance;
    if (!(s.x() >= kWall + 0.5 && s.x() <= spec.min_side - kWall - 0.5 && s.y() >= kWall + 0.5 && s.y() <= spec.min_side - kWall - 0.5))
      throw std::invalid_argument("generate_search_scene: the start must lie inside the smallest room, 0.5 m from its walls");
    keep_clear_.push_back({s.x() - c, s.y() - c, s.x() + c, s.y() + c});
  }

  GeneratedSearchScene build() {
    add_box("floor", "", {side_x_, side_y_, kFloorTop}, {side_x_ / 2, side_y_ / 2, kFloorTop / 2});
    const double wall_z = (kFloorTop + height_) / 2, wall_h = height_ - kFloorTop;
    add_box("wall_west", "", {kWall, side_y_, wall_h}, {kWall / 2, side_y_ / 2, wall_z});
    add_box("wall_east", "", {kWall, side_y_, wall_h}, {side_x_ - kWall / 2, side_y_ / 2, wall_z});
    add_box("wall_south", "", {side_x_, kWall, wall_h}, {side_x_ / 2, kWall / 2, wall_z});
    add_box("wall_north", "", {side_x_, kWall, wall_h}, {side_x_ / 2, side_y_ - kWall / 2, wall_z});
    supports_.push_back({"floor", {kWall, kWall, side_x_ - kWall, side_y_ - kWall}, kFloorTop});

    if (chance(0.5)) add_partition();
    for (int n = int(rng_() % 3); n > 0; --n) add_panel();
    if (chance(0.5)) add_alcove();
    const int furniture = std::clamp(int(std::lround(side_x_ * side_y_ / 12.0)) + int(rng_() % 3), 2, 8);
    for (int n = 0; n < furniture; ++n) {
      const double kind = uniform(0, 1);
      if (kind < 0.35) add_table();
      else if (kind < 0.6) add_shelf();
      else if (kind < 0.8) add_cabinet();
      else add_pillar();
    }
    for (int n = 2 + int(rng_() % 5); n > 0; --n) add_clutter();
    return finish();
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0, 1) < p; }

  void add_box(const std::string& name, const std::string& comment, const Eigen::Vector3d& size,
               const Eigen::Vector3d& centre, int landmark_id = 0) {
    solids_.push_back({name, comment, false, size, centre, landmark_id});
  }
  // A box from its footprint and its z range.
  void add_box(const std::string& name, const std::string& comment, const Rect& r, double z0, double z1) {
    add_box(name, comment, {r.x1 - r.x0, r.y1 - r.y0, z1 - z0}, {(r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2, (z0 + z1) / 2});
  }
  std::string named(const std::string& kind) { return kind + "_" + std::to_string(++count_[kind]); }

  // Free of everything placed so far by `margin`, and of the start's square and the doorway always.
  bool free(const Rect& r, double margin) const {
    for (const Rect& o : footprints_)
      if (r.overlaps(o, margin)) return false;
    for (const Rect& o : keep_clear_)
      if (r.overlaps(o, 0)) return false;
    return true;
  }
  bool inside(const Rect& r, double margin) const {
    return r.x0 >= kWall + margin - 1e-9 && r.y0 >= kWall + margin - 1e-9 && r.x1 <= side_x_ - kWall - margin + 1e-9 &&
           r.y1 <= side_y_ - kWall - margin + 1e-9;
  }

  // A rectangle against `wall`: u along it (from u0, width w), v from the wall's inner face (from v0, depth d).
  Rect against(Wall wall, double u0, double w, double v0, double d) const {
    switch (wall) {
      case Wall::south: return {u0, kWall + v0, u0 + w, kWall + v0 + d};
      case Wall::north: return {u0, side_y_ - kWall - v0 - d, u0 + w, side_y_ - kWall - v0};
      case Wall::east: return {side_x_ - kWall - v0 - d, u0, side_x_ - kWall - v0, u0 + w};
      case Wall::west: return {kWall + v0, u0, kWall + v0 + d, u0 + w};
    }
    return {};
  }
  double wall_length(Wall wall) const { return wall == Wall::south || wall == Wall::north ? side_x_ : side_y_; }
  Wall any_wall() { return Wall(rng_() % 4); }

  void add_partition() {
    // Across the room at x = px, leaving the start's side at least 3 m deep and the far side 2 m.
    if (side_x_ - 2.0 <= 3.0) return;
    const double px = snap(uniform(3.0, side_x_ - 2.0)), door = snap(uniform(0.9, 1.3));
    const double door_y0 = snap(uniform(kWall + 0.6, side_y_ - kWall - 0.6 - door));
    const Rect south{px - kWall / 2, kWall, px + kWall / 2, door_y0}, north{px - kWall / 2, door_y0 + door, px + kWall / 2, side_y_ - kWall};
    add_box("partition_south", "partition at x " + number(px) + " with a doorway of " + number(door) + " m", south, kFloorTop, height_);
    add_box("partition_north", "", north, kFloorTop, height_);
    footprints_.push_back(south);
    footprints_.push_back(north);
    keep_clear_.push_back({px - 0.8, door_y0, px + 0.8, door_y0 + door});  // the way through stays open
  }

  void add_panel() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double length = snap(uniform(1.0, 2.5)), h = snap(uniform(1.2, height_ - kFloorTop));
      const bool along_x = chance(0.5);
      const double w = along_x ? length : kWall, d = along_x ? kWall : length;
      const double x0 = snap(uniform(kWall, side_x_ - kWall - w)), y0 = snap(uniform(kWall, side_y_ - kWall - d));
      const Rect r{x0, y0, x0 + w, y0 + d};
      if (!inside(r, kPassage) || !free(r, kPassage)) continue;
      add_box(named("panel"), "free-standing panel, " + number(length) + " m long, " + number(h) + " m high", r, kFloorTop,
              kFloorTop + h);
      footprints_.push_back(r);
      return;
    }
  }

  void add_alcove() {
    // Two stubs standing out of a wall (not the west one, where the robot enters) frame a recess.
    const Wall wall = Wall(rng_() % 3);
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double width = snap(uniform(1.0, 1.6)), depth = snap(uniform(0.6, 1.0));
      const double u0 = snap(uniform(kWall + 0.5, wall_length(wall) - kWall - 0.5 - width - 2 * kWall));
      const Rect first = against(wall, u0, kWall, 0, depth), second = against(wall, u0 + kWall + width, kWall, 0, depth);
      const Rect recess = against(wall, u0, width + 2 * kWall, 0, depth);
      if (!free(recess, kPassage)) continue;
      add_box("alcove_side_1", "alcove " + number(width) + " m wide and " + number(depth) + " m deep", first, kFloorTop, height_);
      add_box("alcove_side_2", "", second, kFloorTop, height_);
      footprints_.push_back(first);
      footprints_.push_back(second);
      return;
    }
  }

  void add_table() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double a = snap(uniform(0.8, 1.4)), b = snap(uniform(0.6, 0.9)), top = snap(uniform(0.65, 0.8));
      const bool along_x = chance(0.5);
      const double w = along_x ? a : b, d = along_x ? b : a;
      const double x0 = snap(uniform(kWall, side_x_ - kWall - w)), y0 = snap(uniform(kWall, side_y_ - kWall - d));
      const Rect r{x0, y0, x0 + w, y0 + d};
      if (!inside(r, kPassage) || !free(r, kPassage)) continue;
      const std::string name = named("table");
      add_box(name + "_top", "table, top at " + number(top) + " m", r, top - kGrid, top);
      const double legs[2][2] = {{x0 + kGrid, x0 + w - 2 * kGrid}, {y0 + kGrid, y0 + d - 2 * kGrid}};
      int leg = 0;
      for (double lx : legs[0])
        for (double ly : legs[1])
          add_box(name + "_leg_" + std::to_string(++leg), "", {lx, ly, lx + kGrid, ly + kGrid}, kFloorTop, top - kGrid);
      footprints_.push_back(r);
      supports_.push_back({"table", r, top});
      return;
    }
  }

  void add_shelf() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const Wall wall = any_wall();
      const double w = snap(uniform(0.8, 1.4)), d = snap(uniform(0.3, 0.4));
      // Its top is a support: it leaves room below the ceiling for the tallest thing resting there (25 cm).
      const double h = snap(uniform(1.0, std::min(1.5, height_ - 0.3)));
      const double u0 = snap(uniform(kWall, wall_length(wall) - kWall - w));
      const Rect r = against(wall, u0, w, 0, d);
      if (!free(r, kPassage)) continue;
      const std::string name = named("shelf");
      add_box(name + "_back", "shelf, " + number(h) + " m high", against(wall, u0, w, 0, kGrid), kFloorTop, h);
      add_box(name + "_side_1", "", against(wall, u0, kGrid, 0, d), kFloorTop, h);
      add_box(name + "_side_2", "", against(wall, u0 + w - kGrid, kGrid, 0, d), kFloorTop, h);
      const Rect board = against(wall, u0 + kGrid, w - 2 * kGrid, kGrid, d - kGrid);
      // Boards from 0.15 m up, 0.35-0.45 m apart (the last gap up to twice that), the last one the shelf's top:
      // every gap leaves the target its headroom.
      std::vector<double> tops{0.15};
      const double spacing = snap(uniform(0.35, 0.45));
      while (tops.back() + 2 * spacing <= h + 1e-9) tops.push_back(tops.back() + spacing);
      tops.push_back(h);
      for (std::size_t k = 0; k < tops.size(); ++k) {
        add_box(name + "_board_" + std::to_string(k + 1), "", board, tops[k] - kGrid, tops[k]);
        supports_.push_back({"shelf", k + 1 < tops.size() ? board : r, tops[k]});
      }
      footprints_.push_back(r);
      return;
    }
  }

  void add_cabinet() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const Wall wall = any_wall();
      const double w = snap(uniform(0.6, 1.2)), d = snap(uniform(0.4, 0.6)), h = snap(uniform(0.7, 1.1));
      const double u0 = snap(uniform(kWall, wall_length(wall) - kWall - w));
      const Rect r = against(wall, u0, w, 0, d);
      if (!free(r, kPassage)) continue;
      add_box(named("cabinet"), "cabinet, top at " + number(h) + " m", r, kFloorTop, h);
      footprints_.push_back(r);
      supports_.push_back({"cabinet", r, h});
      return;
    }
  }

  void add_pillar() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double radius = snap(uniform(0.15, 0.3));
      const double cx = snap(uniform(kWall + radius, side_x_ - kWall - radius)), cy = snap(uniform(kWall + radius, side_y_ - kWall - radius));
      const Rect r{cx - radius, cy - radius, cx + radius, cy + radius};
      if (!inside(r, kPassage) || !free(r, kPassage)) continue;
      solids_.push_back({named("pillar"), "pillar, radius " + number(radius) + " m", true,
                         {radius, radius, height_ - kFloorTop}, {cx, cy, (kFloorTop + height_) / 2}, 0});
      footprints_.push_back(r);
      return;
    }
  }

  // A spot for a footprint of w × d on a support of `kind`, clear of what already rests there; on the floor also
  // clear of the furniture (not under a table), of the walls and of the start's square.
  std::optional<Rect> spot_on(const Support& s, double w, double d) {
    if (w > s.area.x1 - s.area.x0 + 1e-9 || d > s.area.y1 - s.area.y0 + 1e-9) return std::nullopt;  // does not fit
    const double x0 = snap(uniform(s.area.x0, s.area.x1 - w)), y0 = snap(uniform(s.area.y0, s.area.y1 - d));
    const Rect r{x0, y0, x0 + w, y0 + d};
    if (r.x0 < s.area.x0 - 1e-9 || r.y0 < s.area.y0 - 1e-9 || r.x1 > s.area.x1 + 1e-9 || r.y1 > s.area.y1 + 1e-9) return std::nullopt;
    if (s.kind == "floor" && (!inside(r, 0.15) || !free(r, 0.3))) return std::nullopt;
    for (const auto& [resting, top] : resting_)
      if (top == s.top && r.overlaps(resting, 0.1)) return std::nullopt;
    return r;
  }

  // Something that is not the target on a support (a box or a can, 10-30 cm): the search must tell them apart.
  void add_clutter() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const Support& s = supports_[rng_() % supports_.size()];
      const bool can = chance(0.4);
      const double w = snap(uniform(0.1, 0.3)), d = can ? w : snap(uniform(0.1, 0.3)), h = snap(uniform(0.1, 0.25));
      const auto r = spot_on(s, w, d);
      if (!r) continue;
      const Eigen::Vector3d centre{(r->x0 + r->x1) / 2, (r->y0 + r->y1) / 2, s.top + h / 2};
      if (can) solids_.push_back({named("can"), "on the " + s.kind, true, {w / 2, w / 2, h}, centre, 0});
      else add_box(named("box"), "on the " + s.kind, {w, d, h}, centre);
      resting_.push_back({*r, s.top});
      return;
    }
  }

  // The target on a support: the kind drawn first (so a room full of tables does not make every target a table's),
  // then one surface of it, then a spot on it.
  Support place_target(Eigen::Vector3d& centre) {
    const std::vector<std::pair<std::string, double>> kinds{{"floor", 0.4}, {"table", 0.25}, {"shelf", 0.25}, {"cabinet", 0.1}};
    std::vector<std::pair<std::string, double>> present;  // the kinds this room has (the floor always)
    double total = 0;
    for (const auto& [kind, weight] : kinds)
      if (std::any_of(supports_.begin(), supports_.end(), [&](const Support& s) { return s.kind == kind; })) {
        present.push_back({kind, weight});
        total += weight;
      }
    for (int attempt = 0; attempt < 1000; ++attempt) {
      double draw = uniform(0, total);
      std::string kind;
      for (const auto& [k, weight] : present) {
        kind = k;
        if ((draw -= weight) < 0) break;
      }
      std::vector<const Support*> of_kind;
      for (const Support& s : supports_)
        if (s.kind == kind) of_kind.push_back(&s);
      const Support& s = *of_kind[rng_() % of_kind.size()];
      const auto r = spot_on(s, kTargetSide, kTargetSide);
      if (!r) continue;
      centre = {r->x0 + kTargetSide / 2, r->y0 + kTargetSide / 2, s.top + kTargetSide / 2};
      add_box("target", "the target, on the " + s.kind, {kTargetSide, kTargetSide, kTargetSide}, centre, 1);
      return s;
    }
    throw std::logic_error("generate_search_scene: no place for the target");  // the floor always has room
  }

  GeneratedSearchScene finish() {
    GeneratedSearchScene scene;
    scene.support = place_target(scene.target).kind;
    // Everything inside the room's bounds, or the scene reader would cut it short (a target of fewer voxels).
    for (const Solid& s : solids_) {
      const Eigen::Vector3d half = s.cylinder ? Eigen::Vector3d(s.size.x(), s.size.x(), s.size.z() / 2) : Eigen::Vector3d(s.size / 2);
      const Eigen::Vector3d lo = s.centre - half, hi = s.centre + half;
      if (lo.minCoeff() < -1e-9 || hi.x() > side_x_ + 1e-9 || hi.y() > side_y_ + 1e-9 || hi.z() > height_ + 1e-9)
        throw std::logic_error("generate_search_scene: " + s.name + " of seed " + std::to_string(seed_) + " leaves the room");
    }
    scene.floor_area = side_x_ * side_y_;
    std::ostringstream yaml;
    yaml << "# Object search room generated from seed " << seed_ << " (vantage search --scene generated:" << seed_
         << "): " << number(side_x_) << " x " << number(side_y_) << " m, walls " << number(height_)
         << " m high, the target on the " << scene.support << ".\n"
         << "# The robot enters at (" << number(spec_.start.x()) << ", " << number(spec_.start.y())
         << ") facing +x; nothing stands within " << number(spec_.start_clearance) << " m of it.\n"
         << "resolution: " << number(kGrid) << "\n"
         << "bounds: {min: [0, 0, 0], max: [" << number(side_x_) << ", " << number(side_y_) << ", " << number(height_) << "]}\n"
         << "default: free\nobjects:\n";
    for (const Solid& s : solids_) {
      yaml << "  - name: " << s.name << (s.comment.empty() ? "" : "  # " + s.comment) << "\n";
      if (s.cylinder)
        yaml << "    cylinder: {radius: " << number(s.size.x()) << ", height: " << number(s.size.z()) << "}\n";
      else
        yaml << "    box: {size: [" << number(s.size.x()) << ", " << number(s.size.y()) << ", " << number(s.size.z()) << "]}\n";
      yaml << "    pose: {position: [" << number(s.centre.x()) << ", " << number(s.centre.y()) << ", " << number(s.centre.z())
           << "]}\n";
      if (s.landmark_id) yaml << "    label: landmark\n    id: " << s.landmark_id << "\n";
      else yaml << "    label: occupied\n";
    }
    scene.yaml = yaml.str();
    return scene;
  }

  SearchSceneSpec spec_;
  std::mt19937_64 rng_;
  std::uint64_t seed_;
  double side_x_ = 0, side_y_ = 0, height_ = 0;
  std::vector<Solid> solids_;
  std::vector<Rect> footprints_, keep_clear_;
  std::vector<Support> supports_;
  std::vector<std::pair<Rect, double>> resting_;  // footprints of what rests on a support, and the support's top
  std::map<std::string, int> count_;
};

}  // namespace

GeneratedSearchScene generate_search_scene(std::uint64_t seed, const SearchSceneSpec& spec) {
  return RoomBuilder(seed, spec).build();
}

std::optional<std::uint64_t> generated_scene_seed(const std::string& name) {
  const std::string prefix = "generated:";
  if (name.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string digits = name.substr(prefix.size());
  std::uint64_t seed = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), seed);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size())
    throw InputError("", 0, "scene", name, "generated:SEED with SEED a decimal number (0 to 2^64-1)");
  return seed;
}

World load_search_scene(const std::string& name, std::string* generated_yaml) {
  const std::optional<std::uint64_t> seed = generated_scene_seed(name);
  if (!seed) return load_scene(name);
  std::string yaml = generate_search_scene(*seed).yaml;
  World world = load_scene_text(yaml, name);
  if (generated_yaml) *generated_yaml = std::move(yaml);
  return world;
}

}  // namespace vantage::planners::visibility_map
