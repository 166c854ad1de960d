// The simulated stereo head that sees as a real one: the ground truth rendered with its procedural texture
// (engine/surface_texture.h) from both rectified cameras, then the same matching and triangulation as real image
// pairs (robots/stereo_matching.h). The robot file's `stereo.simulation: rendered_images` picks it; the faster
// truth-depth simulation (robots/simulated_stereo.h) stays the default of the planners.
#pragma once

#include "robots/robot_description.h"
#include "robots/stereo.h"
#include "robots/stereo_source.h"

#include <vector>

namespace vantage::robots {

// The grey pair at these camera poses, with the left view's labels (what a simulated recogniser reports).
StereoImages render_stereo_pair(Evaluator& truth_renderer, const World& truth, const StereoHead& head,
                                const Pose& left_pose, const Pose& right_pose, LabelImage* left_labels = nullptr);

// A FrameSource for the simulated robot: render_stereo_pair → match_disparity → frame_from_disparity, every
// `pixel_stride`-th pixel each way; landmark ids from the left render.
class RenderedStereo : public FrameSource {
 public:
  // `truth_renderer` renders `truth`; both and `head` must outlive this.
  RenderedStereo(Evaluator& truth_renderer, const World& truth, const StereoHead& head, int pixel_stride = 2);
  StereoFrame capture(const Pose& left_pose, const Pose& right_pose) override;

 private:
  Evaluator& renderer_;
  const World& truth_;
  const StereoHead& head_;
  int stride_;
};

// A StereoSource (`vantage map --source sim:SCENE`): the rendered pairs along a list of left camera poses, the
// right camera `baseline` along the left one's x axis, one frame per 1/fps seconds from stamp 0.
class RenderedStereoStream : public StereoSource {
 public:
  RenderedStereoStream(Evaluator& truth_renderer, const World& truth, const StereoHead& head,
                       std::vector<Pose> left_poses, double fps);
  std::optional<StereoImages> next() override;
  std::optional<std::size_t> size() const override { return poses_.size(); }

 private:
  Evaluator& renderer_;
  const World& truth_;
  const StereoHead& head_;
  std::vector<Pose> poses_;
  double fps_;
  std::size_t next_ = 0;
};

}  // namespace vantage::robots
