// Stereo calibration (robots/stereo_calibration.h) on OpenCV's sample chessboard pairs: the accuracy of the
// calibration and of the rectification measured here from the corners themselves, the file round trip, the
// camera `--camera` makes of the file, and each bad input by name.
#include "robots/stereo_calibration.h"

#include "engine/camera_io.h"
#include "engine/error.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

// opencv-doc's sample stereo pairs: left01.jpg ... right14.jpg (no 10), 640x480 grey, 9x6 inner corners.
const std::string kSamples = "/usr/share/doc/opencv-doc/examples/data";
const cv::Size kBoard(9, 6);
// The true size of the samples' squares is not published; any unit gives the same pixels.
constexpr double kSquare = 0.025;

::testing::AssertionResult samples_installed() {
  if (fs::exists(kSamples + "/left01.jpg") && fs::exists(kSamples + "/right14.jpg"))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "OpenCV's sample stereo images are missing from " << kSamples
                                       << ": install opencv-doc (scripts/setup.sh does)";
}

std::vector<std::string> samples(const std::string& side) {
  return expand_glob(kSamples + "/" + side + "[0-9]*.jpg", "test");
}

struct SampleCalibration {
  StereoCalibration calibration;
  StereoBoardCorners corners;
};

// The 13 sample pairs, calibrated once for the whole suite.
const SampleCalibration& sample_calibration() {
  static const SampleCalibration result = [] {
    SampleCalibration sample;
    sample.calibration = calibrate_stereo(samples("left"), samples("right"), kBoard, kSquare, &sample.corners);
    return sample;
  }();
  return result;
}

