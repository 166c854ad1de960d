// Stereo calibration from chessboard image pairs, the calibration file, and rectification.
//
// calibrate_stereo finds the board in every pair, calibrates each camera on its own, refines both together with
// the extrinsics (stereoCalibrate) and rectifies (stereoRectify). The file it is written to (`vantage
// calibrate --out`, layout in engine/camera_io.h) holds a ROS camera_info per camera, so that `--camera FILE`
// renders the rectified left camera: the image a block matcher works on, and so the one a simulated head should
// produce.
//
// Conventions are OpenCV's: camera frames x right, y down, z forward; x_right = R · x_left + T; the rectified
// images share one focal length and principal point (CALIB_ZERO_DISPARITY), so a scene point appears on the same
// row in both and P_right(0,3) = −f · baseline.
#pragma once

#include "engine/camera.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace vantage::robots {

// One camera as ROS camera_info holds it: K and D of the raw image; R turns the camera frame into the
// rectified one; P projects rectified-frame points into the rectified image.
struct CameraInfo {
  int width = 0, height = 0;
  cv::Matx33d K;
  std::string distortion_model;  // "plumb_bob" (D = k1, k2, p1, p2, k3) from calibrate_stereo
  std::vector<double> D;
  cv::Matx33d R;
  cv::Matx34d P;
};

struct StereoCalibration {
  CameraInfo left, right;
  cv::Matx33d R;  // right from left: x_right = R · x_left + T
  cv::Vec3d T;    // in the unit of the board's squares (metres when the square size is)
  double rms = 0;  // RMS reprojection error of the stereo refinement over both images of every pair used, px
  std::vector<std::string> pair_names;  // the pairs used: "LEFT + RIGHT", file names without their folders
  std::vector<double> pair_errors;      // per pair used: RMS reprojection error over both of its images, px
  // Pairs left out because the board was not found in one of their images (or either), and why.
  std::vector<std::string> skipped_pair_names, skipped_pair_reasons;
};

// The board corners calibrate_stereo found in the pairs it used, in the order of pair_names: what the quality of
// the rectification can be measured on.
struct StereoBoardCorners {
  std::vector<std::size_t> pairs;  // each used pair's index into left_paths and right_paths
  std::vector<std::vector<cv::Point2f>> left, right;
};

// The files a shell-style pattern names, sorted (glob(3): *, ?, [...]; no ~ or brace expansion). InputError
// (file = source, field "glob") when it matches nothing.
std::vector<std::string> expand_glob(const std::string& pattern, const std::string& source);

// Calibrates from pairs of images (left_paths[i] with right_paths[i]) of a chessboard with board_inner_corners
// (columns x rows of inner corners, such as 9x6) whose squares are square_size wide. Fills `corners` when
// given. InputError for: no images, different numbers of left and right images, an image that cannot be read,
// images of different sizes (within a pair or across pairs), a board size below 2x2 or a square size that is not
// a positive number, a board found in no image at all (naming the board size), and fewer than 3 pairs with the
// board found in both images. Errors about the arguments rather than a file have an empty file and the field
// "left images", "right images", "board", "square" or "pairs".
StereoCalibration calibrate_stereo(const std::vector<std::string>& left_paths,
                                   const std::vector<std::string>& right_paths, cv::Size board_inner_corners,
                                   double square_size, StereoBoardCorners* corners = nullptr);

// The pinhole the engine renders for this calibration: the rectified left camera (its P), at the image size.
Camera rectified_camera(const StereoCalibration& calibration);

// The distance between the rectified cameras' centres, −P_right(0,3) / P_right(0,0), in the unit of T.
double rectified_baseline(const StereoCalibration& calibration);

// |y_left − y_right| in the rectified images for every corner matched in `corners` (undistortPoints with each
// camera's R and P): zero for a perfect calibration, whatever the depth.
std::vector<double> rectified_vertical_disparities(const StereoCalibration& calibration,
                                                   const StereoBoardCorners& corners);

// The file's text (engine/camera_io.h has the layout). Numbers are written in their shortest round-trip form,
// so that loading gives back exactly what was written.
std::string format_stereo_calibration(const StereoCalibration& calibration);

// That text, written whole or not at all (engine/output_file.h).
void write_stereo_calibration(const std::string& path, const StereoCalibration& calibration);

// Reads a file in that layout, with the checks and errors of load_camera (engine/camera_io.h); an absent
// rectification_matrix reads as the identity. A `vantage:` block is accepted and not part of the result.
StereoCalibration load_stereo_calibration(const std::string& path);

// Rectifies image pairs of the calibrated head: the maps are computed once, each pair is one remap per side.
class StereoRectifier {
 public:
  explicit StereoRectifier(const StereoCalibration& calibration);

  // InputError (field "left image" or "right image") when an image is not of its camera's calibrated size.
  void rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out, cv::Mat& right_out) const;

 private:
  cv::Size left_size_, right_size_;
  cv::Mat left_map_x_, left_map_y_, right_map_x_, right_map_y_;
};

}  // namespace vantage::robots
