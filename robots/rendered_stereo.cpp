#include "robots/rendered_stereo.h"

#include "engine/surface_texture.h"
#include "robots/stereo_matching.h"

namespace vantage::robots {

namespace {

cv::Mat to_mat(const GreyImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data())).clone();
}

}  // namespace

StereoImages render_stereo_pair(Evaluator& truth_renderer, const World& truth, const StereoHead& head,
                                const Pose& left_pose, const Pose& right_pose, LabelImage* left_labels) {
  StereoImages images;
  const LabelImage left = truth_renderer.render(head.camera, left_pose);
  images.left = to_mat(shade_texture(truth, head.camera, left_pose, left));
  images.right = to_mat(render_grey(truth_renderer, truth, head.camera, right_pose));
  images.left_pose = left_pose;
  if (left_labels) *left_labels = left;
  return images;
}

RenderedStereo::RenderedStereo(Evaluator& truth_renderer, const World& truth, const StereoHead& head, int pixel_stride)
    : renderer_(truth_renderer), truth_(truth), head_(head), stride_(std::max(1, pixel_stride)) {}

StereoFrame RenderedStereo::capture(const Pose& left_pose, const Pose& right_pose) {
  LabelImage labels;
  const StereoImages images = render_stereo_pair(renderer_, truth_, head_, left_pose, right_pose, &labels);
  const cv::Mat disparity = match_disparity(images.left, images.right, head_.matching);
  StereoFrame frame = frame_from_disparity(disparity, head_, left_pose, stride_, &labels);
  frame.left_grey = images.left;
  frame.right_grey = images.right;
  return frame;
}

RenderedStereoStream::RenderedStereoStream(Evaluator& truth_renderer, const World& truth, const StereoHead& head,
                                           std::vector<Pose> left_poses, double fps)
    : renderer_(truth_renderer), truth_(truth), head_(head), poses_(std::move(left_poses)), fps_(fps) {}

std::optional<StereoImages> RenderedStereoStream::next() {
  if (next_ == poses_.size()) return std::nullopt;
  const std::size_t k = next_++;
  const Pose& left_pose = poses_[k];
  StereoImages images = render_stereo_pair(renderer_, truth_, head_, left_pose, right_camera_of(head_, left_pose));
  images.stamp = double(k) / fps_;
  images.name = std::to_string(k);
  return images;
}

}  // namespace vantage::robots
