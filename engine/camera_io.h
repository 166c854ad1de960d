// Camera calibration files: a ROS camera_info YAML plus an optional `vantage:` block, or a stereo calibration
// file (the one `vantage calibrate` writes, robots/stereo_calibration.h) whose rectified left camera is rendered.
//
// A camera_info file:
//
//   image_width: 640
//   image_height: 480
//   camera_name: default                       # optional, accepted
//   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}          # K, of the raw image
//   distortion_model: plumb_bob                # optional
//   distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}          # optional, of the raw image
//   rectification_matrix: {rows: 3, cols: 3, data: [9 numbers]}                       # optional, R
//   projection_matrix: {rows: 3, cols: 4, data: [fx', 0, cx', Tx, 0, fy', cy', Ty, 0, 0, 1, 0]}  # optional, P
//   vantage: {near: 0.05, far: 20, min_range: 0.3, max_range: 6, image: rectified}   # optional, each key optional
//
// or the same as ROS 2's message prints it (`ros2 topic echo --once /camera_info`), recognised by its `k:` key:
//
//   header: {stamp: {sec: 0, nanosec: 0}, frame_id: camera}      # optional; frame_id becomes the camera name
//   height: 480
//   width: 640
//   distortion_model: plumb_bob
//   d: [k1, k2, p1, p2, k3]
//   k: [fx, 0, cx, 0, fy, cy, 0, 0, 1]
//   r: [9 numbers]                              # all zeros (an uncalibrated driver's) = absent
//   p: [12 numbers]                             # all zeros = absent
//   binning_x: 0                                # 0 or 1 only: Vantage renders the full sensor
//   binning_y: 0
//   roi: {x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false}   # empty or the full image only
//
// Which image Vantage renders (nothing in the file may be silently dropped):
// - The rectified image (ROS's image_rect), the default with a projection_matrix: P's pinhole, fx = P[0],
//   cx = P[2], fy = P[5], cy = P[6]. Distortion is then allowed, because it describes the raw image that the
//   rectified one was undistorted from. Tx and Ty (the offset of a stereo pair's second camera) are accepted but
//   not rendered: where a camera is comes from its pose. P must have no skew and a last row of 0 0 1 0. When the
//   distortion is zero and R is the identity (or absent), the rectified image is the raw one, so P's left 3x3
//   must equal K (to within 1e-6 relative); one that contradicts K is an error naming the element of P.
// - The raw image, the default without a projection_matrix and chosen with `vantage: {image: raw}`: K's camera
//   through its lens, distortion_model plumb_bob (4 or 5 coefficients k1 k2 p1 p2 [k3]) or equidistant (4, k1 k2
//   k3 k4); all-zero coefficients are a pinhole whatever the model. Only the ray-casting backends (reference,
//   embree, egl-compute) render a distorted camera; the raster backend (egl) refuses it. R does not apply to the raw
//   image.
// K itself must have no skew: K = [fx 0 cx; 0 fy cy; 0 0 1].
//
// A stereo calibration file is recognised by its top-level `left:` or `right:` key:
//
//   left: {camera_info keys as above, projection_matrix required, no vantage block}
//   right: {the same}
//   extrinsics: {rotation: {rows: 3, cols: 3, data: [...]}, translation: {rows: 3, cols: 1, data: [...]}}
//   rms_reprojection_error_px: 0.2
//   pairs: [{name: "left01.jpg + right01.jpg", reprojection_error_px: 0.18}, ...]     # optional
//   skipped_pairs: [{name: "...", reason: "..."}, ...]                                # optional
//   vantage: {near: ..., ...}                                                         # optional, as above
//
// The camera rendered is the left camera's rectified one (its P): the image a stereo matcher works on.
// Keys missing from the vantage block keep the Camera defaults.
#pragma once

#include "engine/camera.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

// Throws InputError naming the file, the YAML line (1-based), the field and its value for a missing key, a
// matrix with the wrong element count, a value that is not a number, an unknown or repeated key, a distortion
// model other than plumb_bob and equidistant (unless all its coefficients are zero), skew, a projection_matrix
// that contradicts K, and anything Camera::validate rejects (non-positive focal length, zero or huge image, a lens
// that does not map the whole image one to one, ...).
Camera load_camera(const std::string& path);

// One camera_info block as written, matrices row-major.
struct CameraInfoRecord {
  int width = 0, height = 0;
  std::string camera_name;       // "" when absent
  std::array<double, 9> camera_matrix{};
  std::string distortion_model;  // "" when absent
  std::vector<double> distortion_coefficients;  // empty when absent
  std::optional<std::array<double, 9>> rectification_matrix;
  std::optional<std::array<double, 12>> projection_matrix;
};

struct StereoPairError {
  std::string name;
  double reprojection_error_px = 0;
};

// A pair of images that a calibration could not use, and why.
struct SkippedStereoPair {
  std::string name, reason;
};

// A stereo calibration file as written (robots/stereo_calibration.h turns it into OpenCV types).
struct StereoCalibrationRecord {
  CameraInfoRecord left, right;
  // Right from left: x_right = rotation · x_left + translation, in the unit of the calibration board's squares.
  std::array<double, 9> rotation{};
  std::array<double, 3> translation{};
  double rms_reprojection_error_px = 0;
  std::vector<StereoPairError> pairs;
  std::vector<SkippedStereoPair> skipped_pairs;
};

// Reads a stereo calibration file with the same checks as load_camera applies to it (both cameras, the
// extrinsics, the figures); InputError as above.
StereoCalibrationRecord load_stereo_calibration_record(const std::string& path);
// The same for a camera file that is a stereo calibration file; nullopt for a camera_info.
std::optional<StereoCalibrationRecord> load_stereo_calibration_record_if_stereo(const std::string& path);

}  // namespace vantage
