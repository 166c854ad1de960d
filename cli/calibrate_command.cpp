// `vantage calibrate`: a stereo head's calibration from chessboard image pairs, written as the stereo calibration
// file that `--camera` reads (robots/stereo_calibration.h), with the figures that say whether to trust it.
#include "cli/commands.h"
#include "cli/common.h"

#include "engine/error.h"
#include "engine/figure.h"
#include "engine/output_file.h"
#include "robots/stereo_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace vantage::cli {

namespace {

struct CalibrateOptions {
  std::string left, right, board, out, images;
  double square = 0;
};

cv::Size parse_board(const std::string& text) {
  const std::string expected = "COLUMNSxROWS inner corners, each at least 2 (such as 9x6)";
  const auto x = text.find('x');
  cv::Size board;
  const auto parse = [&](const char* begin, const char* end, int& value) {
    const auto [stop, status] = std::from_chars(begin, end, value);
    return begin != end && status == std::errc() && stop == end && value >= 2;
  };
  if (x == std::string::npos || !parse(text.data(), text.data() + x, board.width) ||
      !parse(text.data() + x + 1, text.data() + text.size(), board.height))
    throw InputError("--board", 0, "board", text, expected);
  return board;
}

// The library names what is wrong with its arguments; the command line calls them by their flags.
InputError attributed(const InputError& error) {
  if (!error.file().empty()) return error;
  const std::string& field = error.field();
  const std::string flag = field == "left images" ? "--left"
                           : field == "right images" ? "--right"
                           : field == "board"        ? "--board"
                           : field == "square"       ? "--square"
                                                     : "--left, --right";
  return InputError(flag, 0, field, error.value(), error.expected());
}

std::string pixels(double value, int decimals = 3) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto middle = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2 == 1) return *middle;
  return (*middle + *std::max_element(values.begin(), middle)) / 2;
}

// A used pair, rectified, side by side: horizontal lines every 32 px (a scene point lies on the same row in both
// halves when the calibration is right) and the detected corners where rectification put them.
std::string rectified_pair_png(const robots::StereoCalibration& calibration, const robots::StereoRectifier& rectifier,
                               const std::string& left_path, const std::string& right_path, cv::Size board,
                               const std::vector<cv::Point2f>& left_corners,
                               const std::vector<cv::Point2f>& right_corners) {
  cv::Mat left, right;
  rectifier.rectify(cv::imread(left_path, cv::IMREAD_COLOR), cv::imread(right_path, cv::IMREAD_COLOR), left, right);
  const auto draw_corners = [&](cv::Mat& image, const robots::CameraInfo& camera,
                                const std::vector<cv::Point2f>& corners) {
    std::vector<cv::Point2f> rectified;
    cv::undistortPoints(corners, rectified, camera.K, camera.D, camera.R, camera.P);
    cv::drawChessboardCorners(image, board, rectified, true);
  };
  draw_corners(left, calibration.left, left_corners);
  draw_corners(right, calibration.right, right_corners);
  cv::Mat side_by_side;
  cv::hconcat(left, right, side_by_side);
  for (int row = 16; row < side_by_side.rows; row += 32)
    cv::line(side_by_side, {0, row}, {side_by_side.cols - 1, row}, cv::Scalar(0, 255, 0), 1);
  return figure::encode_png(side_by_side);
}

