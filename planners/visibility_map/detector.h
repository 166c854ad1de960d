// The target detector of the object search (paper 000): the model the Bayes update assumes, and the simulated
// detector that stands in for a recogniser.
#pragma once

#include "robots/stereo.h"

#include <cstdint>
#include <random>
#include <vector>

namespace vantage::planners::visibility_map {

struct DetectorModel {
  double detection_probability = 0.9;  // P_d of the update's sensor model
  double false_rate = 0.05;            // f: false detections per view
  // The simulator sees a target with min_pixels points within range. true (SearchParameters' default): it reports
  // it with probability detection_chance(range), the update's own model, and misses it otherwise; false: it
  // always reports it (kinder than the model the update assumes).
  bool simulate_misses = false;
  double location_sigma = 0.05;        // m
  int min_pixels = 10;                 // landmark pixels within the recognition range needed to see the target
  double min_range = 0.6, max_range = 2.6;
};

// Paper 000, eq. 1, p(c | v) at distance `range` for the model's [R_min, R_max] (the engine's recognition_weight).
double recognition_likelihood(double range, const DetectorModel& model);
// The chance that the detector reports a target it images at `range`: P_d·eq. 1 within [R_min, R_max], 0 outside,
// where it recognises nothing. The Bayes update and the simulated detector both use this one.
double detection_chance(double range, const DetectorModel& model);

struct Detection {
  Eigen::Vector3d position;
  double likelihood;  // eq. 1 at the detection's range
  bool false_alarm;   // simulation bookkeeping, not used by the update (always false from a real recogniser)
};

// What recognises the target in a frame: a real recogniser, or the simulated one below.
class TargetDetector {
 public:
  virtual ~TargetDetector() = default;
  virtual std::vector<Detection> detect(const robots::StereoFrame& frame) = 0;
};

// The simulated detector: reads the frame's ground-truth landmark ids (target = `target_id`), which simulated
// stereo sources fill in. It keeps what only a simulation knows (the target's points in view, which detections
// were false alarms) for the record; the planner never reads it.
class SimulatedDetector : public TargetDetector {
 public:
  SimulatedDetector(std::uint16_t target_id, const DetectorModel& model, std::uint64_t seed);
  std::vector<Detection> detect(const robots::StereoFrame& frame) override;
  // Of the last frame: the target's points within the recognition range (in view from model.min_pixels on),
  // and its detections (false_alarm tells them apart).
  int target_points() const { return target_points_; }
  const std::vector<Detection>& detections() const { return detections_; }

 private:
  std::uint16_t target_id_;
  DetectorModel model_;
  std::mt19937_64 rng_;
  int target_points_ = 0;
  std::vector<Detection> detections_;
};

}  // namespace vantage::planners::visibility_map
