// Where the target may be: p(v, t) over the voxels of the belief map (paper 000), the simulated detector, and
// the Bayes update after each recognition attempt.
//
// Sensor model (chosen here; the paper only says "merge the likelihoods, normalise"): a view detects a target
// at v with probability a(v) = P_d·g(range) when v was imaged (a voxel the stereo hit), g = eq. 1; a detection
// lands near the target (Gaussian, σ = location_sigma); a view raises a false detection with probability f,
// anywhere among the imaged voxels. So after a view with detections y_k of likelihood q_k:
//   L(v) ∝ (1 − a(v))·f/|imaged| + [v imaged]·Σ_k P_d·q_k·N(y_k; v)   (at most one detection is the
//   target's; a(v) = 0 where v was not imaged, so a detection raises only the voxels the view imaged),
// and after a view without: L(v) = 1 − P_d·g(range(v)) on the imaged voxels, 1 elsewhere. Free voxels cannot
// hold the target: p = 0 while they are free. The map keeps unnormalised weights w(v) (p = w / Σ w) so that an update touches only
// the voxels whose likelihood is not 1, and so only those bricks of the world's weight layer change.
#pragma once

#include "engine/world.h"
#include "robots/stereo.h"

#include <random>
#include <utility>
#include <vector>

namespace vantage::planners {

struct DetectorModel {
  double detection_probability = 0.9;  // P_d of the update's sensor model
  double false_rate = 0.05;            // f: false detections per view
  // The simulator returns a target it sees (min_pixels within range) with its eq. 1 likelihood, as the issue's
  // detector does. true: it also misses it, with probability 1 − P_d·eq1(range) (the update's own model, a
  // stricter test; see bench/RESULTS.md for both).
  bool simulate_misses = false;
  double location_sigma = 0.05;        // m
  int min_pixels = 10;                 // landmark pixels within the recognition range needed to see the target
  double min_range = 0.6, max_range = 2.6;
};

// Paper 000, eq. 1, p(c | v) at distance `range` for the model's [R_min, R_max] (the engine's recognition_weight).
double recognition_likelihood(double range, const DetectorModel& model);

struct Detection {
  Eigen::Vector3d position;
  double likelihood;  // eq. 1 at the detection's range
  bool false_alarm;   // simulation bookkeeping, not used by the update
};

// The simulated detector: reads the ground-truth landmark ids of the frame's points (target = `target_id`).
// `target_points`, when given, receives the number of the target's points within the recognition range (the
// target is in view when it reaches model.min_pixels), for the record.
std::vector<Detection> simulate_detections(const robots::StereoFrame& frame, std::uint16_t target_id,
                                           const DetectorModel& model, std::mt19937_64& rng,
                                           int* target_points = nullptr);

// The initial knowledge of where the target is (paper 000: "encoded in a discrete presence probability"; the
// paper does not say which). Objects rest on surfaces, and before the first view the only surface the robot
// knows is the floor it stands on: the non-free voxels whose centres lie less than `layer_height` above
// `floor_top` weigh `layer_weight` times as much as any other non-free voxel. layer_weight = 1 is the uniform
// prior. The layer only shapes the start: negative views drain it like any other voxel, so a target on a table
// is still found once the floor has been seen.
struct PresencePrior {
  double floor_top = 0;
  double layer_height = 0;
  double layer_weight = 1;
  double weight(double z) const { return z > floor_top && z - floor_top < layer_height ? layer_weight : 1.0; }
};

class ProbabilityMap {
 public:
  // Over the non-free voxels of `belief`, in proportion to prior.weight (uniform by default).
  explicit ProbabilityMap(const World& belief, const PresencePrior& prior = {});
  void update(const World& belief, const robots::MapUpdate& seen, const Eigen::Vector3d& camera_centre,
              const std::vector<Detection>& detections, const DetectorModel& model);
  double probability(const Eigen::Vector3i& voxel) const { return weights_[key(voxel)] / total_; }
  double total_weight() const { return total_; }
  Eigen::Vector3i most_probable() const;
  // `count` draws from p by systematic sampling (one uniform offset `u` in [0, 1), then evenly spaced steps of
  // 1/count along the cumulative distribution in voxel index order), merged per voxel: each pair is a voxel
  // and the probability its draws stand for (a multiple of 1/count). Unbiased for any Σ_v p(v)·f(v), with far
  // less spread than independent draws; a voxel with p ≥ 1/count is always drawn.
  std::vector<std::pair<Eigen::Vector3i, double>> systematic_sample(std::size_t count, double u) const;
  // Σ p over the voxels within `radius` voxels (Chebyshev) of `voxel`.
  double mass_near(const Eigen::Vector3i& voxel, int radius) const;
  // Writes w(v) into the world's weight layer where it changed since the last call (all of it the first time).
  void write_weights(World& belief);
  // Σ p over each x, y column, for the top-down picture.
  std::vector<double> column_mass() const;

 private:
  std::size_t key(const Eigen::Vector3i& v) const {
    return (std::size_t(v.z()) * dims_.y() + v.y()) * dims_.x() + v.x();
  }
  Eigen::Vector3i dims_;
  std::vector<double> weights_;
  // The weight a voxel had when it became free (p = 0 there): the occupancy map can turn a free voxel occupied
  // again (later hits outvote earlier misses), and it then gets back what it had, not zero for ever.
  std::vector<double> held_;
  std::vector<float> written_;
  bool written_once_ = false;
  double total_ = 0;
};

}  // namespace vantage::planners
