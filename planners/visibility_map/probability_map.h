// Where the target may be: p(v, t) over the voxels of the belief map (paper 000), and the Bayes update after
// each recognition attempt (the detector: planners/visibility_map/detector.h).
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
#include "planners/visibility_map/detector.h"
#include "robots/map_update.h"

#include <optional>
#include <random>
#include <utility>
#include <vector>

namespace vantage::planners::visibility_map {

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
  // The voxel of the largest p (the first in index order among equals); none when there is no mass or when voxels
  // more than one voxel apart share the largest p (a uniform prior, a region no view has reached yet): there is
  // then no one most probable place, and the first in index order would be a corner of the grid.
  std::optional<Eigen::Vector3i> most_probable() const;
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

}  // namespace vantage::planners::visibility_map
