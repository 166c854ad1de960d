// Issue 12, the object search beyond its own scene: the generated rooms (what the generator promises, checked on
// the voxelised world), the presence prior derived from the map (classes worked out by hand on a small world)
// and the detector that misses as often as the Bayes update assumes.
#include "engine/error.h"
#include "engine/scene.h"
#include "planners/visibility_map/detector.h"
#include "planners/visibility_map/object_search.h"
#include "planners/visibility_map/probability_map.h"
#include "planners/visibility_map/search_parameters.h"
#include "planners/visibility_map/search_scenes.h"
#include "planners/visibility_map/search_truth.h"
#include "robots/robot_description.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

namespace vantage::planners::visibility_map {
namespace {

TEST(GeneratedSearchRooms, KeepTheirPromisesOnTheVoxelisedWorld) {
  std::set<std::string> supports;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const GeneratedSearchScene scene = generate_search_scene(seed);
    EXPECT_EQ(generate_search_scene(seed).yaml, scene.yaml);  // one seed, one room
    const World world = load_scene_text(scene.yaml, "generated:" + std::to_string(seed));
    const Eigen::Vector3d size = world.bounds().sizes();
    EXPECT_GE(size.x(), 5.0 - 1e-9);
    EXPECT_LE(size.x(), 10.0 + 1e-9);
    EXPECT_GE(size.y(), 5.0 - 1e-9);
    EXPECT_LE(size.y(), 10.0 + 1e-9);
    EXPECT_NEAR(scene.floor_area, size.x() * size.y(), 1e-9);
    // The target: a 15 cm cube of 27 voxels on the 5 cm grid, each bottom voxel on something occupied.
    const std::vector<Eigen::Vector3i> target = target_voxels(world, 1);
    ASSERT_EQ(target.size(), 27u);
    int lowest = target.front().z();
    for (const Eigen::Vector3i& v : target) lowest = std::min(lowest, v.z());
    for (const Eigen::Vector3i& v : target) {
      if (v.z() == lowest) {
        EXPECT_TRUE(world.at(v - Eigen::Vector3i::UnitZ()).label == Label::occupied) << v.transpose();
      }
    }
    EXPECT_NEAR(world.centre(target[13]).z(), scene.target.z(), 1e-9);  // the middle voxel of the cube (z-major)
    supports.insert(scene.support);
    // The start's square (1.2 m half side around (0.8, 2), inside the room) holds nothing above the floor.
    for (double x = 0.125; x < 2.0; x += 0.05)
      for (double y = 0.825; y < 3.2; y += 0.05)
        for (double z = 0.075; z < size.z(); z += 0.05) {
          const auto v = world.voxel_at({x, y, z});
          ASSERT_TRUE(v);
          ASSERT_TRUE(world.at(*v).is_free()) << x << " " << y << " " << z;
        }
  }
  // Many more rooms are made (not voxelised): the generator checks that each solid lies inside the room.
  for (std::uint64_t seed = 41; seed <= 2000; ++seed) EXPECT_NO_THROW(generate_search_scene(seed)) << seed;
  // Over 40 rooms the target rests on every kind of support.
  EXPECT_EQ(supports, (std::set<std::string>{"cabinet", "floor", "shelf", "table"}));
  EXPECT_NE(generate_search_scene(1).yaml, generate_search_scene(2).yaml);
}

TEST(GeneratedSearchRooms, ASceneNameIsAFileOrGeneratedWithADecimalSeed) {
  EXPECT_EQ(generated_scene_seed("assets/scenes/search_room.yaml"), std::nullopt);
  EXPECT_EQ(generated_scene_seed("generated:17"), std::optional<std::uint64_t>(17));
  for (const char* bad : {"generated:", "generated:x", "generated:-1", "generated:1.5", "generated:99999999999999999999"}) {
    try {
      generated_scene_seed(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "scene");
      EXPECT_EQ(e.value(), bad);
    }
  }
}

// A world worked out by hand: 5 cm voxels, 40 x 20 x 12. A floor (z = 0) over x < 20, 1 m² of it; unknown space
// beyond x = 20; on the floor a 3 x 3 x 2 block (x, y 5..7, z 1..2) and a wall (x = 15, z 1..10); free elsewhere.
// The prior's reach is 0.3 m = 6 voxels.
World hand_world() {
  World world(Eigen::Vector3d::Zero(), 0.05, {40, 20, 12}, Cell::free());
  world.fill({20, 0, 0}, {40, 20, 12}, Cell::unknown());
  world.fill({0, 0, 0}, {20, 20, 1}, Cell::occupied());
  world.fill({5, 5, 1}, {8, 8, 3}, Cell::occupied());
  world.fill({15, 0, 1}, {16, 20, 11}, Cell::occupied());
  return world;
}

TEST(PresencePrior, ClassesOfAWorldWorkedOutByHand) {
  const World world = hand_world();
  const PresencePrior prior{0.3, 100, 10000, 0.5};
  const std::vector<PriorClass> classes = prior_classes(world, prior);
  const auto at = [&](int x, int y, int z) { return classes[(std::size_t(z) * 20 + y) * 40 + x]; };
  // The block's top (z = 2) is flat where at least 3 of 4 neighbours are top too: its middle and edge columns,
  // not its corners. Those columns are objects from the floor up; the corner columns are only in the layer.
  EXPECT_EQ(at(6, 6, 1), PriorClass::object);
  EXPECT_EQ(at(6, 5, 2), PriorClass::object);
  EXPECT_EQ(at(5, 5, 1), PriorClass::layer);
  EXPECT_EQ(at(7, 7, 2), PriorClass::layer);
  // The wall rises beyond the reach: its foot (z 1..6) is layer, what is higher is not, and nothing of it is an
  // object.
  EXPECT_EQ(at(15, 10, 1), PriorClass::layer);
  EXPECT_EQ(at(15, 10, 6), PriorClass::layer);
  EXPECT_EQ(at(15, 10, 7), PriorClass::other);
  // Unknown space beyond x = 20: up to 6 voxels above the floor plane (the floor's 363 supports are 0.91 m² >=
  // 0.5 m²), not higher, and never the unknown floor itself.
  EXPECT_EQ(at(30, 10, 6), PriorClass::layer);
  EXPECT_EQ(at(30, 10, 7), PriorClass::other);
  EXPECT_EQ(at(30, 10, 0), PriorClass::other);
  // Without the plane (it needs 2 m² here) only nearness is left: within 6 voxels across of the floor's last
  // support column, x = 19 (3 of its 4 neighbours are supports; x = 20 is unknown).
  const std::vector<PriorClass> no_plane = prior_classes(world, {0.3, 100, 10000, 2.0});
  const auto near_only = [&](int x, int y, int z) { return no_plane[(std::size_t(z) * 20 + y) * 40 + x]; };
  EXPECT_EQ(near_only(25, 10, 3), PriorClass::layer);
  EXPECT_EQ(near_only(26, 10, 3), PriorClass::other);
  EXPECT_EQ(near_only(25, 10, 7), PriorClass::other);

  // The probabilities are in the weights' proportions; free voxels hold none.
  const ProbabilityMap p(world, prior);
  EXPECT_NEAR(p.probability({6, 6, 1}) / p.probability({5, 5, 1}), 100.0, 1e-9);
  EXPECT_NEAR(p.probability({15, 10, 1}) / p.probability({15, 10, 7}), 100.0, 1e-9);
  EXPECT_EQ(p.probability({2, 2, 5}), 0.0);
  // Uniform: every non-free voxel the same.
  SearchParameters uniform;
  uniform.prior = SearchParameters::Prior::uniform;
  const ProbabilityMap flat(world, presence_prior(uniform));
  EXPECT_NEAR(flat.probability({6, 6, 1}), flat.probability({30, 10, 7}), 1e-15);
}

TEST(PresencePrior, PerObjectEveryObjectWeighsAlike) {
  // The hand world's block (3 x 3 x 2) holds 10 object voxels: its five middle and edge columns, z 1..2. A second
  // block of 4 x 4 x 2 at x, y 10..13, three voxels from the first (more than kObjectReach), holds 24: the twelve
  // columns of its top that are not corners. Per voxel each weighs 10,000; per object each block weighs 10^6 in
  // all, so a voxel of the small block weighs 10^5 and one of the large block 10^6 / 24.
  World world = hand_world();
  world.fill({10, 10, 1}, {14, 14, 3}, Cell::occupied());
  PresencePrior prior{0.3, 100, 10000, 0.5};
  const std::vector<PriorClass> classes = prior_classes(world, prior);
  const auto objects_in = [&](int lo, int hi) {
    int n = 0;
    for (int z = 1; z <= 2; ++z)
      for (int y = lo; y <= hi; ++y)
        for (int x = lo; x <= hi; ++x) n += classes[(std::size_t(z) * 20 + y) * 40 + x] == PriorClass::object;
    return n;
  };
  ASSERT_EQ(objects_in(5, 7), 10);
  ASSERT_EQ(objects_in(10, 13), 24);
  const ProbabilityMap per_voxel(world, prior);
  EXPECT_NEAR(per_voxel.probability({6, 6, 1}) / per_voxel.probability({5, 5, 1}), 10000.0 / 100.0, 1e-9);
  EXPECT_NEAR(per_voxel.probability({11, 11, 1}) / per_voxel.probability({6, 6, 1}), 1.0, 1e-12);
  prior.object_mass = 1e6;
  const ProbabilityMap per_object(world, prior);
  EXPECT_NEAR(per_object.probability({6, 6, 1}) / per_object.probability({5, 5, 1}), 1e5 / 100.0, 1e-9);
  EXPECT_NEAR(per_object.probability({11, 11, 1}) / per_object.probability({5, 5, 1}), 1e6 / 24 / 100.0, 1e-9);
  // Each block's object voxels together: the same mass.
  const auto mass_of = [&](int lo, int hi) {
    double sum = 0;
    for (int z = 1; z <= 2; ++z)
      for (int y = lo; y <= hi; ++y)
        for (int x = lo; x <= hi; ++x)
          if (classes[(std::size_t(z) * 20 + y) * 40 + x] == PriorClass::object) sum += per_object.probability({x, y, z});
    return sum;
  };
  EXPECT_NEAR(mass_of(5, 7) / mass_of(10, 13), 1.0, 1e-12);
  // Two voxels apart (one free voxel between) they are one object: the second block moved to x, y 9..12 leaves
  // x = 8 free between the blocks' edge columns 7 and 9, and the 34 voxels share the 10^6.
  World joined = hand_world();
  joined.fill({9, 5, 1}, {13, 9, 3}, Cell::occupied());
  const ProbabilityMap one(joined, prior);
  const std::vector<PriorClass> joined_classes = prior_classes(joined, prior);
  int joined_objects = 0;
  for (const PriorClass c : joined_classes) joined_objects += c == PriorClass::object;
  EXPECT_NEAR(one.probability({6, 6, 1}) / one.probability({5, 5, 1}), 1e6 / joined_objects / 100.0, 1e-9);
}

TEST(PresencePrior, FollowsTheMapAsItGrows) {
  // Before anything is seen there is no support, so the prior is uniform; once the floor and the block are in the
  // map the block outweighs the unknown space around it.
  World world(Eigen::Vector3d::Zero(), 0.05, {40, 20, 12}, Cell::unknown());
  const PresencePrior prior{0.3, 100, 10000, 0.5};
  ProbabilityMap p(world, prior);
  EXPECT_NEAR(p.probability({6, 6, 1}), p.probability({30, 10, 9}), 1e-15);
  const World seen = hand_world();
  DetectorModel model;
  p.update(seen, {}, {}, model);  // no voxel imaged: only the prior changes
  EXPECT_NEAR(p.probability({6, 6, 1}) / p.probability({30, 10, 9}), 10000.0, 1e-6);
}

TEST(Detector, MissesAsOftenAsTheBayesUpdateAssumes) {
  DetectorModel model;
  model.min_range = 0.6;
  model.max_range = 2.6;
  // P_d · eq. 1 inside the recognition range (eq. 1 by hand: mean 1.6, sigma 1.0), nothing outside it.
  EXPECT_NEAR(detection_chance(1.6, model), 0.9, 1e-12);
  EXPECT_NEAR(detection_chance(2.1, model), 0.9 * std::exp(-0.125), 1e-12);
  EXPECT_EQ(detection_chance(0.59, model), 0.0);
  EXPECT_EQ(detection_chance(2.61, model), 0.0);
  // The simulated detector, by default, reports a target in view at 2.1 m in that share of frames (binomial,
  // 4000 frames: 4 sigma is 0.03), and raises false alarms at the model's rate.
  SearchParameters defaults;
  model.simulate_misses = defaults.detector_misses;
  ASSERT_TRUE(model.simulate_misses);
  model.false_rate = 0.05;
  SimulatedDetector detector(1, model, 7);
  robots::StereoFrame frame;
  frame.left_pose = Pose::Identity();
  for (int k = 0; k < 20; ++k) {
    frame.points.push_back({0.01 * k, 0, 2.1});
    frame.point_landmarks.push_back(1);
  }
  int detected = 0, false_alarms = 0;
  const int frames = 4000;
  for (int n = 0; n < frames; ++n)
    for (const Detection& d : detector.detect(frame)) (d.false_alarm ? false_alarms : detected) += 1;
  EXPECT_NEAR(double(detected) / frames, 0.9 * std::exp(-0.125), 0.03);
  EXPECT_NEAR(double(false_alarms) / frames, 0.05, 0.015);
}

TEST(MovementCost, InOurUnitsAndInThePapers) {
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  SearchParameters si, paper;
  paper.mc_units = SearchParameters::McUnits::paper;
  const robots::HeadConfiguration now{1, 1, 1.4, 0.0, 0.2, 0.0};
  // A head pan of 0.1 rad and a tilt of 0.1 rad in place: sqrt(0.1·0.1² + 0.1·0.1²) = 0.0447 (si), the same in
  // degrees ×180/π (paper); a walk of 2 m of navigation function: α_NF·2 = 2 (si), 2 m / 5 cm = 40 cells (paper).
  const Candidate look{0, {1, 1, 1.4}, 0.1, 0.3, 0};
  EXPECT_NEAR(movement_cost(robot, si, now, look, true, 0), std::sqrt(0.002), 1e-12);
  EXPECT_NEAR(movement_cost(robot, paper, now, look, true, 0), std::sqrt(0.002) * 180 / std::numbers::pi, 1e-9);
  EXPECT_NEAR(movement_cost(robot, si, now, look, false, 2.0), 2.0, 1e-12);
  EXPECT_NEAR(movement_cost(robot, paper, now, look, false, 2.0), 40.0, 1e-9);
  // Beyond the head's 45° pan the waist turns: α_waist·|Δ| = 0.5·(π/2) for a quarter turn.
  const Candidate behind{0, {1, 1, 1.4}, std::numbers::pi / 2, 0.2, 0};
  EXPECT_NEAR(movement_cost(robot, si, now, behind, true, 0), 0.5 * std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(movement_cost(robot, paper, now, behind, true, 0), 0.5 * 90, 1e-9);
}

}  // namespace
}  // namespace vantage::planners::visibility_map
