// End-to-end object search (paper 000) in a small room whose target the head can see from the start area.
#include "engine/scene.h"
#include "planners/visibility_map/object_search.h"
#include "robots/robot_description.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace vantage::planners {
namespace {

TEST(ObjectSearch, FindsAVisibleTargetInASmallRoom) {
  const std::string path = (std::filesystem::temp_directory_path() / "vantage_small_search_room.yaml").string();
  {
    std::ofstream out(path);
    out << "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [3, 3, 1.5]}\ndefault: free\nobjects:\n"
           "  - {name: floor, box: {size: [3, 3, 0.05]}, pose: {position: [1.5, 1.5, 0.025]}, label: occupied}\n"
           "  - {name: target, box: {size: [0.15, 0.15, 0.15]}, pose: {position: [2.425, 1.525, 0.125]},"
           " label: landmark, id: 1}\n";
  }
  const World truth = load_scene(path);
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  SearchParameters p;
  p.start_x = 0.8;
  p.start_y = 1.5;
  p.start_tilt = 0.6;  // the target (1.6 m ahead, 1.3 m below: 39° down) is in the first view
  p.max_views = 10;
  p.seed = 3;
  ObjectSearch search(truth, robot, p);
  const auto records = search.run();
  EXPECT_TRUE(search.found());
  EXPECT_TRUE(search.found_truth());
  EXPECT_LE(records.size(), 10u);
  std::filesystem::remove(path);
}

TEST(ObjectSearch, BoundingFirstChoosesWhatRatingEveryCandidateChooses) {
  // The search room of the issue, six views: rating every candidate with occlusion is the oracle; the
  // branch and bound on the occlusion-free bound must pick the same configuration with the same DP, NI and RF
  // at every view, while rating far fewer candidates exactly.
  const World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/search_room.yaml");
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  SearchParameters p;
  p.max_views = 6;
  p.seed = 2;
  std::vector<ViewRecord> runs[2];
  for (const bool every : {true, false}) {
    p.rate_every_candidate = every;
    ObjectSearch search(truth, robot, p);
    runs[every ? 0 : 1] = search.run();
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

TEST(ObjectSearch, AWalkThroughUnknownCellsStopsBeforeARealObstacle) {
  // A wall (x 1.5-1.6, y 0.5-1.0) the belief does not know yet. Its footprint blocks the navigation cells whose
  // centres lie within the body radius 0.25 of its cells: along row y = 7 (centre 0.75), cells x = 13 … 17.
  const std::string path = (std::filesystem::temp_directory_path() / "vantage_walk_stop_room.yaml").string();
  {
    std::ofstream out(path);
    out << "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [3, 3, 1.5]}\ndefault: free\nobjects:\n"
           "  - {name: floor, box: {size: [3, 3, 0.05]}, pose: {position: [1.5, 1.5, 0.025]}, label: occupied}\n"
           "  - {name: wall, box: {size: [0.1, 0.5, 1.0]}, pose: {position: [1.55, 0.75, 0.55]}, label: occupied}\n"
           "  - {name: target, box: {size: [0.15, 0.15, 0.15]}, pose: {position: [2.425, 1.525, 0.125]},"
           " label: landmark, id: 1}\n";
  }
  const World truth = load_scene(path);
  std::filesystem::remove(path);
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  SearchParameters p;
  p.start_x = 0.85;
  p.start_y = 0.75;
  ObjectSearch search(truth, robot, p);
  Plan plan;
  plan.configuration = {2.05, 0.75, 1.4, 0.0, 0.3, 0.0};
  for (int x = 8; x <= 20; ++x) plan.path.cells.push_back({x, 7});
  plan.path.length = 1.2;
  EXPECT_FALSE(search.execute(plan));  // cut short
  // Stopped in cell 12 (centre x 1.25) after 4 steps of 0.1 m, with the planned head.
  EXPECT_NEAR(search.configuration().x, 1.25, 1e-9);
  EXPECT_NEAR(search.configuration().y, 0.75, 1e-9);
  EXPECT_NEAR(search.configuration().tilt, 0.3, 1e-12);
  EXPECT_NEAR(search.distance(), 0.4, 1e-9);
  // A free path is walked to its end.
  Plan back;
  back.configuration = {0.85, 0.75, 1.4, 0.0, 0.3, 0.0};
  for (int x = 12; x >= 8; --x) back.path.cells.push_back({x, 7});
  back.path.length = 0.4;
  EXPECT_TRUE(search.execute(back));
  EXPECT_NEAR(search.configuration().x, 0.85, 1e-9);
  EXPECT_NEAR(search.distance(), 0.8, 1e-9);
}

TEST(Hrp2Head, LeftAndRightCamerasSitHalfABaselineEitherSide) {
  const robots::RobotDescription robot = robots::load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/hrp2.yaml");
  // Looking north (+y, waist 90°) the right hand points east (+x): the left camera is west of the head.
  const robots::HeadConfiguration c{1.0, 2.0, 1.4, 0.0, 0.0, std::numbers::pi / 2};
  EXPECT_TRUE((robots::left_camera_pose(robot, c).translation() - Eigen::Vector3d(0.928, 2.0, 1.4)).norm() < 1e-9);
  EXPECT_TRUE((robots::right_camera_pose(robot, c).translation() - Eigen::Vector3d(1.072, 2.0, 1.4)).norm() < 1e-9);
  EXPECT_EQ(robots::limit_violation(robot, c), "");
  EXPECT_NE(robots::limit_violation(robot, {0, 0, 1.4, 1.0, 0, 0}), "");  // pan 57° > 45°
}

}  // namespace
}  // namespace vantage::planners
