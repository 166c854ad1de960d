// Where stereo image pairs come from: a recording on disk, live capture devices (or video files standing in for
// them), or the simulated head rendering the ground truth. Every source hands out rectified 8-bit grey pairs with a
// timestamp and, where it knows one, the left camera's pose; robots/stereo_matching.h turns a pair into points.
//
//   recorded:DIR   DIR/left/NAME.png|jpg and DIR/right/NAME.png|jpg (pairs by equal NAME or, when every NAME is a
//                  number of seconds, by nearest timestamp within the tolerance); optional DIR/trajectory.tum (the
//                  left camera's poses, engine/pose_io.h) looked up by timestamp or, for non-numeric names, one line
//                  per pair in name order, or DIR/trajectory.csv (Vantage's pose CSV, one row per pair in the order
//                  they play); optional DIR/stereo.yaml (a `vantage calibrate` file): the pairs are raw
//                  and rectified with it, else they are taken as rectified by the robot's head.
//   live:L,R       two cv::VideoCapture devices (an integer is a camera index, anything else a file or stream
//                  URL that FFmpeg opens), both asked for a frame at once and paired by timestamp within the
//                  tolerance: a file's or stream's own, or a camera driver's; for a camera that gives none, the
//                  seconds since the source opened;
//   live:S         one side-by-side stream (left half, right half).
//   sim:SCENE      the ground truth rendered with its procedural texture along a trajectory (cli/map_command.cpp).
#pragma once

#include "engine/camera.h"
#include "engine/pose_io.h"

#include <opencv2/core.hpp>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vantage::robots {

struct StereoImages {
  cv::Mat left, right;  // 8-bit grey, rectified, the head camera's size
  double stamp = 0;     // s
  std::string name;     // for messages and --images file names
  std::optional<Pose> left_pose;
};

class StereoSource {
 public:
  virtual ~StereoSource() = default;
  // The next pair, or nullopt at the end of a finite stream. Throws InputError naming the source for unreadable
  // or mismatched images and for a device that stalls.
  virtual std::optional<StereoImages> next() = 0;
  // How many pairs the stream holds, when that is known up front (progress lines).
  virtual std::optional<std::size_t> size() const { return std::nullopt; }
};

struct SourceSettings {
  cv::Size image_size;  // the head camera's; every pair must have it (after rectification)
  // Two stamps closer than this belong to one pair or one trajectory pose.
  double sync_tolerance_s = 0.005;
  // A device that delivers no frame for this long has stalled.
  std::chrono::milliseconds stall_timeout{3000};
};

// `spec` is what follows "recorded:". Throws InputError for a missing directory, no image pairs, a left image
// without its right partner, and a trajectory without a pose for a pair.
std::unique_ptr<StereoSource> open_recorded_source(const std::string& directory, const SourceSettings& settings);
// `spec` is what follows "live:". `trajectory` (optional) gives the left camera's pose by stamp.
std::unique_ptr<StereoSource> open_live_source(const std::string& spec, const SourceSettings& settings,
                                               std::optional<std::vector<StampedPose>> trajectory = std::nullopt);

// Writes pairs as a recording that open_recorded_source reads back (DIR/left, DIR/right, DIR/trajectory.tum):
// PNG, so that the pixels are kept exactly.
class StereoRecorder {
 public:
  explicit StereoRecorder(std::string directory);
  void write(const StereoImages& images);
  void finish();  // writes the trajectory

 private:
  std::string directory_;
  std::vector<StampedPose> trajectory_;
};

// Writes pairs as two lossless video files (FFV1 in Matroska) that a `live:` source plays back, the stamps being
// frame index / fps.
class StereoVideoWriter {
 public:
  StereoVideoWriter(const std::string& left_path, const std::string& right_path, cv::Size size, double fps);
  void write(const StereoImages& images);

 private:
  struct Writers;
  std::shared_ptr<Writers> writers_;
  std::string left_path_, right_path_;
};

}  // namespace vantage::robots
