// The pose conventions of DESIGN.md, checked against directions worked out by hand; distorted cameras' pixel rays
// checked against OpenCV's own lens models (cv::undistortPoints, cv::projectPoints and their cv::fisheye kin).
#include "engine/camera.h"
#include "engine/error.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <numbers>
#include <vector>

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


// A 320x240 camera off-centre, with a lens that bends the image border by several pixels.
Camera distorted_camera(DistortionModel model, const std::array<double, 5>& coefficients) {
  Camera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = 260.0;
  camera.fy = 255.0;
  camera.cx = 163.2;
  camera.cy = 117.9;
  camera.distortion = Distortion(model, coefficients);
  camera.validate("distorted");
  return camera;
}

cv::Matx33d camera_matrix(const Camera& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

// Every 7th pixel of the image and its whole border, centres and the rectangle's outer edges.
std::vector<cv::Point2d> sample_pixels(const Camera& c) {
  std::vector<cv::Point2d> pixels;
  for (int j = 0; j < c.height; j += 7)
    for (int i = 0; i < c.width; i += 7) pixels.emplace_back(i, j);
  for (double u = -0.5; u <= c.width - 0.5; u += 1) pixels.emplace_back(u, -0.5), pixels.emplace_back(u, c.height - 0.5);
  for (double v = -0.5; v <= c.height - 0.5; v += 1) pixels.emplace_back(-0.5, v), pixels.emplace_back(c.width - 0.5, v);
  return pixels;
}

TEST(DistortedCamera, PlumbBobPixelRaysAreWhereCvUndistortPointsPutsThem) {
  const std::array<double, 5> k = {-0.28, 0.09, 0.0012, -0.0009, -0.012};
  const Camera camera = distorted_camera(DistortionModel::plumb_bob, k);
  const std::vector<cv::Point2d> pixels = sample_pixels(camera);
  std::vector<cv::Point2d> normalised;
  // OpenCV iterates a fixed-point scheme; run it to convergence rather than its default 5 steps.
  cv::undistortPoints(pixels, normalised, camera_matrix(camera), std::vector<double>(k.begin(), k.end()),
                      cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-16));
  double worst = 0;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    const Eigen::Vector3d ray = camera.ray_direction(pixels[p].x, pixels[p].y);
    EXPECT_EQ(ray.z(), 1.0);
    worst = std::max({worst, std::abs(ray.x() - normalised[p].x), std::abs(ray.y() - normalised[p].y)});
  }
  // In pixels: 1e-9 of the normalised plane is 2.6e-7 px.
  EXPECT_LT(worst, 1e-9) << "largest difference from cv::undistortPoints";

  // And back through OpenCV's forward model: each ray lands on its own pixel.
  std::vector<cv::Point3d> points;
  for (const auto& pixel : pixels) {
    const Eigen::Vector3d ray = camera.ray_direction(pixel.x, pixel.y);
    points.emplace_back(ray.x(), ray.y(), ray.z());
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(camera),
                    std::vector<double>(k.begin(), k.end()), projected);
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    EXPECT_NEAR(projected[p].x, pixels[p].x, 1e-8) << p;
    EXPECT_NEAR(projected[p].y, pixels[p].y, 1e-8) << p;
    const auto ours = camera.project(Eigen::Vector3d(points[p].x, points[p].y, points[p].z));
    ASSERT_TRUE(ours.has_value());
    EXPECT_NEAR(ours->x(), projected[p].x, 1e-9) << p;
    EXPECT_NEAR(ours->y(), projected[p].y, 1e-9) << p;
  }
}

TEST(DistortedCamera, EquidistantPixelRaysAreWhereCvFisheyeUndistortPointsPutsThem) {
  const std::array<double, 5> k = {0.05, -0.02, 0.004, -0.0006, 0.0};
  Camera camera = distorted_camera(DistortionModel::equidistant, k);
  const std::vector<cv::Point2d> pixels = sample_pixels(camera);
  const std::vector<double> d = {k[0], k[1], k[2], k[3]};
  std::vector<cv::Point2d> normalised;
  // Newton's method to a step below 1e-14 rad (OpenCV marks a point it could not converge as (-1e6, -1e6)).
  cv::fisheye::undistortPoints(pixels, normalised, camera_matrix(camera), d, cv::noArray(), cv::noArray(),
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-14));
  double worst = 0;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    const Eigen::Vector3d ray = camera.ray_direction(pixels[p].x, pixels[p].y);
    worst = std::max({worst, std::abs(ray.x() - normalised[p].x), std::abs(ray.y() - normalised[p].y)});
  }
  EXPECT_LT(worst, 1e-9) << "largest difference from cv::fisheye::undistortPoints";
  std::vector<cv::Point3d> points;
  for (const auto& pixel : pixels) {
    const Eigen::Vector3d ray = camera.ray_direction(pixel.x, pixel.y);
    points.emplace_back(ray.x(), ray.y(), ray.z());
  }
  std::vector<cv::Point2d> projected;
  cv::fisheye::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(camera), d);
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    EXPECT_NEAR(projected[p].x, pixels[p].x, 1e-8) << p;
    EXPECT_NEAR(projected[p].y, pixels[p].y, 1e-8) << p;
  }
}

