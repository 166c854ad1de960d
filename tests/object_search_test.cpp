// Object search (paper 000) end to end through the planner interface and the episode, the simulated robot's
// safety stop, and the search's choices on every backend.
#include "engine/error.h"
#include "engine/scene.h"
#include "planners/visibility_map/simulated_search.h"
#include "robots/simulated_stereo.h"
#include "robots/robot_description.h"
#include "tests/backend_test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

namespace vantage::planners::visibility_map {
namespace {

robots::RobotDescription hrp2() { return robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml"); }

World scene_from(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  World world = load_scene(path);
  std::filesystem::remove(path);
  return world;
}

const char* kSmallRoom =
    "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [3, 3, 1.5]}\ndefault: free\nobjects:\n"
    "  - {name: floor, box: {size: [3, 3, 0.05]}, pose: {position: [1.5, 1.5, 0.025]}, label: occupied}\n"
    "  - {name: target, box: {size: [0.15, 0.15, 0.15]}, pose: {position: [2.425, 1.525, 0.125]},"
    " label: landmark, id: 1}\n";

// Every view's record, as the episode hands them over.
std::vector<ViewRecord> records_of(SimulatedSearch& simulation, EpisodeResult* result = nullptr) {
  std::vector<ViewRecord> records;
  const EpisodeResult r = simulation.run(
      [&](const EpisodeStep&, const robots::StereoFrame&) { records.push_back(simulation.planner().record()); });
  if (result) *result = r;
  return records;
}

TEST(ObjectSearch, FindsAVisibleTargetInASmallRoom) {
  const World truth = scene_from("vantage_small_search_room.yaml", kSmallRoom);
  const robots::RobotDescription robot = hrp2();
  SearchParameters p;
  p.start_x = 0.8;
  p.start_y = 1.5;
  p.start_tilt = 0.6;  // the target (1.6 m ahead, 1.3 m below: 39° down) is in the first view
  p.max_views = 10;
  p.seed = 3;
  SimulatedSearch simulation(truth, robot, p, backend_factory("embree"));
  EpisodeResult result;
  const auto records = records_of(simulation, &result);
  EXPECT_TRUE(simulation.planner().found());
  EXPECT_EQ(result.end, EpisodeEnd::done);
  // Judged against the truth by the scorer: the estimate lies within one voxel of a target voxel (the target's
  // 3 × 3 × 3 voxels span x 2.35..2.5, y 1.45..1.6, z 0.05..0.2).
  EXPECT_TRUE(result.truth.at("found_at_truth").get<bool>()) << result.truth.dump();
  EXPECT_EQ(result.truth.at("target_voxels").get<int>(), 27);
  EXPECT_LE(records.size(), 10u);
  EXPECT_EQ(records.size(), result.steps.size());
}

TEST(ObjectSearch, BoundingFirstChoosesWhatRatingEveryCandidateChooses) {
  // The search room of the issue, six views: rating every candidate with occlusion is the oracle; the
  // branch and bound on the occlusion-free bound must pick the same configuration with the same DP, NI and RF
  // at every view, while rating far fewer candidates exactly.
  const World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/search_room.yaml");
  const robots::RobotDescription robot = hrp2();
  SearchParameters p;
  p.max_views = 6;
  p.seed = 2;
  std::vector<ViewRecord> runs[2];
  for (const bool every : {true, false}) {
    p.rate_all = every;
    SimulatedSearch simulation(truth, robot, p, backend_factory("embree"));
    runs[every ? 0 : 1] = records_of(simulation);
  }
  ASSERT_EQ(runs[0].size(), 6u);
  ASSERT_EQ(runs[1].size(), runs[0].size());
  std::size_t exact_all = 0, exact_bounded = 0;
  for (std::size_t v = 0; v < runs[0].size(); ++v) {
    const ViewRecord &all = runs[0][v], &bounded = runs[1][v];
    EXPECT_EQ(bounded.configuration.x, all.configuration.x) << "view " << v + 1;
    EXPECT_EQ(bounded.configuration.y, all.configuration.y) << "view " << v + 1;
    EXPECT_EQ(bounded.configuration.z, all.configuration.z) << "view " << v + 1;
    EXPECT_EQ(bounded.configuration.pan, all.configuration.pan) << "view " << v + 1;
    EXPECT_EQ(bounded.configuration.tilt, all.configuration.tilt) << "view " << v + 1;
    EXPECT_EQ(bounded.configuration.waist, all.configuration.waist) << "view " << v + 1;
    EXPECT_EQ(bounded.dp, all.dp) << "view " << v + 1;
    EXPECT_EQ(bounded.ni, all.ni) << "view " << v + 1;
    EXPECT_EQ(bounded.rf, all.rf) << "view " << v + 1;
    EXPECT_EQ(bounded.rated, all.rated) << "view " << v + 1;
    EXPECT_EQ(all.rated_exactly, all.rated) << "view " << v + 1;
    exact_all += all.rated_exactly;
    exact_bounded += bounded.rated_exactly;
  }
  EXPECT_GT(exact_all, 0u);
  EXPECT_LT(exact_bounded * 4, exact_all);  // the point of bounding: most candidates never need the exact count
}

TEST(ObjectSearch, AnEvaluationBudgetEndsPlanningWithTimeout) {
  // The first plan bounds every candidate in one engine call (~200 poses), so a budget of 10 evaluations is
  // spent before the first exact rating: the plan ends with timeout, and so does the episode, after one view.
  const World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/search_room.yaml");
  const robots::RobotDescription robot = hrp2();
  SearchParameters p;
  SimulatedSearch simulation(truth, robot, p, backend_factory("embree"));
  robots::BeliefMap& map = simulation.map();
  Episode episode(simulation.planner(), simulation.robot(), map, simulation.evaluator(),
                  EpisodeSettings{.max_views = 5, .max_replans_per_view = 0, .per_plan = Termination(1e9, 10)});
  const EpisodeResult result = episode.run();
  EXPECT_EQ(result.end, EpisodeEnd::timeout);
  EXPECT_EQ(result.steps.size(), 1u);
}

TEST(ObjectSearch, BadParametersAndScenesNameTheField) {
  const World truth = scene_from("vantage_search_bad.yaml", kSmallRoom);
  const robots::RobotDescription robot = hrp2();
  const auto field_of = [&](const SearchParameters& p) -> std::string {
    try {
      SimulatedSearch simulation(truth, robot, p, backend_factory("embree"));
    } catch (const InputError& error) {
      return error.field();
    }
    return "";
  };
  SearchParameters p;
  p.start_x = 0.8;
  p.start_y = 1.5;
  EXPECT_EQ(field_of(p), "");
  SearchParameters q = p;
  q.lambda_mc = -1;  // set in code: the declaration's rule still holds
  EXPECT_EQ(field_of(q), "lambda_mc");
  q = p;
  q.translation_window = 2;
  EXPECT_EQ(field_of(q), "translation_window");
  q = p;
  q.start_x = 9;  // outside the 3 m room
  EXPECT_EQ(field_of(q), "start_x");
  q = p;
  q.target_id = 2;  // the scene has landmark 1 only
  EXPECT_EQ(field_of(q), "target_id");
}

TEST(SimulatedRobot, AWalkThroughUnknownCellsStopsBeforeARealObstacle) {
  // A wall (x 1.5-1.6, y 0.5-1.0) the planner does not know yet. Its footprint blocks the navigation cells whose
  // centres lie within the body radius 0.25 of its cells: along row y = 7 (centre 0.75), cells x = 13 … 17.
  const World truth = scene_from(
      "vantage_walk_stop_room.yaml",
      "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [3, 3, 1.5]}\ndefault: free\nobjects:\n"
      "  - {name: floor, box: {size: [3, 3, 0.05]}, pose: {position: [1.5, 1.5, 0.025]}, label: occupied}\n"
      "  - {name: wall, box: {size: [0.1, 0.5, 1.0]}, pose: {position: [1.55, 0.75, 0.55]}, label: occupied}\n");
  const robots::RobotDescription robot = hrp2();
  const auto renderer = make_evaluator("embree", truth);
  robots::SimulatedStereo stereo(*renderer, robot, 1);
  robots::SimulatedRobot walker(truth, robot, stereo, {0.85, 0.75, 1.4, 0.0, 0.3, 0.0}, 0.1);
  robots::Motion motion;
  motion.head = {2.05, 0.75, 1.4, 0.0, 0.3, 0.0};
  for (int x = 8; x <= 20; ++x) motion.path.push_back({0.1 * x + 0.05, 0.75});
  motion.path_length = 1.2;
  const robots::MotionResult cut = walker.execute(motion);
  EXPECT_FALSE(cut.completed);
  ASSERT_TRUE(cut.blocked.has_value());
  EXPECT_NEAR(cut.blocked->x(), 1.35, 1e-9);  // cell 13, the first the wall's footprint blocks
  // Stopped in cell 12 (centre x 1.25) after 4 steps of 0.1 m, with the planned head.
  EXPECT_NEAR(walker.state().head.x, 1.25, 1e-9);
  EXPECT_NEAR(walker.state().head.y, 0.75, 1e-9);
  EXPECT_NEAR(walker.state().head.tilt, 0.3, 1e-12);
  EXPECT_NEAR(cut.walked, 0.4, 1e-9);
  EXPECT_NEAR(walker.state().walked, 0.4, 1e-9);
  // A free path is walked to its end.
  robots::Motion back;
  back.head = {0.85, 0.75, 1.4, 0.0, 0.3, 0.0};
  for (int x = 12; x >= 8; --x) back.path.push_back({0.1 * x + 0.05, 0.75});
  back.path_length = 0.4;
  EXPECT_TRUE(walker.execute(back).completed);
  EXPECT_NEAR(walker.state().head.x, 0.85, 1e-9);
  EXPECT_NEAR(walker.state().walked, 0.8, 1e-9);
}

TEST(ObjectSearch, TheWayTheRobotCameStaysOpenWhenNoiseBlocksTheCellsAroundIt) {
  // A free 3 x 3 m room (floor occupied) and one stray occupied voxel in the body slice at (2.025, 1.525, 0.525),
  // as stereo noise leaves on a wall beside the robot. Its navigation cell is (20, 15); the body radius 0.25 m
  // (2.5 cells of 0.1 m) blocks every cell within 2.5 cells of it: x 18..22 along row 15, all eight neighbours of
  // (20, 15) among them. A robot standing in (20, 15) then cannot leave by the map alone.
  World belief({0, 0, 0}, 0.05, {60, 60, 30}, Cell::free());
  belief.fill({0, 0, 0}, {60, 60, 1}, Cell::occupied());
  belief.set(*belief.voxel_at({2.025, 1.525, 0.525}), Cell::occupied());
  const robots::RobotDescription robot = hrp2();
  const Eigen::Vector2i here(20, 15), start(5, 15);
  const auto nf_at_start = [&](const robots::NavigationGrid& nav) {
    return robots::navigation_function(nav, here, false)[std::size_t(start.y()) * nav.nx + start.x()];
  };
  const robots::NavigationGrid by_the_map = planning_navigation_map(belief, robot, 0.1, {}, {});
  for (int x = 18; x <= 22; ++x) EXPECT_EQ(by_the_map.at({x, 15}), robots::NavCell::blocked) << "x " << x;
  EXPECT_EQ(by_the_map.at({17, 15}), robots::NavCell::free);
  EXPECT_EQ(nf_at_start(by_the_map), std::numeric_limits<double>::infinity());
  // It walked in along row 15 from x 5 (cell centres 0.55 … 2.05 m): those cells are free whatever the map says,
  // so the way back is open, 15 cells of 0.1 m long.
  std::vector<Eigen::Vector2d> walked;
  for (int x = start.x(); x <= here.x(); ++x) walked.push_back({0.1 * x + 0.05, 1.55});
  const robots::NavigationGrid with_the_walk = planning_navigation_map(belief, robot, 0.1, walked, {});
  EXPECT_EQ(with_the_walk.at(here), robots::NavCell::free);
  EXPECT_EQ(with_the_walk.at({20, 16}), robots::NavCell::blocked);  // off the walk: as the map says
  EXPECT_NEAR(nf_at_start(with_the_walk), 1.5, 1e-9);
  // A cell the safety stop refused stays blocked even where the robot once walked.
  const robots::NavigationGrid refused =
      planning_navigation_map(belief, robot, 0.1, walked, {Eigen::Vector2d(1.05, 1.55)});
  EXPECT_EQ(refused.at({10, 15}), robots::NavCell::blocked);
  EXPECT_EQ(refused.at({11, 15}), robots::NavCell::free);
}

TEST(Hrp2Head, LeftAndRightCamerasSitHalfABaselineEitherSide) {
  const robots::RobotDescription robot = hrp2();
  // Looking north (+y, waist 90°) the right hand points east (+x): the left camera is west of the head.
  const robots::HeadConfiguration c{1.0, 2.0, 1.4, 0.0, 0.0, std::numbers::pi / 2};
  EXPECT_TRUE((robots::left_camera_pose(robot, c).translation() - Eigen::Vector3d(0.928, 2.0, 1.4)).norm() < 1e-9);
  EXPECT_TRUE((robots::right_camera_pose(robot, c).translation() - Eigen::Vector3d(1.072, 2.0, 1.4)).norm() < 1e-9);
  EXPECT_EQ(robots::limit_violation(robot, c), "");
  EXPECT_NE(robots::limit_violation(robot, {0, 0, 1.4, 1.0, 0, 0}), "");  // pan 57° > 45°
}

// The same search on every backend: the same views. embree and reference agree exactly on labels and on the
// volumetric counts of these maps, so every decision matches; the GL backends rasterise (or ray cast in
// float) within the documented GL tolerance, so a choice between two candidates whose ratings lie that close may
// differ there: the first views, before any such tie, must match.
class SearchOnEveryBackend : public ::testing::TestWithParam<std::string> {};

TEST_P(SearchOnEveryBackend, ChoosesTheViewsEmbreeChooses) {
  std::string why;
  if (!evaluator_or_null(GetParam(), World(Eigen::Vector3d::Zero(), 1.0, {1, 1, 1}), {}, why)) VANTAGE_SKIP_UNAVAILABLE() << why;
  const World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/search_room.yaml");
  const robots::RobotDescription robot = hrp2();
  SearchParameters p;
  p.max_views = 4;
  p.seed = 1;
  SimulatedSearch oracle(truth, robot, p, backend_factory("embree"));
  SimulatedSearch other(truth, robot, p, backend_factory(GetParam()));
  const auto expected = records_of(oracle);
  const auto got = records_of(other);
  ASSERT_EQ(got.size(), expected.size());
  const bool exact = GetParam() == "reference" || GetParam() == "embree";
  const std::size_t compared = exact ? expected.size() : 2;  // GL: the first plan's choice
  for (std::size_t v = 0; v < compared; ++v) {
    EXPECT_EQ(got[v].configuration.x, expected[v].configuration.x) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].configuration.y, expected[v].configuration.y) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].configuration.pan, expected[v].configuration.pan) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].configuration.tilt, expected[v].configuration.tilt) << GetParam() << " view " << v + 1;
    EXPECT_EQ(got[v].configuration.waist, expected[v].configuration.waist) << GetParam() << " view " << v + 1;
    if (exact) {
      EXPECT_EQ(got[v].rf, expected[v].rf) << GetParam() << " view " << v + 1;
      EXPECT_EQ(got[v].target_mass, expected[v].target_mass) << GetParam() << " view " << v + 1;
    } else {
      EXPECT_NEAR(got[v].rf, expected[v].rf, 1e-3 * std::max(1.0, std::abs(expected[v].rf))) << GetParam() << " view " << v + 1;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, SearchOnEveryBackend, ::testing::Values("reference", "egl", "egl-compute"),
                         backend_test_name);

}  // namespace
}  // namespace vantage::planners::visibility_map
