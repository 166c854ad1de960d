// The pose conventions of DESIGN.md, checked against directions worked out by hand.
#include "engine/camera.h"
#include "engine/error.h"

#include <gtest/gtest.h>

#include <numbers>

namespace vantage {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Camera, PanTiltZeroLooksAlongXWithImageXToTheRightAndYDown) {
  const Pose pose = pose_from_pan_tilt({1, 2, 3}, 0.0, 0.0);
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_EQ(pose.translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(Camera, PanNinetyLooksAlongYAndPositiveTiltLooksDown) {
  const Pose pan = pose_from_pan_tilt({0, 0, 0}, kPi / 2, 0.0);
  EXPECT_TRUE((pan.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(0, 1, 0)));
  const Pose tilt = pose_from_pan_tilt({0, 0, 0}, 0.0, kPi / 6);
  EXPECT_TRUE((tilt.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(std::sqrt(3) / 2, 0, -0.5)));
  // The image x axis stays horizontal whatever the tilt.
  EXPECT_NEAR((tilt.linear() * Eigen::Vector3d::UnitX()).z(), 0.0, 1e-12);
}

TEST(Camera, RollTurnsTheImageAboutTheOpticalAxis) {
  const Pose pose = pose_from_pan_tilt({0, 0, 0}, 0.0, 0.0, kPi / 2);
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(1, 0, 0)));
  // A quarter turn brings image x onto what was image y (down).
  EXPECT_TRUE((pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-12);
}

TEST(Camera, LookingAtATargetPutsItOnThePrincipalPoint) {
  const Pose pose = pose_looking_at({0.3, -1.0, 1.5}, {2.0, 1.0, 0.2});
  const Eigen::Vector3d p = pose.inverse() * Eigen::Vector3d(2.0, 1.0, 0.2);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_GT(p.z(), 0.0);
}

TEST(Camera, RayDirectionHasUnitDepthThroughThePixelCentre) {
  Camera camera;
  camera.fx = 100;
  camera.fy = 50;
  camera.cx = 10;
  camera.cy = 20;
  EXPECT_EQ(camera.ray_direction(10, 20), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(camera.ray_direction(60, 30), Eigen::Vector3d(0.5, 0.2, 1));
}

TEST(Camera, ValidateNamesTheFieldOutOfItsDomain) {
  Camera camera;
  camera.fx = -1;
  try {
    camera.validate("cam.yaml");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "fx");
    EXPECT_EQ(error.value(), "-1");
    EXPECT_NE(std::string(error.what()).find("cam.yaml"), std::string::npos);
  }
  camera = Camera{};
  camera.width = 0;
  EXPECT_THROW(camera.validate(), InputError);
  camera = Camera{};
  camera.far = camera.near;
  EXPECT_THROW(camera.validate(), InputError);
}

// Issue 19: fx = 1e-30 aborted Embree (a ray direction of 1e32 fails its validity check); the camera is refused up
// front instead. The default camera (160 px wide, cx 79.5) is at the limit |i − cx|/fx = 1e4 for fx = 0.00795.
TEST(Camera, FocalLengthsTheRayCastersCannotRepresentAreRefused) {
  const auto field_of = [](const Camera& camera) {
    try {
      camera.validate("cam.yaml");
    } catch (const InputError& error) {
      return error.field();
    }
    return std::string("(accepted)");
  };
  Camera camera;
  camera.fx = 1e-30;
  EXPECT_EQ(field_of(camera), "fx");
  camera.fx = 79.5 / 1e4 * 1.01;
  EXPECT_EQ(field_of(camera), "(accepted)");
  camera.fx = 79.5 / 1e4 * 0.99;
  EXPECT_EQ(field_of(camera), "fx");
  camera = Camera{};
  camera.fy = 1e7;
  EXPECT_EQ(field_of(camera), "fy");
  camera = Camera{};
  camera.cx = 1e20;  // a principal point far outside the image makes the edge rays as steep
  EXPECT_EQ(field_of(camera), "fx");
}

}  // namespace
}  // namespace vantage

namespace vantage {
namespace {

TEST(InputErrorMessage, ShowsBinaryBytesEscapedOnOneLine) {
  const InputError error("map.bt", 1, "header", std::string("ab\n\x01\xff", 5), "a header line");
  EXPECT_EQ(std::string(error.what()), "map.bt:1: field 'header' value 'ab\\x0a\\x01\\xff': expected a header line");
  EXPECT_EQ(error.value(), std::string("ab\n\x01\xff", 5));  // the raw value stays available to callers
}

}  // namespace
}  // namespace vantage