TEST(DistortedCamera, ALensThatFoldsInsideTheImageIsRefusedAndPointsBeyondItsValidRadiusAreInNoPixel) {
  // Barrel distortion k1 = -0.4: r (1 - 0.4 r²) stops growing at r = 1/sqrt(1.2) = 0.9129, where it reaches
  // 0.6086: with fx = fy = 100 no pixel further than 60.86 px from the principal point can be reached.
  const std::array<double, 5> k = {-0.4, 0, 0, 0, 0};
  const Distortion lens(DistortionModel::plumb_bob, k);
  EXPECT_NEAR(lens.valid_radius(), 1 / std::sqrt(1.2), 1e-12);
  Camera camera;
  camera.fx = camera.fy = 100;
  camera.width = 100, camera.height = 80, camera.cx = 49.5, camera.cy = 39.5;  // corner at 63.6 px: too far
  camera.distortion = lens;
  try {
    camera.validate("wide.yaml");
    ADD_FAILURE() << "accepted a lens that cannot reach the image corners";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "distortion_coefficients");
    EXPECT_EQ(error.value(), "plumb_bob");
  }
  camera.width = 80, camera.height = 60, camera.cx = 39.5, camera.cy = 29.5;  // corner at 50 px: fine
  camera.validate("narrower.yaml");
  // A point at r = 1.5 would land at 1.5 (1 - 0.9) = 0.15 by the formula, inside the image, yet it is beyond
  // the fold: no pixel of this lens sees it.
  EXPECT_FALSE(camera.project({1.5, 0, 1}).has_value());
  EXPECT_TRUE(camera.project({0.5, 0, 1}).has_value());

  Camera bad = camera;
  bad.distortion = Distortion(DistortionModel::plumb_bob, {0, std::nan(""), 0, 0, 0});
  try {
    bad.validate("nan.yaml");
    ADD_FAILURE() << "accepted a NaN coefficient";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "distortion_coefficients[1]");
  }
}

TEST(DistortedCamera, NormalisedBoundsHoldTheBulgingBorderOfABarrelLens) {
  const Camera camera = distorted_camera(DistortionModel::plumb_bob, {-0.28, 0.09, 0.0012, -0.0009, -0.012});
  const NormalisedBounds bounds = normalised_image_bounds(camera);
  // Independently: OpenCV's undistortion of the border, every 1/16 pixel.
  std::vector<cv::Point2d> border;
  for (double u = -0.5; u <= camera.width - 0.5; u += 1.0 / 16) border.emplace_back(u, -0.5), border.emplace_back(u, camera.height - 0.5);
  for (double v = -0.5; v <= camera.height - 0.5; v += 1.0 / 16) border.emplace_back(-0.5, v), border.emplace_back(camera.width - 0.5, v);
  std::vector<cv::Point2d> rays;
  cv::undistortPoints(border, rays, camera_matrix(camera), std::vector<double>{-0.28, 0.09, 0.0012, -0.0009, -0.012},
                      cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-16));
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (const auto& ray : rays) {
    x_min = std::min(x_min, ray.x), x_max = std::max(x_max, ray.x);
    y_min = std::min(y_min, ray.y), y_max = std::max(y_max, ray.y);
  }
  EXPECT_LE(bounds.x_min, x_min);
  EXPECT_GE(bounds.x_max, x_max);
  EXPECT_LE(bounds.y_min, y_min);
  EXPECT_GE(bounds.y_max, y_max);
  // ... and not loosely: within two pixels' worth.
  EXPECT_GT(bounds.x_min, x_min - 2 * 1.5 / camera.fx);
  EXPECT_LT(bounds.x_max, x_max + 2 * 1.5 / camera.fx);
  // The corners bulge out past the pinhole's: barrel distortion widens the field of view.
  EXPECT_LT(x_min, (-0.5 - camera.cx) / camera.fx - 0.05);
}


// Far from the principal point of a large sensor the residual's rounding (a few units in the last place of a
// normalised coordinate near 1.5) is above a millionth of a millionth of a pixel: the inversion stops there and
// the lens is accepted, its corner rays still landing on their pixels through OpenCV's forward model.
TEST(DistortedCamera, ALargeSensorIsInvertedToDoublesRoundingAtItsCorners) {
  const std::vector<double> k = {-0.08, 0.01, 0.0003, -0.0002, 0.0};
  Camera camera;
  camera.width = 12000, camera.height = 9000, camera.fx = camera.fy = 4000, camera.cx = 5999.5, camera.cy = 4499.5;
  camera.distortion = Distortion(DistortionModel::plumb_bob, {k[0], k[1], k[2], k[3], k[4]});
  camera.validate("large.yaml");
  std::vector<cv::Point3d> rays;
  const std::vector<cv::Point2d> corners = {{-0.5, -0.5}, {11999.5, -0.5}, {-0.5, 8999.5}, {11999.5, 8999.5}};
  for (const auto& corner : corners) {
    const Eigen::Vector3d ray = camera.ray_direction(corner.x, corner.y);
    rays.emplace_back(ray.x(), ray.y(), ray.z());
  }
  std::vector<cv::Point2d> projected;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix(camera), k, projected);
  for (std::size_t c = 0; c < corners.size(); ++c) {
    EXPECT_NEAR(projected[c].x, corners[c].x, 1e-6) << c;
    EXPECT_NEAR(projected[c].y, corners[c].y, 1e-6) << c;
  }
}

}  // namespace
}  // namespace vantage
