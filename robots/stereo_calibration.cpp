#include "robots/stereo_calibration.h"

#include "engine/camera_io.h"
#include "engine/error.h"
#include "engine/output_file.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace vantage::robots {

namespace {

std::string size_text(const cv::Size& size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

cv::Mat read_grey_image(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path, 0, "image", path, "an existing image file (there is no such file)");
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty())
    throw InputError(path, 0, "image", std::to_string(std::filesystem::file_size(path, error)) + " bytes",
                     "an image OpenCV can decode (PNG, JPEG, ...)");
  return image;
}

// The board's inner corners, refined to a fraction of a pixel, or none when the board is not in the image.
// FAST_CHECK makes an image without a board cheap to give up on.
std::vector<cv::Point2f> find_board(const cv::Mat& image, cv::Size board) {
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(image, board, corners, flags)) return {};
  cv::cornerSubPix(image, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

std::vector<cv::Point3f> board_points(cv::Size board, double square_size) {
  std::vector<cv::Point3f> points;
  for (int row = 0; row < board.height; ++row)
    for (int column = 0; column < board.width; ++column)
      points.emplace_back(float(column * square_size), float(row * square_size), 0.0f);
  return points;
}

template <int Rows, int Cols>
cv::Matx<double, Rows, Cols> to_matx(const std::array<double, std::size_t(Rows * Cols)>& values) {
  cv::Matx<double, Rows, Cols> matrix;
  std::copy(values.begin(), values.end(), matrix.val);
  return matrix;
}

CameraInfo camera_info_from(const CameraInfoRecord& record) {
  CameraInfo info;
  info.width = record.width;
  info.height = record.height;
  info.K = to_matx<3, 3>(record.camera_matrix);
  info.distortion_model = record.distortion_model;
  info.D = record.distortion_coefficients;
  info.R = record.rectification_matrix ? to_matx<3, 3>(*record.rectification_matrix) : cv::Matx33d::eye();
  info.P = to_matx<3, 4>(record.projection_matrix.value());  // the stereo reader requires one
  return info;
}

// A string as a YAML double-quoted scalar: file names may hold anything.
std::string quoted(const std::string& text) {
  static const char* kHex = "0123456789abcdef";
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte == 0x7f) {
      out.append("\\x").append(1, kHex[byte >> 4]).append(1, kHex[byte & 15]);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number_list(const double* values, std::size_t count) {
  std::string text = "[";
  for (std::size_t i = 0; i < count; ++i) text.append(i ? ", " : "").append(quote_number(values[i]));
  return text + "]";
}

std::string matrix_block(const std::string& indent, const std::string& key, int rows, int cols, const double* values) {
  return indent + key + ":\n" + indent + "  rows: " + std::to_string(rows) + "\n" + indent + "  cols: " +
         std::to_string(cols) + "\n" + indent + "  data: " + number_list(values, std::size_t(rows * cols)) + "\n";
}

std::string camera_info_text(const std::string& name, const CameraInfo& camera) {
  const std::string indent = "  ";
  return name + ":\n" + indent + "image_width: " + std::to_string(camera.width) + "\n" + indent +
         "image_height: " + std::to_string(camera.height) + "\n" + indent + "camera_name: " + quoted(name) + "\n" +
         matrix_block(indent, "camera_matrix", 3, 3, camera.K.val) + indent +
         "distortion_model: " + quoted(camera.distortion_model) + "\n" +
         matrix_block(indent, "distortion_coefficients", 1, int(camera.D.size()), camera.D.data()) +
         matrix_block(indent, "rectification_matrix", 3, 3, camera.R.val) +
         matrix_block(indent, "projection_matrix", 3, 4, camera.P.val);
}

}  // namespace

std::vector<std::string> expand_glob(const std::string& pattern, const std::string& source) {
  glob_t matches{};
  // GLOB_ERR would stop at the first unreadable folder; an unreadable match is reported when it is read.
  const int status = ::glob(pattern.c_str(), 0, nullptr, &matches);
  std::vector<std::string> paths;
  if (status == 0)
    for (std::size_t i = 0; i < matches.gl_pathc; ++i) paths.emplace_back(matches.gl_pathv[i]);
  ::globfree(&matches);
  if (paths.empty()) throw InputError(source, 0, "glob", pattern, "a pattern that matches at least one file");
  std::sort(paths.begin(), paths.end());
  return paths;
}

StereoCalibration calibrate_stereo(const std::vector<std::string>& left_paths,
                                   const std::vector<std::string>& right_paths, cv::Size board_inner_corners,
                                   double square_size, StereoBoardCorners* corners) {
  if (left_paths.empty()) throw InputError("", 0, "left images", "none", "at least 3 image pairs");
  if (right_paths.size() != left_paths.size())
    throw InputError("", 0, "right images", std::to_string(right_paths.size()) + " images",
                     std::to_string(left_paths.size()) + " images, as many as the left images");
  const std::string board_text = size_text(board_inner_corners);
  if (board_inner_corners.width < 2 || board_inner_corners.height < 2)
    throw InputError("", 0, "board", board_text, "at least 2x2 inner corners");
  if (!(square_size > 0) || !std::isfinite(square_size))
    throw InputError("", 0, "square", quote_number(square_size), "a square size > 0");

  StereoCalibration calibration;
  StereoBoardCorners found;
  cv::Size image_size;
  std::string first_image;
  bool board_seen = false;
  for (std::size_t pair = 0; pair < left_paths.size(); ++pair) {
    const cv::Mat left = read_grey_image(left_paths[pair]), right = read_grey_image(right_paths[pair]);
    if (right.size() != left.size())
      throw InputError(right_paths[pair], 0, "image size", size_text(right.size()),
                       size_text(left.size()) + ", the size of its left image " + left_paths[pair]);
    if (image_size.empty()) {
      image_size = left.size();
      first_image = left_paths[pair];
    } else if (left.size() != image_size) {
      throw InputError(left_paths[pair], 0, "image size", size_text(left.size()),
                       size_text(image_size) + ", the size of the first pair's images (" + first_image + ")");
    }
    const std::string name = file_name(left_paths[pair]) + " + " + file_name(right_paths[pair]);
    std::vector<cv::Point2f> left_corners = find_board(left, board_inner_corners);
    std::vector<cv::Point2f> right_corners = find_board(right, board_inner_corners);
    board_seen = board_seen || !left_corners.empty() || !right_corners.empty();
    if (left_corners.empty() || right_corners.empty()) {
      calibration.skipped_pair_names.push_back(name);
      calibration.skipped_pair_reasons.push_back(
          left_corners.empty() && right_corners.empty() ? "board " + board_text + " not found in either image"
          : left_corners.empty()                       ? "board " + board_text + " not found in the left image"
                                                       : "board " + board_text + " not found in the right image");
      continue;
    }
    // findChessboardCorners may number a board from either end (the grid looks the same after a half turn). Both
    // cameras of a head see the board the same way up, so their first-to-last diagonals must agree; otherwise
    // the right image's corners would be matched to the wrong board points.
    if ((left_corners.back() - left_corners.front()).dot(right_corners.back() - right_corners.front()) < 0)
      std::reverse(right_corners.begin(), right_corners.end());
    calibration.pair_names.push_back(name);
    found.pairs.push_back(pair);
    found.left.push_back(std::move(left_corners));
    found.right.push_back(std::move(right_corners));
  }
  if (!board_seen)
    throw InputError("", 0, "board", board_text,
                     "a chessboard with " + board_text + " inner corners (columns x rows), found in none of the " +
                         std::to_string(left_paths.size()) + " image pairs");
  if (found.left.size() < 3)
    throw InputError("", 0, "pairs", std::to_string(found.left.size()) + " usable",
                     "at least 3 pairs with the board found in both images (of " + std::to_string(left_paths.size()) +
                         " pairs)");

  // Each camera is calibrated alone first, then stereoCalibrate refines both cameras' intrinsics together with
  // the extrinsics from that start (CALIB_USE_INTRINSIC_GUESS). On OpenCV's 13 sample pairs (9x6) that gives an
  // RMS of 0.444 px and a median vertical disparity after rectification of 0.082 px, against 0.447 px and
  // 0.099 px with the intrinsics fixed (CALIB_FIX_INTRINSIC); SAME_FOCAL_LENGTH or ZERO_TANGENT_DIST constraints
  // do worse (0.45 to 0.48 px). The per-camera start is what keeps the joint refinement from diverging, which the
  // OpenCV documentation warns of.
  const std::vector<std::vector<cv::Point3f>> object_points(found.left.size(),
                                                            board_points(board_inner_corners, square_size));
  cv::Mat left_k, left_d, right_k, right_d;
  std::vector<cv::Mat> rotations, translations;
  cv::calibrateCamera(object_points, found.left, image_size, left_k, left_d, rotations, translations);
  cv::calibrateCamera(object_points, found.right, image_size, right_k, right_d, rotations, translations);
  cv::Mat rotation, translation, essential, fundamental, per_view_errors;
  calibration.rms = cv::stereoCalibrate(
      object_points, found.left, found.right, left_k, left_d, right_k, right_d, image_size, rotation, translation,
      essential, fundamental, per_view_errors, cv::CALIB_USE_INTRINSIC_GUESS,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  for (int pair = 0; pair < per_view_errors.rows; ++pair) {
    const double left_error = per_view_errors.at<double>(pair, 0), right_error = per_view_errors.at<double>(pair, 1);
    calibration.pair_errors.push_back(std::sqrt((left_error * left_error + right_error * right_error) / 2));
  }

  // alpha = 0: the rectified images hold valid pixels only (the black corners that undistortion opens up are
  // cropped), which is what the engine's ideal pinhole renders. CALIB_ZERO_DISPARITY gives both cameras the same
  // principal point, so disparity is purely horizontal and zero at infinity.
  cv::Mat left_r, right_r, left_p, right_p, disparity_to_depth;
  cv::stereoRectify(left_k, left_d, right_k, right_d, image_size, rotation, translation, left_r, right_r, left_p,
                    right_p, disparity_to_depth, cv::CALIB_ZERO_DISPARITY, 0.0, image_size);

  const auto side = [&](const cv::Mat& k, const cv::Mat& d, const cv::Mat& r, const cv::Mat& p) {
    CameraInfo info;
    info.width = image_size.width;
    info.height = image_size.height;
    info.K = cv::Matx33d(k);
    info.distortion_model = "plumb_bob";
    info.D.assign(d.begin<double>(), d.end<double>());
    info.R = cv::Matx33d(r);
    info.P = cv::Matx34d(p);
    return info;
  };
  calibration.left = side(left_k, left_d, left_r, left_p);
  calibration.right = side(right_k, right_d, right_r, right_p);
  calibration.R = cv::Matx33d(rotation);
  calibration.T = cv::Vec3d(translation);
  if (corners) *corners = std::move(found);
  return calibration;
}

Camera rectified_camera(const StereoCalibration& calibration) {
  Camera camera;
  camera.width = calibration.left.width;
  camera.height = calibration.left.height;
  camera.fx = calibration.left.P(0, 0);
  camera.fy = calibration.left.P(1, 1);
  camera.cx = calibration.left.P(0, 2);
  camera.cy = calibration.left.P(1, 2);
  return camera;
}

double rectified_baseline(const StereoCalibration& calibration) {
  return -calibration.right.P(0, 3) / calibration.right.P(0, 0);
}

std::vector<double> rectified_vertical_disparities(const StereoCalibration& calibration,
                                                   const StereoBoardCorners& corners) {
  const auto rectify = [](const CameraInfo& camera, const std::vector<cv::Point2f>& points) {
    std::vector<cv::Point2f> rectified;
    cv::undistortPoints(points, rectified, camera.K, camera.D, camera.R, camera.P);
    return rectified;
  };
  std::vector<double> disparities;
  for (std::size_t pair = 0; pair < corners.left.size() && pair < corners.right.size(); ++pair) {
    const std::vector<cv::Point2f> left = rectify(calibration.left, corners.left[pair]);
    const std::vector<cv::Point2f> right = rectify(calibration.right, corners.right[pair]);
    for (std::size_t corner = 0; corner < left.size() && corner < right.size(); ++corner)
      disparities.push_back(std::abs(double(left[corner].y) - double(right[corner].y)));
  }
  return disparities;
}

std::string format_stereo_calibration(const StereoCalibration& calibration) {
  std::string text =
      "# Stereo calibration (vantage calibrate). left and right are ROS camera_info blocks; `--camera` with this\n"
      "# file renders the rectified left camera (left.projection_matrix).\n";
  text += camera_info_text("left", calibration.left);
  text += camera_info_text("right", calibration.right);
  text += "# Right camera from left: x_right = rotation * x_left + translation (the unit of the board's squares).\n";
  text += "extrinsics:\n";
  text += matrix_block("  ", "rotation", 3, 3, calibration.R.val);
  text += matrix_block("  ", "translation", 3, 1, calibration.T.val);
  text += "rms_reprojection_error_px: " + quote_number(calibration.rms) + "\n";
  text += calibration.pair_names.empty() ? "pairs: []\n" : "pairs:\n";
  for (std::size_t pair = 0; pair < calibration.pair_names.size(); ++pair)
    text += "  - {name: " + quoted(calibration.pair_names[pair]) + ", reprojection_error_px: " +
            quote_number(pair < calibration.pair_errors.size() ? calibration.pair_errors[pair] : 0.0) + "}\n";
  text += calibration.skipped_pair_names.empty() ? "skipped_pairs: []\n" : "skipped_pairs:\n";
  for (std::size_t pair = 0; pair < calibration.skipped_pair_names.size(); ++pair)
    text += "  - {name: " + quoted(calibration.skipped_pair_names[pair]) + ", reason: " +
            quoted(pair < calibration.skipped_pair_reasons.size() ? calibration.skipped_pair_reasons[pair] : "") +
            "}\n";
  return text;
}

void write_stereo_calibration(const std::string& path, const StereoCalibration& calibration) {
  write_file_atomically(path, format_stereo_calibration(calibration));
}

StereoCalibration load_stereo_calibration(const std::string& path) {
  const StereoCalibrationRecord record = load_stereo_calibration_record(path);
  StereoCalibration calibration;
  calibration.left = camera_info_from(record.left);
  calibration.right = camera_info_from(record.right);
  calibration.R = to_matx<3, 3>(record.rotation);
  calibration.T = cv::Vec3d(record.translation[0], record.translation[1], record.translation[2]);
  calibration.rms = record.rms_reprojection_error_px;
  for (const StereoPairError& pair : record.pairs) {
    calibration.pair_names.push_back(pair.name);
    calibration.pair_errors.push_back(pair.reprojection_error_px);
  }
  for (const SkippedStereoPair& pair : record.skipped_pairs) {
    calibration.skipped_pair_names.push_back(pair.name);
    calibration.skipped_pair_reasons.push_back(pair.reason);
  }
  return calibration;
}

StereoRectifier::StereoRectifier(const StereoCalibration& calibration)
    : left_size_(calibration.left.width, calibration.left.height),
      right_size_(calibration.right.width, calibration.right.height) {
  // Float maps keep the full sub-pixel precision of the mapping (the fixed-point CV_16SC2 form rounds to 1/32 px).
  cv::initUndistortRectifyMap(calibration.left.K, calibration.left.D, calibration.left.R, calibration.left.P,
                              left_size_, CV_32FC1, left_map_x_, left_map_y_);
  cv::initUndistortRectifyMap(calibration.right.K, calibration.right.D, calibration.right.R, calibration.right.P,
                              right_size_, CV_32FC1, right_map_x_, right_map_y_);
}

void StereoRectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                              cv::Mat& right_out) const {
  if (left.size() != left_size_)
    throw InputError("", 0, "left image", size_text(left.size()),
                     size_text(left_size_) + ", the left camera's calibrated image size");
  if (right.size() != right_size_)
    throw InputError("", 0, "right image", size_text(right.size()),
                     size_text(right_size_) + ", the right camera's calibrated image size");
  cv::remap(left, left_out, left_map_x_, left_map_y_, cv::INTER_LINEAR);
  cv::remap(right, right_out, right_map_x_, right_map_y_, cv::INTER_LINEAR);
}

}  // namespace vantage::robots
