// From a rectified stereo pair to a StereoFrame: OpenCV's semi-global block matching, an optional left-right
// consistency check, speckle and range limits, and the triangulation of every kept disparity into the world.
//
// One path for every stereo head: real image pairs (recorded or live, after rectification), the simulated head's
// rendered textured images, and a robot driver's frames all go through match_disparity and frame_from_disparity,
// so what the map sees of a simulation is what it would see of the real head.
#pragma once

#include "robots/robot_description.h"
#include "robots/stereo.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace vantage::robots {

// Throws InputError naming `source` (the robot file), the field and its value for parameters OpenCV would reject
// or silently adjust.
void validate(const StereoMatching& matching, const std::string& source);

// Disparity of every left pixel in pixels (CV_32F), NaN where no reliable match was found. Both images must be
// 8-bit, one channel, the same size and rectified (epipolar lines are image rows).
cv::Mat match_disparity(const cv::Mat& left_grey, const cv::Mat& right_grey, const StereoMatching& matching);

// Points of a disparity image in the world: depth z = fx·baseline/d, X = z·((u − cx)/fx, (v − cy)/fy, 1) in the
// left camera, then through `left_pose`. Depths below min_depth are dropped; a valid disparity deeper than
// max_depth is a free ray (the surface is beyond the stereo range); NaN disparities give nothing, since a pixel
// without a match may be a textureless surface as well as empty space. Every `stride`-th pixel each way.
// Landmark ids come from `left_labels` where it has the image size (simulation), else 0.
StereoFrame frame_from_disparity(const cv::Mat& disparity, const StereoHead& head, const Pose& left_pose,
                                 int stride = 1, const LabelImage* left_labels = nullptr);

// Disparities at a few left pixels (the corners visual odometry tracks) by block matching along the row: the sum
// of absolute differences over a block×block window for every disparity 0 .. num_disparities − 1, the minimum
// refined to a sub-pixel by a parabola, NaN where the window leaves either image, the minimum lies at either end
// of the search (it may lie beyond), or it is not unique (another disparity, not a neighbour, within
// uniqueness_ratio % of it, ties included: a textureless or repetitive patch). A
// sparse path for odometry, where the map needs no dense disparity (the map comes from a depth camera).
std::vector<float> sparse_disparity(const cv::Mat& left_grey, const cv::Mat& right_grey,
                                    const std::vector<cv::Point2f>& pixels, int num_disparities, int block = 9,
                                    int uniqueness_ratio = 15);

// Share of pixels with a valid disparity (NaN-free), for progress lines and tests.
double disparity_density(const cv::Mat& disparity);

// A colour-mapped picture of a disparity image (invalid pixels black), for --images.
cv::Mat disparity_picture(const cv::Mat& disparity, int num_disparities);

}  // namespace vantage::robots
