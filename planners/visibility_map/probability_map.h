// Where the target may be: p(v, t) over the voxels of the belief map (paper 000), and the Bayes update after
// each recognition attempt (the detector: planners/visibility_map/detector.h).
//
// Sensor model (chosen here; the paper only says "merge the likelihoods, normalise"): a view detects a target
// at v with probability a(v) = detection_chance(range) = P_d·g(range) when v was imaged (a voxel the stereo hit)
// within the recognition range [R_min, R_max] (0 outside it), g = eq. 1; a detection
// lands near the target (Gaussian, σ = location_sigma); a view raises a false detection with probability f,
// anywhere among the imaged voxels. So after a view with detections y_k of likelihood q_k:
//   L(v) ∝ (1 − a(v))·f/|imaged| + [v imaged]·Σ_k P_d·q_k·N(y_k; v)   (at most one detection is the
//   target's; a(v) = 0 where v was not imaged, so a detection raises only the voxels the view imaged),
// and after a view without: L(v) = 1 − a(v) on the imaged voxels, 1 elsewhere. Free voxels cannot hold the
// target: p = 0 while they are free. The map keeps unnormalised weights w(v) = prior(v)·evidence(v) (p = w / Σ w)
// and writes into the world's weight layer only those that changed, so only those bricks change.
#pragma once

#include "engine/world.h"
#include "planners/visibility_map/detector.h"
#include "robots/map_update.h"

#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

namespace vantage::planners::visibility_map {

// What the robot knows of where objects rest, before any evidence (paper 000: "encoded in a discrete presence
// probability"; the paper does not say which). Objects rest on horizontal surfaces, and the robot finds those in
// its own map as it goes: a *support* is an occupied voxel with a free voxel above it whose flat neighbourhood
// agrees (at least 3 of its 4 horizontal neighbours are supports too). Three classes of non-free voxel:
//  - layer: up to `layer_height` above a support, within `layer_height` of it across; and, for unknown voxels,
//    up to `layer_height` above a *plane*, a height at which the map holds `plane_area` of support (the floor, a
//    row of tables), which runs on under what is not seen yet. Weight `layer_weight`.
//  - object: an occupied layer voxel whose solid column ends in a support (a flat top) at most `layer_height`
//    above it and at least two voxels above the surface below: something small resting on a support (a wall, a
//    table leg or a cabinet rises higher). Weight `object_weight` per voxel, or `object_mass` per object.
//  - every other non-free voxel: weight 1.
// Nothing here knows where a scene keeps its target, or how high its floor is; weights of 1 are the uniform
// prior. The classes are derived again from the map after every view; the evidence of the views multiplies them.
struct PresencePrior {
  double layer_height = 0.3;  // m: how far above its support a resting object reaches
  double layer_weight = 1;    // 1 (and object_weight 1): uniform
  double object_weight = 1;
  double plane_area = 1.0;    // m² of support at one height that make it a plane
  // > 0: each object (its object voxels that lie within kObjectReach voxels of one another) weighs this much in
  // all, shared among its voxels, in place of object_weight per voxel. Per voxel, a 30 cm box the stereo map
  // holds as 255 voxels outweighed the 15 cm target it held as 10 by 25 times; per object they weigh alike.
  double object_mass = 0;
};

// Object voxels this close (Chebyshev, in voxels) belong to one object: the stereo map leaves a voxel or two of
// a small object's surface unseen, and the target came out as two pieces of five voxels.
inline constexpr int kObjectReach = 2;

enum class PriorClass : std::uint8_t { other = 0, layer = 1, object = 2 };

// Per voxel of `belief` (index (z·ny + y)·nx + x): its class under `prior`.
std::vector<PriorClass> prior_classes(const World& belief, const PresencePrior& prior);

class ProbabilityMap {
 public:
  // Over the non-free voxels of `belief`, in proportion to the prior (uniform by default).
  explicit ProbabilityMap(const World& belief, const PresencePrior& prior = {});
  // Folds in one view (its imaged voxels `seen`, its detections) and derives the prior again from `belief`.
  void update(const World& belief, const robots::MapUpdate& seen, const std::vector<Detection>& detections,
              const DetectorModel& model);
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
  // w(v) = 0 where the belief is free, else prior(v)·evidence(v).
  void weigh(const World& belief);
  // Per voxel (key order): for each object voxel of `classes`, `mass` divided among the voxels of its object.
  std::vector<double> object_shares(const std::vector<PriorClass>& classes, double mass) const;

  Eigen::Vector3i dims_;
  PresencePrior prior_;
  // The product of the views' likelihood ratios. It is kept apart from the prior, which changes as the map
  // grows, and it survives a voxel's being free for a while: the occupancy map can turn a free voxel occupied
  // again (later hits outvote earlier misses), and it then gets back what it had, not zero for ever.
  std::vector<double> evidence_;
  std::vector<double> weights_;
  std::vector<float> written_;
  bool written_once_ = false;
  double total_ = 0;
};

}  // namespace vantage::planners::visibility_map
