// Disparity matching against independent truths: Middlebury's Aloe pair with its ground-truth disparity (shipped
// by Debian's opencv-doc), a random texture shifted by a known number of pixels, and triangulation worked out by
// hand; plus the robot file's `stereo.matching:` block.
#include "engine/error.h"
#include "robots/robot_description.h"
#include "robots/stereo_calibration.h"
#include "robots/stereo_matching.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

const fs::path kSampleData = "/usr/share/doc/opencv-doc/examples/data";

struct AloeScore {
  double density = 0;     // matched share of the pixels with a ground truth
  double bad_share = 0;   // share of the matched ones more than 2 px off
  std::size_t truth_pixels = 0;
};

// aloeGT.png is Middlebury's disparity of the left view for these full-size (1282 × 1110) images, one grey level per
// pixel of disparity (its values run 45 … 211 where known), 0 where the truth is unknown: those pixels are left out.
AloeScore score_aloe(const StereoMatching& matching) {
  const cv::Mat left = cv::imread((kSampleData / "aloeL.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread((kSampleData / "aloeR.jpg").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::imread((kSampleData / "aloeGT.png").string(), cv::IMREAD_UNCHANGED);
  if (left.empty() || right.empty() || truth.empty())
    ADD_FAILURE() << "the Aloe pair is missing from " << kSampleData << ": install opencv-doc (scripts/setup.sh does)";
  if (left.empty() || right.empty() || truth.empty()) return {};
  EXPECT_EQ(truth.type(), CV_8UC1);
  const cv::Mat disparity = match_disparity(left, right, matching);
  AloeScore score;
  std::size_t matched = 0, bad = 0;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u) {
      const int expected = truth.at<std::uint8_t>(v, u);
      if (expected == 0) continue;
      ++score.truth_pixels;
      const float found = disparity.at<float>(v, u);
      if (std::isnan(found)) continue;
      ++matched;
      bad += std::abs(found - float(expected)) > 2.0f;
    }
  score.density = double(matched) / double(score.truth_pixels);
  score.bad_share = double(bad) / double(std::max<std::size_t>(matched, 1));
  return score;
}

TEST(StereoMatching, AloeIsDenseAndAccurateWithTheDefaults) {
  StereoMatching matching;
  matching.num_disparities = 256;  // the truth reaches 211 px
  const AloeScore score = score_aloe(matching);
  RecordProperty("density", std::to_string(score.density));
  RecordProperty("bad_share", std::to_string(score.bad_share));
  EXPECT_GT(score.truth_pixels, 1'000'000u);
  EXPECT_GE(score.density, 0.70);
  EXPECT_LE(score.bad_share, 0.06);
}

TEST(StereoMatching, AloeWithTheMirroredLeftRightCheckStaysDenseAndIsCleaner) {
  StereoMatching matching;
  matching.num_disparities = 256;
  const AloeScore plain = score_aloe(matching);
  matching.left_right_tolerance_px = 1.0;
  const AloeScore checked = score_aloe(matching);
  RecordProperty("checked_density", std::to_string(checked.density));
  RecordProperty("checked_bad_share", std::to_string(checked.bad_share));
  EXPECT_GE(checked.density, 0.70);
  EXPECT_LT(checked.density, plain.density);  // the check only removes matches
  EXPECT_LE(checked.bad_share, plain.bad_share);
}

// A random texture and the same texture shifted left by `shift` pixels: a fronto-parallel plane at disparity
// `shift` everywhere the shifted image has content.
std::pair<cv::Mat, cv::Mat> shifted_pair(int shift) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> grey(0, 255);
  cv::Mat texture(120, 200 + shift, CV_8UC1);
  // 2 × 2 blocks: texture coarser than one pixel, as a camera sees it.
  for (int v = 0; v < texture.rows; v += 2)
    for (int u = 0; u < texture.cols; u += 2) {
      const auto value = std::uint8_t(grey(rng));
      for (int dv = 0; dv < 2 && v + dv < texture.rows; ++dv)
        for (int du = 0; du < 2 && u + du < texture.cols; ++du) texture.at<std::uint8_t>(v + dv, u + du) = value;
    }
  // Left pixel u shows texture column u; right pixel u shows column u + shift: the left pixel's match is u − shift.
  const cv::Mat left = texture(cv::Rect(0, 0, 200, 120)).clone();
  const cv::Mat right = texture(cv::Rect(shift, 0, 200, 120)).clone();
  return {left, right};
}

TEST(StereoMatching, AKnownShiftIsFoundToASixteenthOfAPixel) {
  const auto [left, right] = shifted_pair(12);
  for (const double tolerance : {0.0, 1.0}) {
    StereoMatching matching;
    matching.num_disparities = 32;
    matching.left_right_tolerance_px = tolerance;
    const cv::Mat disparity = match_disparity(left, right, matching);
    std::size_t matched = 0, exact = 0;
    // Away from the borders (block half-width) every pixel from column `shift` on has its match in the right image.
    for (int v = 4; v < 116; ++v)
      for (int u = 16; u < 196; ++u) {
        const float d = disparity.at<float>(v, u);
        if (std::isnan(d)) continue;
        ++matched;
        exact += std::abs(d - 12.0f) <= 1.0f / 16.0f;
      }
    const double inner = 112.0 * 180.0;
    EXPECT_GT(double(matched) / inner, 0.95) << "left-right tolerance " << tolerance;
    EXPECT_GT(double(exact) / double(matched), 0.98) << "left-right tolerance " << tolerance;
  }
}