class TempFolder : public TestFolder {
 public:
  std::string image(const std::string& name, const cv::Mat& pixels) const {
    EXPECT_TRUE(cv::imwrite(file(name), pixels));
    return file(name);
  }
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

TEST(StereoCalibration, SamplePairsCalibrateBelowHalfAPixel) {
  ASSERT_TRUE(samples_installed());
  const StereoCalibration& calibration = sample_calibration().calibration;
  ASSERT_EQ(calibration.pair_names.size(), 13u);
  EXPECT_TRUE(calibration.skipped_pair_names.empty());
  EXPECT_EQ(calibration.pair_names[0], "left01.jpg + right01.jpg");
  EXPECT_LT(calibration.rms, 0.6);
  EXPECT_GT(calibration.rms, 0.0);
  ASSERT_EQ(calibration.pair_errors.size(), 13u);
  for (double error : calibration.pair_errors) {
    EXPECT_GT(error, 0.0);
    EXPECT_LT(error, 2.0);
  }
  EXPECT_EQ(calibration.left.width, 640);
  EXPECT_EQ(calibration.left.height, 480);
  EXPECT_EQ(calibration.left.distortion_model, "plumb_bob");
  EXPECT_EQ(calibration.left.D.size(), 5u);
}

TEST(StereoCalibration, RectifiedCornersShareTheirRow) {
  ASSERT_TRUE(samples_installed());
  const SampleCalibration& sample = sample_calibration();
  const StereoCalibration& calibration = sample.calibration;
  ASSERT_EQ(sample.corners.left.size(), 13u);
  ASSERT_EQ(sample.corners.right.size(), 13u);
  // Each corner through its camera's undistortion, rectifying rotation and new projection, straight from OpenCV.
  std::vector<double> vertical;
  for (std::size_t pair = 0; pair < sample.corners.left.size(); ++pair) {
    std::vector<cv::Point2f> left, right;
    cv::undistortPoints(sample.corners.left[pair], left, cv::Mat(calibration.left.K), cv::Mat(calibration.left.D),
                        cv::Mat(calibration.left.R), cv::Mat(calibration.left.P));
    cv::undistortPoints(sample.corners.right[pair], right, cv::Mat(calibration.right.K),
                        cv::Mat(calibration.right.D), cv::Mat(calibration.right.R), cv::Mat(calibration.right.P));
    ASSERT_EQ(left.size(), std::size_t(kBoard.area()));
    ASSERT_EQ(right.size(), left.size());
    for (std::size_t corner = 0; corner < left.size(); ++corner) {
      vertical.push_back(std::abs(left[corner].y - right[corner].y));
      // The right camera sees every corner further left: positive disparity.
      EXPECT_GT(left[corner].x - right[corner].x, 0.0f);
    }
  }
  EXPECT_LT(median(vertical), 0.5);
  // The library's own figure agrees.
  const std::vector<double> library = rectified_vertical_disparities(calibration, sample.corners);
  ASSERT_EQ(library.size(), vertical.size());
  EXPECT_NEAR(median(library), median(vertical), 1e-6);
}

TEST(StereoCalibration, BaselineHasThePlausibleSignAndSize) {
  ASSERT_TRUE(samples_installed());
  const StereoCalibration& calibration = sample_calibration().calibration;
  const double length = cv::norm(calibration.T);
  EXPECT_GT(length, 0.0);
  // The right camera stands to the right: the left camera's centre is at negative x in the right camera's frame.
  EXPECT_LT(calibration.T[0], 0.0);
  EXPECT_LT(calibration.right.P(0, 3), 0.0);
  EXPECT_EQ(calibration.left.P(0, 3), 0.0);
  // Rectification only turns the cameras, so the rectified baseline is |T|; a few squares for a desk-top rig.
  EXPECT_NEAR(rectified_baseline(calibration), length, 1e-9 * length);
  EXPECT_GT(length / kSquare, 1.0);
  EXPECT_LT(length / kSquare, 20.0);
  // CALIB_ZERO_DISPARITY: one principal point for both rectified cameras.
  EXPECT_EQ(calibration.left.P(0, 2), calibration.right.P(0, 2));
  EXPECT_EQ(calibration.left.P(1, 2), calibration.right.P(1, 2));
}

TEST(StereoCalibration, WrittenFileLoadsBackEqual) {
  ASSERT_TRUE(samples_installed());
  TempFolder folder;
  StereoCalibration calibration = sample_calibration().calibration;
  // Names that need quoting in YAML, and a skipped pair.
  calibration.pair_names[1] = "odd: \"name\", [with] {brackets} #1 \\ end";
  calibration.skipped_pair_names = {"left99.jpg + right99.jpg"};
  calibration.skipped_pair_reasons = {"board 9x6 not found in the right image"};
  calibration.right.D[4] = 1.0 / 3.0;
  const std::string path = folder.file("stereo.yaml");
  write_stereo_calibration(path, calibration);
  const StereoCalibration loaded = load_stereo_calibration(path);
  for (const auto& [a, b] :
       {std::pair{&calibration.left, &loaded.left}, std::pair{&calibration.right, &loaded.right}}) {
    EXPECT_EQ(a->width, b->width);
    EXPECT_EQ(a->height, b->height);
    EXPECT_EQ(a->K, b->K);
    EXPECT_EQ(a->distortion_model, b->distortion_model);
    EXPECT_EQ(a->D, b->D);
    EXPECT_EQ(a->R, b->R);
    EXPECT_EQ(a->P, b->P);
  }
  EXPECT_EQ(calibration.R, loaded.R);
  EXPECT_EQ(calibration.T, loaded.T);
  EXPECT_EQ(calibration.rms, loaded.rms);
  EXPECT_EQ(calibration.pair_names, loaded.pair_names);
  EXPECT_EQ(calibration.pair_errors, loaded.pair_errors);
  EXPECT_EQ(calibration.skipped_pair_names, loaded.skipped_pair_names);
  EXPECT_EQ(calibration.skipped_pair_reasons, loaded.skipped_pair_reasons);
  // Written whole: nothing but the file in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(fs::path(path).parent_path()), fs::directory_iterator()), 1);
}

TEST(StereoCalibration, CameraFileGivesTheRectifiedLeftCamera) {
  ASSERT_TRUE(samples_installed());
  TempFolder folder;
  const StereoCalibration& calibration = sample_calibration().calibration;
  const std::string path = folder.file("stereo.yaml");
  write_stereo_calibration(path, calibration);
  const Camera expected = rectified_camera(calibration);
  EXPECT_EQ(expected.fx, calibration.left.P(0, 0));
  EXPECT_EQ(expected.cy, calibration.left.P(1, 2));
  const Camera camera = load_camera(path);
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  EXPECT_EQ(camera.fx, expected.fx);
  EXPECT_EQ(camera.fy, expected.fy);
  EXPECT_EQ(camera.cx, expected.cx);
  EXPECT_EQ(camera.cy, expected.cy);
  // Not K: the rectified camera is a different pinhole (alpha 0 zooms in on the valid pixels).
  EXPECT_NE(camera.fx, calibration.left.K(0, 0));
  EXPECT_EQ(camera.near, Camera{}.near);

  // A vantage block at the top of the file sets the rendering ranges; inside a camera block it is refused.
  std::ifstream stream(path);
  const std::string text((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  EXPECT_EQ(load_camera(folder.write("ranges.yaml", text + "vantage: {near: 0.2, max_range: 4}\n")).near, 0.2);
  const std::string nested = folder.write(
      "nested.yaml", std::string(text).insert(text.find("\nright:") + 1, "  vantage: {near: 0.2}\n"));
  const InputError error = expect_input_error([&] { load_camera(nested); });
  EXPECT_EQ(error.field(), "left.vantage");
  EXPECT_EQ(error.file(), nested);
}

TEST(StereoCalibration, RectifierKeepsTheSizeAndRefusesAnother) {
  ASSERT_TRUE(samples_installed());
  const StereoCalibration& calibration = sample_calibration().calibration;
  const StereoRectifier rectifier(calibration);
  const cv::Mat left = cv::imread(kSamples + "/left01.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(kSamples + "/right01.jpg", cv::IMREAD_GRAYSCALE);
  cv::Mat left_out, right_out;
  rectifier.rectify(left, right, left_out, right_out);
  EXPECT_EQ(left_out.size(), left.size());
  EXPECT_EQ(right_out.size(), right.size());
  // alpha 0 keeps valid pixels only: white images stay white to the edges, without the black border that
  // undistortion opens up.
  const cv::Mat white(left.size(), CV_8UC1, cv::Scalar(255));
  cv::Mat white_left, white_right;
  rectifier.rectify(white, white, white_left, white_right);
  EXPECT_EQ(cv::countNonZero(white_left < 128), 0);
  EXPECT_EQ(cv::countNonZero(white_right < 128), 0);

  cv::Mat small;
  cv::resize(right, small, cv::Size(320, 240));
  const InputError error = expect_input_error([&] { rectifier.rectify(left, small, left_out, right_out); });
  EXPECT_EQ(error.field(), "right image");
  EXPECT_EQ(error.value(), "320x240");
  EXPECT_NE(error.expected().find("640x480"), std::string::npos) << error.what();
}

TEST(StereoCalibration, PairsWithTheBoardInOneImageAreSkippedAndReported) {
  ASSERT_TRUE(samples_installed());
  TempFolder folder;
  std::vector<std::string> left = samples("left"), right = samples("right");
  left.resize(4);
  right.resize(4);
  right[2] = folder.image("blank.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
  const StereoCalibration calibration = calibrate_stereo(left, right, kBoard, kSquare);
  EXPECT_EQ(calibration.pair_names.size(), 3u);
  ASSERT_EQ(calibration.skipped_pair_names.size(), 1u);
  EXPECT_EQ(calibration.skipped_pair_names[0], "left03.jpg + blank.png");
  EXPECT_EQ(calibration.skipped_pair_reasons[0], "board 9x6 not found in the right image");
}

TEST(StereoCalibration, BadInputsAreNamed) {
  ASSERT_TRUE(samples_installed());
  TempFolder folder;
  const std::vector<std::string> left = samples("left"), right = samples("right");
  ASSERT_EQ(left.size(), 13u);
  const std::vector<std::string> three_left(left.begin(), left.begin() + 3);
  const std::vector<std::string> three_right(right.begin(), right.begin() + 3);

  InputError error = expect_input_error([&] { expand_glob(folder.file("none*.jpg"), "--left"); });
  EXPECT_EQ(error.file(), "--left");
  EXPECT_EQ(error.field(), "glob");
  EXPECT_EQ(error.value(), folder.file("none*.jpg"));

  error = expect_input_error([&] { calibrate_stereo(three_left, {right[0], right[1]}, kBoard, kSquare); });
  EXPECT_EQ(error.field(), "right images");
  EXPECT_EQ(error.value(), "2 images");

  const std::string garbage = folder.write("garbage.jpg", "this is not a JPEG");
  error = expect_input_error([&] { calibrate_stereo(three_left, {right[0], garbage, right[2]}, kBoard, kSquare); });
  EXPECT_EQ(error.file(), garbage);
  EXPECT_EQ(error.field(), "image");

  cv::Mat small;
  cv::resize(cv::imread(right[1], cv::IMREAD_GRAYSCALE), small, cv::Size(320, 240));
  const std::string resized = folder.image("right_small.png", small);
  error = expect_input_error([&] { calibrate_stereo(three_left, {right[0], resized, right[2]}, kBoard, kSquare); });
  EXPECT_EQ(error.file(), resized);
  EXPECT_EQ(error.field(), "image size");
  EXPECT_EQ(error.value(), "320x240");

  const std::string blank = folder.image("blank.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(200)));
  error = expect_input_error([&] { calibrate_stereo({blank, blank, blank}, {blank, blank, blank}, kBoard, kSquare); });
  EXPECT_EQ(error.field(), "board");
  EXPECT_EQ(error.value(), "9x6");
  error = expect_input_error([&] { calibrate_stereo(three_left, three_right, cv::Size(7, 5), kSquare); });
  EXPECT_EQ(error.field(), "board");
  EXPECT_EQ(error.value(), "7x5");

  error = expect_input_error([&] {
    calibrate_stereo({left[0], left[1]}, {right[0], right[1]}, kBoard, kSquare);
  });
  EXPECT_EQ(error.field(), "pairs");
  EXPECT_EQ(error.value(), "2 usable");

  EXPECT_EQ(expect_input_error([&] { calibrate_stereo(three_left, three_right, kBoard, 0.0); }).field(), "square");
  EXPECT_EQ(expect_input_error([&] { calibrate_stereo(three_left, three_right, cv::Size(1, 6), kSquare); }).field(),
            "board");
  EXPECT_EQ(expect_input_error([&] { calibrate_stereo({}, {}, kBoard, kSquare); }).field(), "left images");
}

}  // namespace
}  // namespace vantage::robots