void run_calibrate(const CalibrateOptions& options) {
  const cv::Size board = parse_board(options.board);
  const std::vector<std::string> left_paths = robots::expand_glob(options.left, "--left");
  const std::vector<std::string> right_paths = robots::expand_glob(options.right, "--right");
  std::vector<std::pair<std::string, std::string>> inputs;
  for (const auto& path : left_paths) inputs.emplace_back("--left", path);
  for (const auto& path : right_paths) inputs.emplace_back("--right", path);
  refuse_clobbering({{"--out", options.out}}, inputs);

  robots::StereoCalibration calibration;
  robots::StereoBoardCorners corners;
  try {
    calibration = robots::calibrate_stereo(left_paths, right_paths, board, options.square, &corners);
  } catch (const InputError& error) {
    throw attributed(error);
  }

  // Vantage matches along image rows with the right camera to the right: a pair given the other way round (the
  // globs swapped), or a rig stacked vertically, rectifies to something no stereo path here can use.
  const double baseline = robots::rectified_baseline(calibration);
  if (!(baseline > 0))
    throw InputError("--right", 0, "right", options.right,
                     "images of the camera to the right of the --left one (the rectified baseline is " +
                         quote_number(baseline) + "; left and right swapped?)");
  if (std::abs(calibration.right.P(1, 3)) > 1e-9 * std::abs(calibration.right.P(0, 0)))
    throw InputError("--right", 0, "right", options.right,
                     "a rig side by side (this one rectifies vertically: P_right[1,3] = " +
                         quote_number(calibration.right.P(1, 3)) + ")");

  // Everything is computed and encoded before anything is written, and all files are written together, so that
  // a failure leaves no output behind.
  std::vector<std::pair<std::string, std::string>> files = {
      {options.out, robots::format_stereo_calibration(calibration)}};
  if (!options.images.empty()) {
    const robots::StereoRectifier rectifier(calibration);
    std::vector<std::pair<std::string, std::string>> outputs = {{"--out", options.out}};
    for (std::size_t used = 0; used < corners.pairs.size(); ++used) {
      const std::size_t pair = corners.pairs[used];
      char number[24];
      std::snprintf(number, sizeof number, "%02zu", used + 1);
      const std::string png = (std::filesystem::path(options.images) /
                               ("rectified_" + std::string(number) + "_" +
                                std::filesystem::path(left_paths[pair]).stem().string() + ".png"))
                                  .string();
      outputs.emplace_back("--images", png);
      files.emplace_back(png, rectified_pair_png(calibration, rectifier, left_paths[pair], right_paths[pair], board,
                                                 corners.left[used], corners.right[used]));
    }
    refuse_clobbering(outputs, inputs);
    std::error_code error;
    std::filesystem::create_directories(options.images, error);
    if (error || !std::filesystem::is_directory(options.images))
      throw InputError("--images", 0, "images", options.images, "a folder that can be created");
  }
  write_files_atomically(files);

  for (std::size_t pair = 0; pair < calibration.pair_names.size(); ++pair)
    std::cout << "pair " << calibration.pair_names[pair] << ": " << pixels(calibration.pair_errors[pair])
              << " px reprojection error\n";
  for (std::size_t pair = 0; pair < calibration.skipped_pair_names.size(); ++pair)
    std::cout << "skipped " << calibration.skipped_pair_names[pair] << ": " << calibration.skipped_pair_reasons[pair]
              << "\n";
  const std::vector<double> vertical = robots::rectified_vertical_disparities(calibration, corners);
  std::cout << "pairs used: " << calibration.pair_names.size() << " of " << left_paths.size() << "\n"
            << "rms reprojection error: " << pixels(calibration.rms) << " px\n"
            << "baseline: " << pixels(robots::rectified_baseline(calibration), 5) << " (unit of --square; |T| = "
            << pixels(cv::norm(calibration.T), 5) << ")\n"
            << "median |vertical disparity| after rectification: " << pixels(median(vertical)) << " px over "
            << vertical.size() << " matched corners\n"
            << "wrote " << options.out << "\n";
  if (!options.images.empty())
    std::cout << "wrote " << files.size() - 1 << " rectified pairs to " << options.images << "\n";
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* calibrate =
      app.add_subcommand("calibrate", "Stereo calibration from chessboard image pairs, written for --camera");
  calibrate->add_option("--left", options->left, "Left images: a quoted glob such as 'DIR/left*.jpg', sorted")
      ->required();
  calibrate->add_option("--right", options->right, "Right images: a quoted glob, sorted; paired in order with --left")
      ->required();
  calibrate->add_option("--board", options->board, "Inner corners of the chessboard, COLUMNSxROWS (such as 9x6)")
      ->required();
  calibrate->add_option("--square", options->square, "Side of one board square (its unit is T's and the baseline's)")
      ->required();
  calibrate->add_option("--out", options->out, "Stereo calibration file (.yaml) to write")->required();
  calibrate->add_option("--images", options->images,
                        "Folder for one rectified side-by-side PNG per pair used, with epipolar lines and corners");
  calibrate->callback([options] { run_calibrate(*options); });
}

}  // namespace vantage::cli