StereoHead small_head() {
  StereoHead head;
  head.camera.width = 4;
  head.camera.height = 2;
  head.camera.fx = head.camera.fy = 100;
  head.camera.cx = 1.5;
  head.camera.cy = 0.5;
  head.baseline = 0.2;  // f·b = 20 px·m
  head.min_depth = 0.5;
  head.max_depth = 4.0;
  return head;
}

TEST(StereoMatching, DisparitiesTriangulateToFocalTimesBaselineOverDisparity) {
  const StereoHead head = small_head();
  cv::Mat disparity(2, 4, CV_32F, cv::Scalar(std::nanf("")));
  disparity.at<float>(0, 0) = 10.0f;  // z = 20/10 = 2 m
  disparity.at<float>(1, 3) = 8.0f;   // z = 2.5 m
  disparity.at<float>(0, 1) = 50.0f;  // z = 0.4 m: nearer than min_depth, dropped
  disparity.at<float>(1, 0) = 4.0f;   // z = 5 m: beyond max_depth, a free ray
  Pose left_pose = Pose::Identity();
  left_pose.translation() = Eigen::Vector3d(1, 2, 3);
  const StereoFrame frame = frame_from_disparity(disparity, head, left_pose);
  ASSERT_EQ(frame.points.size(), 2u);
  // Pixel (0, 0): ray ((0 − 1.5)/100, (0 − 0.5)/100, 1) · 2 m.
  EXPECT_TRUE(frame.points[0].isApprox(Eigen::Vector3d(1 - 0.03, 2 - 0.01, 3 + 2), 1e-9));
  // Pixel (3, 1): ((3 − 1.5)/100, (1 − 0.5)/100, 1) · 2.5 m.
  EXPECT_TRUE(frame.points[1].isApprox(Eigen::Vector3d(1 + 0.0375, 2 + 0.0125, 3 + 2.5), 1e-9));
  ASSERT_EQ(frame.free_directions.size(), 1u);
  EXPECT_TRUE(frame.free_directions[0].isApprox(Eigen::Vector3d(-0.015, 0.005, 1).normalized(), 1e-9));
  EXPECT_EQ(frame.point_landmarks, (std::vector<std::uint16_t>{0, 0}));
}

fs::path robot_with_matching(const std::string& matching_block) {
  std::ifstream original(fs::path(VANTAGE_SOURCE_DIR) / "robots/hrp2.yaml");
  std::stringstream text;
  text << original.rdbuf();
  std::string yaml = text.str();
  // The block given stands in for hrp2's own matching line.
  const std::string anchor = "  matching: {num_disparities: 272}";
  const auto at = yaml.find(anchor);
  EXPECT_NE(at, std::string::npos);
  const auto line_end = yaml.find('\n', at);
  yaml.replace(at, line_end + 1 - at, matching_block);
  const fs::path path = fs::temp_directory_path() / ("vantage_matching_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << yaml;
  return path;
}

TEST(StereoMatching, TheRobotFileSetsTheMatcher) {
  const fs::path path = robot_with_matching(
      "  simulation: rendered_images\n  matching: {num_disparities: 288, block_size: 7, mode: sgbm, "
      "left_right_tolerance_px: 1.5}\n");
  const RobotDescription robot = load_robot(path.string());
  EXPECT_EQ(robot.stereo.simulation, StereoSimulation::rendered_images);
  EXPECT_EQ(robot.stereo.matching.num_disparities, 288);
  EXPECT_EQ(robot.stereo.matching.block_size, 7);
  EXPECT_EQ(robot.stereo.matching.mode, StereoMatching::Mode::sgbm);
  EXPECT_EQ(robot.stereo.matching.left_right_tolerance_px, 1.5);
  EXPECT_EQ(robot.stereo.matching.uniqueness_ratio, StereoMatching{}.uniqueness_ratio);
  fs::remove(path);
}

TEST(StereoMatching, BadMatcherParametersNameTheirLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"  matching: {num_disparities: 100}\n", "stereo.matching.num_disparities"},
      {"  matching: {block_size: 4}\n", "stereo.matching.block_size"},
      {"  matching: {p1: 500, p2: 100}\n", "stereo.matching.p2"},
      {"  matching: {mode: fast}\n", "stereo.matching.mode"},
      {"  matching: {speed: 3}\n", "speed"},
      {"  simulation: magic\n  matching: {num_disparities: 272}\n", "stereo.simulation"},
      // f·b / min_depth = 540 · 0.144 / 0.3 = 259.2 px (rounded up, 260): 256 disparities do not reach min_depth.
      {"  matching: {num_disparities: 256}\n", "= 260 px"},
  };
  for (const auto& [block, field] : cases) {
    const fs::path path = robot_with_matching(block);
    try {
      load_robot(path.string());
      ADD_FAILURE() << "accepted " << block;
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
      EXPECT_GT(error.line(), 0) << error.what();
    }
    fs::remove(path);
  }
}

