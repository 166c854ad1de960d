#include "planners/visibility_map/probability_map.h"

#include "engine/evaluator.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace vantage::planners::visibility_map {

ProbabilityMap::ProbabilityMap(const World& belief, const PresencePrior& prior)
    : dims_(belief.dims()),
      weights_(std::size_t(belief.voxel_count()), 0.0),
      held_(weights_.size(), 0.0),
      written_(weights_.size(), 0.0f) {
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x)
        (belief.at({x, y, z}).is_free() ? held_ : weights_)[key({x, y, z})] = prior.weight(belief.centre({x, y, z}).z());
  total_ = 0;
  for (double w : weights_) total_ += w;
}

void ProbabilityMap::update(const World& belief, const robots::MapUpdate& seen, const Eigen::Vector3d& camera_centre,
                            const std::vector<Detection>& detections, const DetectorModel& model) {
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x) {
        const std::size_t k = key({x, y, z});
        if (belief.at({x, y, z}).is_free()) {
          if (weights_[k] > 0) held_[k] = weights_[k];
          weights_[k] = 0.0;
        } else if (held_[k] > 0) {
          weights_[k] = held_[k];
          held_[k] = 0.0;
        }
      }
  if (detections.empty()) {
    for (std::size_t k = 0; k < seen.hit_voxels.size(); ++k)
      weights_[key(seen.hit_voxels[k])] *=
          1.0 - model.detection_probability * recognition_likelihood(seen.hit_ranges[k], model);
  } else {
    // The simulator raises at most one true detection per view, so the likelihood is a sum over which
    // detection (if any) the target made: L(v) ∝ (1 − a(v))·f/|imaged| + [v imaged]·Σ_k P_d·q_k·N(y_k; v); divided
    // by the constant f/|imaged| of a voxel not imaged, the ratio is
    //   imaged: (1 − a(v)) + Σ_k P_d·q_k·kernel_k(v) / floor;   not imaged: 1.
    // The first term is the negative information of the rest of the view (the earlier version dropped it, so a
    // view with a detection taught nothing about the other imaged voxels); the sum (rather than a product over
    // detections) is what "at most one true detection" gives.
    const double floor = std::max(model.false_rate, 1e-6) / double(std::max<std::size_t>(1, seen.hit_voxels.size()));
    const double res = belief.resolution(), s = model.location_sigma;
    const double norm = std::pow(2 * 3.14159265358979 * s * s, 1.5) / (res * res * res);  // Σ of the kernel over voxels
    std::unordered_map<std::size_t, double> ratio;
    for (std::size_t k = 0; k < seen.hit_voxels.size(); ++k)
      ratio[key(seen.hit_voxels[k])] =
          1.0 - model.detection_probability * recognition_likelihood(seen.hit_ranges[k], model);
    for (const Detection& d : detections) {
      const int reach = int(std::ceil(4 * s / res));
      const auto centre_voxel = belief.voxel_at(d.position);
      if (!centre_voxel) continue;
      for (int dz = -reach; dz <= reach; ++dz)
        for (int dy = -reach; dy <= reach; ++dy)
          for (int dx = -reach; dx <= reach; ++dx) {
            const Eigen::Vector3i v = *centre_voxel + Eigen::Vector3i(dx, dy, dz);
            if (!belief.contains(v)) continue;
            // Only an imaged voxel can have made the detection (a(v) = 0 elsewhere). Spreading it over hidden
            // voxels too (the inside of the floor under a false detection) left mass that no later view could
            // drain, and a single false detection ended a search at the wrong place.
            const auto it = ratio.find(key(v));
            if (it == ratio.end()) continue;
            const double r2 = (belief.centre(v) - d.position).squaredNorm();
            it->second += model.detection_probability * d.likelihood * std::exp(-r2 / (2 * s * s)) / norm / floor;
          }
    }
    for (const auto& [k, r] : ratio) weights_[k] *= r;
  }
  (void)camera_centre;
  total_ = 0;
  double largest = 0;
  for (double w : weights_) {
    total_ += w;
    largest = std::max(largest, w);
  }
  // Keep the weights inside float range for the world's weight layer.
  if (largest > 1e30 || (largest > 0 && largest < 1e-30)) {
    for (double& w : weights_) w /= largest;
    for (double& w : held_) w /= largest;
    total_ /= largest;
  }
}

std::optional<Eigen::Vector3i> ProbabilityMap::most_probable() const {
  if (weights_.empty() || !(total_ > 0)) return std::nullopt;
  std::size_t best = 0;
  for (std::size_t k = 1; k < weights_.size(); ++k)
    if (weights_[k] > weights_[best]) best = k;
  const auto voxel_of = [&](std::size_t k) {
    return Eigen::Vector3i{int(k % std::size_t(dims_.x())), int((k / std::size_t(dims_.x())) % std::size_t(dims_.y())),
                           int(k / (std::size_t(dims_.x()) * dims_.y()))};
  };
  const Eigen::Vector3i first = voxel_of(best);
  for (std::size_t k = best + 1; k < weights_.size(); ++k)
    if (weights_[k] == weights_[best] && (voxel_of(k) - first).cwiseAbs().maxCoeff() > 1) return std::nullopt;
  return first;
}

std::vector<std::pair<Eigen::Vector3i, double>> ProbabilityMap::systematic_sample(std::size_t count, double u) const {
  std::vector<std::pair<Eigen::Vector3i, double>> out;
  if (count == 0 || !(total_ > 0)) return out;
  const double step = total_ / double(count);
  double next = u * step, cumulative = 0;
  std::size_t drawn = 0;
  for (std::size_t k = 0; k < weights_.size() && drawn < count; ++k) {
    cumulative += weights_[k];
    int draws = 0;
    for (; next < cumulative && drawn < count; ++drawn, ++draws) next += step;
    if (draws == 0) continue;
    out.push_back({{int(k % std::size_t(dims_.x())), int((k / std::size_t(dims_.x())) % std::size_t(dims_.y())),
                    int(k / (std::size_t(dims_.x()) * dims_.y()))},
                   double(draws) / double(count)});
  }
  return out;
}

double ProbabilityMap::mass_near(const Eigen::Vector3i& voxel, int radius) const {
  double mass = 0;
  for (int dz = -radius; dz <= radius; ++dz)
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const Eigen::Vector3i v = voxel + Eigen::Vector3i(dx, dy, dz);
        if ((v.array() >= 0).all() && (v.array() < dims_.array()).all()) mass += weights_[key(v)];
      }
  return total_ > 0 ? mass / total_ : 0.0;
}

void ProbabilityMap::write_weights(World& belief) {
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x) {
        const std::size_t k = key({x, y, z});
        const float w = float(weights_[k]);
        if (written_once_ && w == written_[k]) continue;
        belief.set_weight({x, y, z}, w);
        written_[k] = w;
      }
  written_once_ = true;
}

std::vector<double> ProbabilityMap::column_mass() const {
  std::vector<double> mass(std::size_t(dims_.x()) * dims_.y(), 0.0);
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x)
        mass[std::size_t(y) * dims_.x() + x] += total_ > 0 ? weights_[key({x, y, z})] / total_ : 0.0;
  return mass;
}

}  // namespace vantage::planners::visibility_map
