// Stereo sources: TUM trajectories, recordings on disk and video streams standing in for live devices give back
// exactly the pairs, stamps and poses written; bad recordings and stalled devices are one clear error.
#include "engine/error.h"
#include "engine/pose_io.h"
#include "robots/stereo_source.h"
#include "tests/test_folder.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <random>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage::robots {
namespace {

namespace fs = std::filesystem;

using TempDir = TestFolder;

std::vector<StereoImages> random_pairs(int count, cv::Size size, double fps) {
  std::mt19937 rng(3);
  std::vector<StereoImages> pairs;
  for (int k = 0; k < count; ++k) {
    StereoImages images;
    images.left.create(size, CV_8UC1);
    images.right.create(size, CV_8UC1);
    cv::randu(images.left, 0, 256);
    cv::randu(images.right, 0, 256);
    images.stamp = k / fps;
    images.name = std::to_string(k);
    Pose pose = pose_from_pan_tilt({0.1 * k, 1.0, 1.2}, 0.3 * k, 0.1);
    images.left_pose = pose;
    pairs.push_back(images);
  }
  return pairs;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(TumTrajectory, ReadsWhatItWritesAndRefusesBadLines) {
  const StampedPose a{0.5, pose_from_pan_tilt({1, 2, 3}, 0.4, -0.2, 0.1)};
  const StampedPose b{0.75, pose_from_pan_tilt({-1, 0, 2}, 2.0, 0.3)};
  const auto trajectory =
      parse_tum_trajectory("# comment\n" + format_tum_line(a) + "\n\n" + format_tum_line(b) + "\n", "t.tum");
  ASSERT_EQ(trajectory.size(), 2u);
  EXPECT_EQ(trajectory[1].stamp, 0.75);
  EXPECT_TRUE(trajectory[0].pose.isApprox(a.pose, 1e-12));
  EXPECT_TRUE(trajectory[1].pose.isApprox(b.pose, 1e-12));
  // TUM's quaternion order is qx qy qz qw: the identity rotation is "0 0 0 1".
  const auto identity = parse_tum_trajectory("1 0 0 0 0 0 0 1\n", "t.tum");
  EXPECT_TRUE(identity[0].pose.linear().isIdentity(1e-12));
  EXPECT_TRUE(pose_at(trajectory, 0.751, 0.002)->isApprox(b.pose));
  EXPECT_FALSE(pose_at(trajectory, 0.6, 0.01));

  EXPECT_NE(error_of([] { parse_tum_trajectory("1 0 0 0 0 0 1\n", "t.tum"); }).find("t.tum:1:"), std::string::npos);
  EXPECT_NE(error_of([] { parse_tum_trajectory("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "t.tum"); }).find("timestamp"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_tum_trajectory("1 0 0 0 0 0 0 2\n", "t.tum"); }).find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_tum_trajectory("1 0 0 x 0 0 0 1\n", "t.tum"); }).find("tz"), std::string::npos);
  EXPECT_NE(error_of([] { parse_tum_trajectory("# nothing\n", "t.tum"); }).find("at least one"), std::string::npos);
}

TEST(RecordedSource, GivesBackThePairsStampsAndPosesItRecorded) {
  TempDir dir;
  const cv::Size size(64, 48);
  const auto pairs = random_pairs(4, size, 10);
  StereoRecorder recorder((dir / "rec").string());
  for (const StereoImages& images : pairs) recorder.write(images);
  recorder.finish();
  SourceSettings settings;
  settings.image_size = size;
  const auto source = open_recorded_source((dir / "rec").string(), settings);
  ASSERT_EQ(source->size(), 4u);
  for (const StereoImages& expected : pairs) {
    const auto images = source->next();
    ASSERT_TRUE(images);
    EXPECT_TRUE(same_pixels(images->left, expected.left));
    EXPECT_TRUE(same_pixels(images->right, expected.right));
    EXPECT_NEAR(images->stamp, expected.stamp, 1e-9);
    ASSERT_TRUE(images->left_pose);
    EXPECT_TRUE(images->left_pose->isApprox(*expected.left_pose, 1e-12));
  }
  EXPECT_FALSE(source->next());
}

TEST(RecordedSource, PairsByNameWithATrajectoryLinePerPair) {
  TempDir dir;
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  const cv::Mat image(10, 12, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"b", "a"}) {
    cv::imwrite((dir / "left" / (std::string(name) + ".png")).string(), image);
    cv::imwrite((dir / "right" / (std::string(name) + ".png")).string(), image);
  }
  std::ofstream(dir / "trajectory.tum") << "0 1 0 0 0 0 0 1\n1 2 0 0 0 0 0 1\n";
  SourceSettings settings;
  settings.image_size = {12, 10};
  const auto source = open_recorded_source(dir.path().string(), settings);
  const auto first = source->next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->name, "a");  // name order
  EXPECT_DOUBLE_EQ(first->left_pose->translation().x(), 1.0);
  EXPECT_DOUBLE_EQ(source->next()->left_pose->translation().x(), 2.0);
}

TEST(RecordedSource, PosesFromAPoseCsvOneRowPerPair) {
  TempDir dir;
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  const cv::Mat image(10, 12, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"1.5", "0.5"}) {
    cv::imwrite((dir / "left" / (std::string(name) + ".png")).string(), image);
    cv::imwrite((dir / "right" / (std::string(name) + ".png")).string(), image);
  }
  std::ofstream(dir / "trajectory.csv") << "x,y,z,pan_deg,tilt_deg\n1,0,0,0,0\n2,0,0,90,0\n";
  SourceSettings settings;
  settings.image_size = {12, 10};
  const auto source = open_recorded_source(dir.path().string(), settings);
  const auto first = source->next();
  EXPECT_EQ(first->stamp, 0.5);  // stamp order: the first row
  EXPECT_TRUE(first->left_pose->isApprox(pose_from_pan_tilt({1, 0, 0}, 0, 0)));
  EXPECT_TRUE(source->next()->left_pose->isApprox(pose_from_pan_tilt({2, 0, 0}, M_PI / 2, 0), 1e-12));
  std::ofstream(dir / "trajectory.csv") << "x,y,z,pan_deg,tilt_deg\n1,0,0,0,0\n";
  EXPECT_NE(error_of([&] { open_recorded_source(dir.path().string(), settings); }).find("2 poses"), std::string::npos);
}

TEST(RecordedSource, BadRecordingsAreOneClearError) {
  TempDir dir;
  const cv::Mat image(10, 12, CV_8UC1, cv::Scalar(7));
  SourceSettings settings;
  settings.image_size = {12, 10};
  EXPECT_NE(error_of([&] { open_recorded_source((dir / "none").string(), settings); }).find("directory"),
            std::string::npos);
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  cv::imwrite((dir / "left" / "a.png").string(), image);
  cv::imwrite((dir / "right" / "a.png").string(), image);
  cv::imwrite((dir / "left" / "b.png").string(), image);
  const std::string unpaired = error_of([&] { open_recorded_source(dir.path().string(), settings); });
  EXPECT_NE(unpaired.find("b.png"), std::string::npos) << unpaired;
  cv::imwrite((dir / "right" / "b.png").string(), cv::Mat(10, 14, CV_8UC1, cv::Scalar(1)));
  {
    const auto source = open_recorded_source(dir.path().string(), settings);
    source->next();
    const std::string mismatch = error_of([&] { source->next(); });
    EXPECT_NE(mismatch.find("14x10"), std::string::npos) << mismatch;
    EXPECT_NE(mismatch.find("12x10"), std::string::npos) << mismatch;
  }
  std::ofstream(dir / "right" / "b.png", std::ios::binary) << "not a png";
  {
    const auto source = open_recorded_source(dir.path().string(), settings);
    source->next();
    const std::string unreadable = error_of([&] { source->next(); });
    EXPECT_NE(unreadable.find("readable image"), std::string::npos) << unreadable;
  }
  // The calibration's image size differs from the recording's.
  settings.image_size = {640, 480};
  {
    const auto source = open_recorded_source(dir.path().string(), settings);
    const std::string wrong_size = error_of([&] { source->next(); });
    EXPECT_NE(wrong_size.find("640x480"), std::string::npos) << wrong_size;
  }
}

TEST(LiveSource, LosslessVideosPlayBackThePairsWithTheirStamps) {
  TempDir dir;
  const cv::Size size(64, 48);
  const double fps = 10;
  const auto pairs = random_pairs(5, size, fps);
  {
    StereoVideoWriter writer((dir / "l.mkv").string(), (dir / "r.mkv").string(), size, fps);
    for (const StereoImages& images : pairs) writer.write(images);
  }
  std::vector<StampedPose> trajectory;
  for (const StereoImages& images : pairs) trajectory.push_back({images.stamp, *images.left_pose});
  SourceSettings settings;
  settings.image_size = size;
  const auto source = open_live_source((dir / "l.mkv").string() + "," + (dir / "r.mkv").string(), settings, trajectory);
  for (const StereoImages& expected : pairs) {
    const auto images = source->next();
    ASSERT_TRUE(images);
    EXPECT_TRUE(same_pixels(images->left, expected.left));
    EXPECT_TRUE(same_pixels(images->right, expected.right));
    EXPECT_NEAR(images->stamp, expected.stamp, 1e-6);
    EXPECT_TRUE(images->left_pose->isApprox(*expected.left_pose, 1e-12));
  }
  EXPECT_FALSE(source->next());
}

TEST(LiveSource, ASideBySideStreamSplitsIntoHalves) {
  TempDir dir;
  const auto pairs = random_pairs(2, {32, 24}, 5);
  {
    cv::VideoWriter writer((dir / "sbs.mkv").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 5,
                           cv::Size(64, 24), false);
    ASSERT_TRUE(writer.isOpened());
    for (const StereoImages& images : pairs) {
      cv::Mat both;
      cv::hconcat(images.left, images.right, both);
      writer.write(both);
    }
  }
  SourceSettings settings;
  settings.image_size = {32, 24};
  const auto source = open_live_source((dir / "sbs.mkv").string(), settings);
  for (const StereoImages& expected : pairs) {
    const auto images = source->next();
    ASSERT_TRUE(images);
    EXPECT_TRUE(same_pixels(images->left, expected.left));
    EXPECT_TRUE(same_pixels(images->right, expected.right));
  }
  settings.image_size = {40, 24};
  const auto wrong = open_live_source((dir / "sbs.mkv").string(), settings);
  EXPECT_NE(error_of([&] { wrong->next(); }).find("80x24"), std::string::npos);
}

TEST(LiveSource, AStalledDeviceIsNamedAfterTheTimeout) {
  TempDir dir;
  const fs::path fifo = dir / "stalled.mkv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A writer that opens the pipe and never writes: the reader blocks, as on a camera that stopped delivering.
  const pid_t writer = ::fork();
  if (writer == 0) {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    ::sleep(20);
    ::close(fd);
    ::_exit(0);
  }
  SourceSettings settings;
  settings.image_size = {32, 24};
  settings.stall_timeout = std::chrono::milliseconds(500);
  const auto started = std::chrono::steady_clock::now();
  const auto source = open_live_source(fifo.string(), settings);
  const std::string error = error_of([&] { source->next(); });
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_NE(error.find(fifo.string()), std::string::npos) << error;
  EXPECT_NE(error.find("stalled"), std::string::npos) << error;
  EXPECT_LT(waited, 5.0);
  ::kill(writer, SIGKILL);
  ::waitpid(writer, nullptr, 0);
}

TEST(LiveSource, ADeviceThatCannotOpenIsNamed) {
  SourceSettings settings;
  settings.image_size = {32, 24};
  const auto source = open_live_source("/nonexistent/left.mkv,/nonexistent/right.mkv", settings);
  const std::string error = error_of([&] { source->next(); });
  EXPECT_NE(error.find("/nonexistent/left.mkv"), std::string::npos) << error;
  EXPECT_NE(error_of([&] { open_live_source("a.mkv,", settings); }).find("live:LEFT,RIGHT"), std::string::npos);
}

TEST(RecordedSource, StampedPairsPlayInTheOrderOfTheirStampsNotOfTheirNames) {
  TempDir dir;
  const cv::Size size(8, 6);
  StereoRecorder recorder((dir / "rec").string());
  for (const double stamp : {2.0, 10.0, 100.5}) {  // as text: "10.000000" < "100.500000" < "2.000000"
    StereoImages images;
    images.left = cv::Mat(size, CV_8UC1, cv::Scalar(int(stamp)));
    images.right = images.left.clone();
    images.stamp = stamp;
    images.left_pose = Pose(Eigen::Translation3d(stamp, 0, 0));
    recorder.write(images);
  }
  recorder.finish();
  SourceSettings settings;
  settings.image_size = size;
  const auto source = open_recorded_source((dir / "rec").string(), settings);
  for (const double stamp : {2.0, 10.0, 100.5}) {
    const auto images = source->next();
    ASSERT_TRUE(images);
    EXPECT_EQ(images->stamp, stamp);
    EXPECT_EQ(images->left_pose->translation().x(), stamp);
    EXPECT_EQ(images->left.at<std::uint8_t>(0, 0), int(stamp));
  }
}

}  // namespace
}  // namespace vantage::robots
