#include "planners/visibility_map/detector.h"

#include "engine/evaluator.h"

namespace vantage::planners::visibility_map {

double recognition_likelihood(double range, const DetectorModel& model) {
  return recognition_weight(model.min_range, model.max_range, range);
}

double detection_chance(double range, const DetectorModel& model) {
  if (range < model.min_range || range > model.max_range) return 0.0;
  return model.detection_probability * recognition_likelihood(range, model);
}

SimulatedDetector::SimulatedDetector(std::uint16_t target_id, const DetectorModel& model, std::uint64_t seed)
    : target_id_(target_id), model_(model), rng_(seed) {}

std::vector<Detection> SimulatedDetector::detect(const robots::StereoFrame& frame) {
  const DetectorModel& model = model_;
  std::vector<Detection> detections;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d centre = frame.left_pose.translation();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double range_sum = 0;
  int count = 0;
  for (std::size_t k = 0; k < frame.points.size(); ++k) {
    if (frame.point_landmarks[k] != target_id_) continue;
    const double range = (frame.points[k] - centre).norm();
    if (range < model.min_range || range > model.max_range) continue;
    sum += frame.points[k];
    range_sum += range;
    ++count;
  }
  target_points_ = count;
  // Decide the true detection and the false one with separate draws so that one seed gives one sequence.
  const double draw_true = uniform(rng_), draw_false = uniform(rng_);
  if (count >= model.min_pixels) {
    // The target is seen at the mean range of its points, which all lie in the recognition range (the range of
    // their centroid may not: a box close by has its centroid nearer than its faces).
    const Eigen::Vector3d position = sum / count;
    const double range = range_sum / count;
    if (!model.simulate_misses || draw_true < detection_chance(range, model))
      detections.push_back({position, recognition_likelihood(range, model), false});
  }
  if (draw_false < model.false_rate && !frame.points.empty()) {
    const std::size_t k = std::size_t(uniform(rng_) * double(frame.points.size())) % frame.points.size();
    const double range = (frame.points[k] - centre).norm();
    if (range >= model.min_range && range <= model.max_range)
      detections.push_back({frame.points[k], recognition_likelihood(range, model), true});
  }
  detections_ = detections;
  return detections;
}

}  // namespace vantage::planners::visibility_map