TEST(RobotFiles, TheShippedRobotsLoadWithTheirCameraFilesAndFixedJoints) {
  const fs::path robots = fs::path(VANTAGE_SOURCE_DIR) / "robots";
  const RobotDescription rover = load_robot((robots / "rover.yaml").string());
  EXPECT_EQ(rover.stereo.camera.width, 640);
  EXPECT_EQ(rover.stereo.camera.fx, 533.3);  // from assets/cameras/rover_stereo.yaml
  EXPECT_EQ(rover.stereo.baseline, 0.21);
  EXPECT_TRUE(rover.stereo.calibration_file.empty());  // a camera_info: rectified already
  EXPECT_EQ(rover.pan_min, rover.pan_max);              // the rig cannot pan
  EXPECT_NEAR(rover.tilt_min, 10 * M_PI / 180, 1e-12);
  EXPECT_EQ(rover.stereo.matching.num_disparities, 128);
  EXPECT_GE(rover.stereo.matching.num_disparities, rover.stereo.camera.fx * rover.stereo.baseline / rover.stereo.min_depth);
  ASSERT_TRUE(rover.depth_sensor);
  EXPECT_EQ(rover.depth_sensor->max_range, 2.5);
  EXPECT_EQ(rover.depth_sensor->camera.far, 2.5);
  const RobotDescription pr2 = load_robot((robots / "pr2.yaml").string());
  EXPECT_EQ(pr2.stereo.camera.fx, 772.5);
  EXPECT_NEAR(pr2.pan_max, 168 * M_PI / 180, 1e-12);
  ASSERT_TRUE(pr2.depth_sensor);
  const RobotDescription hrp2 = load_robot((robots / "hrp2.yaml").string());
  EXPECT_EQ(hrp2.stereo.matching.num_disparities, 272);
}

TEST(RobotFiles, AStereoCalibrationFileGivesTheCamerasAndTheBaseline) {
  const fs::path dir = fs::temp_directory_path() / ("vantage_robot_calibration_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // A rectified pair 0.12 m apart: P_right[0,3] = −fx·b.
  StereoCalibration calibration;
  for (CameraInfo* side : {&calibration.left, &calibration.right}) {
    side->width = 320;
    side->height = 240;
    side->K = cv::Matx33d(300, 0, 159.5, 0, 300, 119.5, 0, 0, 1);
    side->distortion_model = "plumb_bob";
    side->D = {0.1, -0.05, 0, 0, 0};
    side->R = cv::Matx33d::eye();
    side->P = cv::Matx34d(310, 0, 160, 0, 0, 310, 120, 0, 0, 0, 1, 0);
  }
  calibration.right.P(0, 3) = -310 * 0.12;
  calibration.R = cv::Matx33d::eye();
  calibration.T = cv::Vec3d(-0.12, 0, 0);
  calibration.rms = 0.3;
  write_stereo_calibration((dir / "head.yaml").string(), calibration);
  std::ofstream(dir / "robot.yaml") << "name: calibrated\nstereo:\n  camera: head.yaml\n  min_depth: 0.5\n"
                                       "  max_depth: 4\n  disparity_noise_px: 0.3\n"
                                       "head:\n  pan_limits_deg: [0, 0]\n  tilt_limits_deg: [0, 0]\n"
                                       "  waist_limits_deg: [-180, 180]\n  camera_heights: [1]\n"
                                       "body:\n  radius: 0.2\n  height: 1\nrecognition:\n  min_range: 0.5\n"
                                       "  max_range: 2\n";
  const RobotDescription robot = load_robot((dir / "robot.yaml").string());
  EXPECT_EQ(robot.stereo.camera.fx, 310);  // the rectified P, not K
  EXPECT_EQ(robot.stereo.camera.cx, 160);
  EXPECT_NEAR(robot.stereo.baseline, 0.12, 1e-12);
  EXPECT_EQ(robot.stereo.calibration_file, (dir / "head.yaml").string());
  // f·b / min_depth = 74.4 px: the derived search range is the next multiple of 16.
  EXPECT_EQ(robot.stereo.matching.num_disparities, 80);
  // A baseline beside a calibration file that has one is refused.
  std::ofstream(dir / "both.yaml") << "name: both\nstereo:\n  camera: head.yaml\n  baseline: 0.1\n  min_depth: 0.5\n"
                                      "  max_depth: 4\n  disparity_noise_px: 0.3\n"
                                      "head:\n  pan_limits_deg: [0, 0]\n  tilt_limits_deg: [0, 0]\n"
                                      "  waist_limits_deg: [-180, 180]\n  camera_heights: [1]\n"
                                      "body:\n  radius: 0.2\n  height: 1\nrecognition:\n  min_range: 0.5\n"
                                      "  max_range: 2\n";
  EXPECT_THROW(load_robot((dir / "both.yaml").string()), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage::robots
