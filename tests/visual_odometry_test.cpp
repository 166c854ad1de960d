// Stereo visual odometry on rendered textured pairs of vo_room: a known motion is recovered from the images, a
// textureless wall filling the view makes it fail, and the robot that localises with it reports the estimate and
// builds its frames there.
#include "engine/scene.h"
#include "robots/rendered_stereo.h"
#include "robots/simulated_robot.h"
#include "robots/stereo_matching.h"
#include "robots/visual_odometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace vantage::robots {
namespace {

struct VoRoom {
  World truth = load_scene(std::string(VANTAGE_SOURCE_DIR) + "/assets/scenes/vo_room.yaml");
  RobotDescription rover = load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml");
  std::unique_ptr<Evaluator> renderer = make_evaluator("embree", truth);
  RenderedStereo head{*renderer, truth, rover.stereo, 4};
  HeadConfiguration at(double x, double y, double heading) const {
    return {x, y, rover.camera_heights.front(), 0, rover.tilt_min, heading};
  }
  StereoFrame capture(const HeadConfiguration& c) {
    return head.capture(left_camera_pose(rover, c), right_camera_pose(rover, c));
  }
};

TEST(VisualOdometry, RecoversAKnownMotionFromTheRenderedImages) {
  VoRoom room;
  StereoVisualOdometry odometry(room.rover.stereo);
  // Facing the textured west wall from 3 m; then 6 cm forward and 0.1 rad to the left (one MPC step at the limits).
  const HeadConfiguration a = room.at(3.0, 5.5, std::numbers::pi), b = room.at(2.94, 5.5, std::numbers::pi + 0.1);
  const StereoFrame first = room.capture(a), second = room.capture(b);
  EXPECT_FALSE(odometry.track(first.left_grey, first.right_grey).ok);  // the first frame only detects
  EXPECT_GT(odometry.features().size(), 100u);
  const OdometryStep step = odometry.track(second.left_grey, second.right_grey);
  ASSERT_TRUE(step.ok);
  EXPECT_GT(step.inliers, 100);
  const Pose truth = left_camera_pose(room.rover, a).inverse() * left_camera_pose(room.rover, b);
  EXPECT_LT((step.motion.translation() - truth.translation()).norm(), 0.005);
  const double angle_error = Eigen::AngleAxisd(step.motion.linear().transpose() * truth.linear()).angle();
  EXPECT_LT(angle_error, 0.2 * std::numbers::pi / 180);
}

TEST(VisualOdometry, AnExpectedMotionFindsMoreCornersAndTheImagesStillDecide) {
  // A turn at the limit (0.1 rad in one step) with 6 cm forward, facing the textured south-west corner; the
  // expected motion is off by 2 cm sideways and 0.5°, as a wheel prior might be. Guided, the corners are followed
  // from where that motion puts them; the estimate still comes from the images: it lands within 5 mm of the true
  // motion, which the expected one misses by 2 cm.
  VoRoom room;
  const HeadConfiguration a = room.at(3.0, 3.0, -2.4), b = room.at(2.955, 2.96, -2.3);
  const StereoFrame first = room.capture(a), second = room.capture(b);
  const Pose truth = left_camera_pose(room.rover, a).inverse() * left_camera_pose(room.rover, b);
  const Pose expected = truth * Eigen::Translation3d(0.02, 0, 0) * Eigen::AngleAxisd(0.5 * std::numbers::pi / 180, Eigen::Vector3d::UnitY());

  StereoVisualOdometry unguided(room.rover.stereo), guided(room.rover.stereo);
  unguided.track(first.left_grey, first.right_grey);
  guided.track(first.left_grey, first.right_grey);
  const std::size_t corners = guided.features().size();
  guided.expect_motion(expected);
  const OdometryStep without = unguided.track(second.left_grey, second.right_grey);
  const OdometryStep with = guided.track(second.left_grey, second.right_grey);
  ASSERT_TRUE(with.ok);
  EXPECT_GT(with.tracked, without.tracked);
  EXPECT_GT(with.tracked, int(0.8 * double(corners)));  // most corners stay in view
  EXPECT_LT((with.motion.translation() - truth.translation()).norm(), 0.005);
  const double angle_error = Eigen::AngleAxisd(with.motion.linear().transpose() * truth.linear()).angle();
  EXPECT_LT(angle_error, 0.2 * std::numbers::pi / 180);
}

TEST(VisualOdometry, KeepsCornersAllOverTheImage) {
  // Looking along the room, the far walls have the sharpest corners; the kept ones must still reach into every
  // band of the image, the floor's near rows included.
  VoRoom room;
  StereoVisualOdometry odometry(room.rover.stereo);
  const StereoFrame frame = room.capture(room.at(2.0, 2.0, 0.8));
  odometry.track(frame.left_grey, frame.right_grey);
  int bands[4] = {0, 0, 0, 0};
  for (const TrackedFeature& f : odometry.features()) ++bands[std::clamp(int(f.v * 4 / room.rover.stereo.camera.height), 0, 3)];
  // An even spread would put 125 in each band; the strongest 500 alone left the two lower bands empty.
  for (int band = 0; band < 4; ++band) EXPECT_GT(bands[band], 20) << "band " << band;
  int near = 0;
  for (const TrackedFeature& f : odometry.features()) near += room.rover.stereo.camera.fx * room.rover.stereo.baseline / f.disparity < 2.0;
  EXPECT_GT(near, 40);
}

TEST(VisualOdometry, FailsWhenTheTexturelessWallFillsTheView) {
  VoRoom room;
  StereoVisualOdometry odometry(room.rover.stereo);
  const HeadConfiguration a = room.at(9.2, 5.5, 0.0), b = room.at(9.26, 5.5, 0.05);  // 1.7 m from the plain wall
  const StereoFrame first = room.capture(a), second = room.capture(b);
  odometry.track(first.left_grey, first.right_grey);
  EXPECT_LT(odometry.features().size(), 15u);
  EXPECT_FALSE(odometry.track(second.left_grey, second.right_grey).ok);
}

TEST(VisualOdometry, MeasurableDisparitiesAreTheOnesTheMatcherFindsAndTheOdometryLifts) {
  // A seeded random texture and its copy shifted by a disparity D (the left pixel u is the right pixel u − D): the
  // odometry's matcher (sparse_disparity with the rover's 128 disparities and its block) finds D where
  // measurable_disparities says it can, and nothing just past each of its limits.
  const RobotDescription rover = load_robot(std::string(VANTAGE_SOURCE_DIR) + "/robots/rover.yaml");
  const MeasurableDisparities m = measurable_disparities(rover.stereo);
  const int block = odometry_matching_block(rover.stereo);
  cv::Mat left(64, 400, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(left, cv::RNG::UNIFORM, 0, 256);
  auto found = [&](double shift, float u) {
    // right(x) = left(x + shift), linearly interpolated between pixels for a fractional shift.
    cv::Mat right;
    const cv::Mat move = (cv::Mat_<double>(2, 3) << 1, 0, -shift, 0, 1, 0);
    cv::warpAffine(left, right, move, left.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    const std::vector<float> d =
        sparse_disparity(left, right, {cv::Point2f(u, 32)}, rover.stereo.matching.num_disparities, block);
    return std::isfinite(d[0]) && std::abs(d[0] - shift) < 0.5;
  };
  // The search's last disparity (num_disparities − 1) is refused; the one below is found.
  const int largest = rover.stereo.matching.num_disparities - 2;
  EXPECT_LE(largest, m.max);
  EXPECT_TRUE(found(largest, 300));
  EXPECT_GT(largest + 1, m.max);
  EXPECT_FALSE(found(largest + 1, 300));
  // Between them: a shift of 126.4 has its whole-pixel minimum at 126 (found), one of 126.6 at 127 (refused).
  EXPECT_TRUE(found(largest + 0.4, 300));
  EXPECT_GT(m.max, largest + 0.4);
  EXPECT_FALSE(found(largest + 0.6, 300));
  EXPECT_LT(m.max, largest + 0.6);
  // The right image's window must fit: at D = 40 the nearest left column is D + block/2 + 1.
  const int u_first = 40 + block / 2 + 1;
  EXPECT_TRUE(found(40, float(u_first)));
  EXPECT_GE(u_first - 40, m.right_margin);
  EXPECT_FALSE(found(40, float(u_first - 1)));
  EXPECT_LT(u_first - 1 - 40, m.right_margin);
  // The deepest lifted point: the head's 6 m (the odometry's own limit, 12 m, is deeper), fx·b/6 = 533.3·0.21/6.
  EXPECT_NEAR(m.min, 533.3 * 0.21 / 6.0, 1e-9);
}

TEST(VisualOdometryRobot, ReportsTheEstimateAndBuildsItsFramesThere) {
  VoRoom room;
  const HeadConfiguration start = room.at(3.0, 5.5, std::numbers::pi);
  SimulatedRobot body(room.truth, room.rover, room.head, start, 0.05);
  VisualOdometryRobot robot(body);
  robot.capture();
  Motion forward;
  forward.head = start;
  forward.head.x -= 0.06;
  forward.head.waist += 0.05;
  forward.path = {{start.x, start.y}, {forward.head.x, forward.head.y}};
  robot.execute(forward);
  const StereoFrame frame = robot.capture();
  ASSERT_TRUE(robot.last_step().ok);
  const RobotState believed = robot.state(), truth = robot.body_state();
  EXPECT_NEAR(believed.head.x, truth.head.x, 0.005);
  EXPECT_NEAR(believed.head.y, truth.head.y, 0.005);
  EXPECT_NEAR(believed.head.waist, truth.head.waist, 0.005);
  EXPECT_TRUE(believed.localised);
  EXPECT_TRUE(frame.left_pose.isApprox(believed.left_camera));
  // On the floor: of the estimate only x, y and the heading are kept; the camera's height and its tilt (the
  // optical axis's slope) are exactly those of the camera that really moved.
  EXPECT_NEAR(believed.left_camera.translation().z(), truth.left_camera.translation().z(), 1e-12);
  EXPECT_NEAR(believed.left_camera.linear()(2, 2), truth.left_camera.linear()(2, 2), 1e-12);
  EXPECT_NEAR(believed.left_camera.linear()(2, 0), truth.left_camera.linear()(2, 0), 1e-12);
  EXPECT_FALSE(frame.tracked_features.empty());
  // The frame's points are re-expressed at the estimate: they land near the west wall's face (x = 0.1).
  int on_wall = 0, total = 0;
  for (const Eigen::Vector3d& p : frame.points) {
    if (p.z() < 0.3 || p.z() > 1.3 || std::abs(p.y() - 5.5) > 1.0) continue;
    ++total;
    on_wall += std::abs(p.x() - 0.1) < 0.1;
  }
  ASSERT_GT(total, 100);
  EXPECT_GT(double(on_wall) / total, 0.8);
}

}  // namespace
}  // namespace vantage::robots
