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
