#include "robots/stereo_matching.h"

#include "engine/error.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <future>

namespace vantage::robots {

namespace {

constexpr float kNoMatch = std::numeric_limits<float>::quiet_NaN();

cv::Ptr<cv::StereoSGBM> make_matcher(const StereoMatching& m) {
  const int area = m.block_size * m.block_size;
  return cv::StereoSGBM::create(m.min_disparity, m.num_disparities, m.block_size, m.p1 > 0 ? m.p1 : 8 * area,
                                m.p2 > 0 ? m.p2 : 32 * area, m.disp12_max_diff, m.pre_filter_cap,
                                m.uniqueness_ratio, m.speckle_window_size, m.speckle_range,
                                m.mode == StereoMatching::Mode::full        ? cv::StereoSGBM::MODE_HH
                                : m.mode == StereoMatching::Mode::three_way ? cv::StereoSGBM::MODE_SGBM_3WAY
                                                                            : cv::StereoSGBM::MODE_SGBM);
}

// OpenCV's fixed-point disparities (×16) to pixels; values below min_disparity mark "no match".
cv::Mat to_pixels(const cv::Mat& fixed_point, int min_disparity) {
  cv::Mat disparity(fixed_point.size(), CV_32F);
  for (int v = 0; v < fixed_point.rows; ++v) {
    const short* in = fixed_point.ptr<short>(v);
    float* out = disparity.ptr<float>(v);
    for (int u = 0; u < fixed_point.cols; ++u)
      out[u] = in[u] < min_disparity * 16 ? kNoMatch : float(in[u]) / 16.0f;
  }
  return disparity;
}

}  // namespace

void validate(const StereoMatching& m, const std::string& source) {
  const auto fail = [&](const std::string& field, double value, const std::string& expected) {
    throw InputError(source, 0, "stereo.matching." + field, quote_number(value), expected);
  };
  if (m.num_disparities <= 0 || m.num_disparities % 16 != 0)
    fail("num_disparities", m.num_disparities, "a positive multiple of 16");
  if (m.block_size < 1 || m.block_size > 31 || m.block_size % 2 == 0)
    fail("block_size", m.block_size, "an odd block size from 1 to 31");
  if (m.p1 < 0) fail("p1", m.p1, "a penalty >= 0 (0: 8 * block_size^2)");
  if (m.p2 < 0) fail("p2", m.p2, "a penalty >= 0 (0: 32 * block_size^2)");
  const int area = m.block_size * m.block_size;
  if ((m.p2 > 0 ? m.p2 : 32 * area) <= (m.p1 > 0 ? m.p1 : 8 * area))
    fail("p2", m.p2, "a penalty above p1 (OpenCV requires P2 > P1)");
  if (m.uniqueness_ratio < 0 || m.uniqueness_ratio > 100) fail("uniqueness_ratio", m.uniqueness_ratio, "0 … 100 %");
  if (m.speckle_window_size < 0) fail("speckle_window_size", m.speckle_window_size, "a window of >= 0 px");
  if (m.speckle_range < 0) fail("speckle_range", m.speckle_range, "a range of >= 0 disparity levels");
  if (m.pre_filter_cap < 1 || m.pre_filter_cap > 63) fail("pre_filter_cap", m.pre_filter_cap, "1 … 63");
  if (m.disp12_max_diff < -1) fail("disp12_max_diff", m.disp12_max_diff, "-1 (off) or a tolerance >= 0 px");
  if (!(m.left_right_tolerance_px >= 0) || !std::isfinite(m.left_right_tolerance_px))
    fail("left_right_tolerance_px", m.left_right_tolerance_px, "a tolerance >= 0 px (0: no check)");
}

cv::Mat match_disparity(const cv::Mat& left, const cv::Mat& right, const StereoMatching& matching) {
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    throw std::invalid_argument("match_disparity: images must be 8-bit grey");
  if (left.size() != right.size()) throw std::invalid_argument("match_disparity: left and right sizes differ");
  // SGBM leaves the first min_disparity + num_disparities columns without a result (their matches could lie left
  // of the right image); padding both images on that side by as many columns gives those pixels a search range
  // too. A match that lands in the padding cannot be real (its point lies outside the right image) and is dropped.
  const int pad = std::max(0, matching.min_disparity + matching.num_disparities);
  const auto padded_disparity = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat a_padded, b_padded, fixed_point;
    cv::copyMakeBorder(a, a_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(b, b_padded, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    // A matcher keeps scratch buffers: one per call, since the two directions run at the same time.
    make_matcher(matching)->compute(a_padded, b_padded, fixed_point);
    cv::Mat disparity = to_pixels(fixed_point(cv::Rect(pad, 0, a.cols, a.rows)), matching.min_disparity);
    for (int v = 0; v < disparity.rows; ++v) {
      float* row = disparity.ptr<float>(v);
      for (int u = 0; u < disparity.cols; ++u)
        if (!(float(u) - row[u] > -0.5f)) row[u] = kNoMatch;  // NaN stays NaN
    }
    return disparity;
  };
  if (matching.left_right_tolerance_px <= 0) return padded_disparity(left, right);

  // The right image's disparities: mirrored, the right image is the left one of a pair (its matches in the
  // mirrored left image lie d pixels to the left, as SGBM expects), so match that pair and mirror the result back.
  // The two matchings are independent and run side by side.
  cv::Mat left_flipped, right_flipped;
  cv::flip(left, left_flipped, 1);
  cv::flip(right, right_flipped, 1);
  std::future<cv::Mat> mirrored = std::async(std::launch::async, [&] {
    cv::Mat flipped_back;
    cv::flip(padded_disparity(right_flipped, left_flipped), flipped_back, 1);
    return flipped_back;
  });
  cv::Mat disparity = padded_disparity(left, right);
  const cv::Mat right_disparity = mirrored.get();
  const float tolerance = float(matching.left_right_tolerance_px);
  for (int v = 0; v < disparity.rows; ++v) {
    float* row = disparity.ptr<float>(v);
    const float* right_row = right_disparity.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      if (std::isnan(row[u])) continue;
      const int u_right = int(std::lround(u - row[u]));
      if (u_right < 0 || u_right >= disparity.cols || !(std::abs(right_row[u_right] - row[u]) <= tolerance))
        row[u] = kNoMatch;
    }
  }
  return disparity;
}

StereoFrame frame_from_disparity(const cv::Mat& disparity, const StereoHead& head, const Pose& left_pose, int stride,
                                 const LabelImage* left_labels) {
  const Camera& camera = head.camera;
  if (disparity.cols != camera.width || disparity.rows != camera.height)
    throw std::invalid_argument("frame_from_disparity: the disparity image is not the camera's size");
  const bool labelled = left_labels && left_labels->width == camera.width && left_labels->height == camera.height;
  stride = std::max(1, stride);
  const double fb = camera.fx * head.baseline;
  StereoFrame frame;
  frame.left_pose = left_pose;
  if (labelled) frame.left = *left_labels;
  for (int v = 0; v < camera.height; v += stride) {
    const float* row = disparity.ptr<float>(v);
    for (int u = 0; u < camera.width; u += stride) {
      const float d = row[u];
      if (std::isnan(d) || !(d > 0)) continue;
      const double z = fb / d;
      const Eigen::Vector3d ray = camera.ray_direction(u, v);
      if (z < head.min_depth) continue;
      if (z > head.max_depth) {
        frame.free_directions.push_back((left_pose.linear() * ray).normalized());
        continue;
      }
      frame.points.push_back(left_pose * (ray * z));
      const std::size_t k = std::size_t(v) * camera.width + u;
      frame.point_landmarks.push_back(labelled && left_labels->classes[k] == PixelClass::landmark
                                          ? left_labels->landmark_ids[k]
                                          : 0);
    }
  }
  return frame;
}

double disparity_density(const cv::Mat& disparity) {
  if (disparity.empty()) return 0;
  std::size_t valid = 0;
  for (int v = 0; v < disparity.rows; ++v) {
    const float* row = disparity.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) valid += !std::isnan(row[u]);
  }
  return double(valid) / double(disparity.total());
}

