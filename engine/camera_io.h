// Camera calibration files: the ROS camera_info YAML, plus an optional `vantage:` block.
//
//   image_width: 160
//   image_height: 120
//   camera_name: default                       # optional, accepted
//   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//   distortion_model: plumb_bob                # optional; the coefficients must all be zero
//   distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}
//   rectification_matrix: {rows: 3, cols: 3, data: [9 numbers]}      # optional, accepted
//   projection_matrix: {rows: 3, cols: 4, data: [12 numbers]}        # optional, accepted
//   vantage: {near: 0.05, far: 20, min_range: 0.3, max_range: 6}     # optional, each key optional
//
// Vantage renders ideal pinholes, so non-zero distortion and skew are errors rather than being ignored.
// Keys missing from the vantage block keep the Camera defaults.
#pragma once

#include "engine/camera.h"

#include <string>

namespace vantage {

// Throws InputError naming the file, the YAML line (1-based), the field and its value for a missing key, a
// matrix with the wrong element count, a value that is not a number, an unknown or repeated key, non-zero
// distortion or skew, and anything Camera::validate rejects (non-positive focal length, zero or huge image, ...).
Camera load_camera(const std::string& path);

}  // namespace vantage