cv::Mat disparity_picture(const cv::Mat& disparity, int num_disparities) {
  cv::Mat scaled(disparity.size(), CV_8UC1);
  cv::Mat invalid(disparity.size(), CV_8UC1);
  for (int v = 0; v < disparity.rows; ++v) {
    const float* row = disparity.ptr<float>(v);
    for (int u = 0; u < disparity.cols; ++u) {
      invalid.at<std::uint8_t>(v, u) = std::isnan(row[u]) ? 255 : 0;
      scaled.at<std::uint8_t>(v, u) =
          std::isnan(row[u]) ? 0 : cv::saturate_cast<std::uint8_t>(row[u] * 255.0f / float(num_disparities));
    }
  }
  cv::Mat picture;
  cv::applyColorMap(scaled, picture, cv::COLORMAP_TURBO);
  picture.setTo(cv::Scalar(0, 0, 0), invalid);
  return picture;
}

std::vector<float> sparse_disparity(const cv::Mat& left_grey, const cv::Mat& right_grey,
                                    const std::vector<cv::Point2f>& pixels, int num_disparities, int block,
                                    int uniqueness_ratio) {
  if (left_grey.type() != CV_8UC1 || right_grey.type() != CV_8UC1 || left_grey.size() != right_grey.size())
    throw std::invalid_argument("sparse_disparity: needs two 8-bit images of one size");
  const int half = block / 2;
  std::vector<float> disparities(pixels.size(), std::numeric_limits<float>::quiet_NaN());
  std::vector<int> cost(std::size_t(std::max(1, num_disparities)));
  for (std::size_t n = 0; n < pixels.size(); ++n) {
    const int u = int(std::lround(pixels[n].x)), v = int(std::lround(pixels[n].y));
    if (v - half < 0 || v + half >= left_grey.rows || u - half < 0 || u + half >= left_grey.cols) continue;
    const int top = std::min(num_disparities - 1, u - half);  // the right window stays inside the image
    if (top < 1) continue;
    int best = 0;
    for (int d = 0; d <= top; ++d) {
      int sum = 0;
      for (int dy = -half; dy <= half; ++dy) {
        const std::uint8_t* l = left_grey.ptr<std::uint8_t>(v + dy) + (u - half);
        const std::uint8_t* r = right_grey.ptr<std::uint8_t>(v + dy) + (u - half - d);
        for (int dx = 0; dx < block; ++dx) sum += std::abs(int(l[dx]) - int(r[dx]));
      }
      cost[std::size_t(d)] = sum;
      if (sum < cost[std::size_t(best)]) best = d;
    }
    bool unique = true;
    for (int d = 0; d <= top && unique; ++d)
      if (std::abs(d - best) > 1 && cost[std::size_t(d)] * 100 <= cost[std::size_t(best)] * (100 + uniqueness_ratio))
        unique = false;
    if (!unique || best == 0 || best == top) continue;  // at an end of the search the minimum may lie beyond it
    const double left_cost = cost[std::size_t(best - 1)], centre = cost[std::size_t(best)],
                 right_cost = cost[std::size_t(best + 1)];
    const double curvature = left_cost - 2 * centre + right_cost;
    const double offset = curvature > 0 ? 0.5 * (left_cost - right_cost) / curvature : 0.0;
    disparities[n] = float(best + offset);
  }
  return disparities;
}

}  // namespace vantage::robots
