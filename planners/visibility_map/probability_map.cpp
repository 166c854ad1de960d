#include "planners/visibility_map/probability_map.h"

#include "engine/evaluator.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace vantage::planners::visibility_map {

std::vector<PriorClass> prior_classes(const World& belief, const PresencePrior& prior) {
  const int nx = belief.dims().x(), ny = belief.dims().y(), nz = belief.dims().z();
  const std::size_t plane = std::size_t(nx) * ny;
  const auto key = [&](int x, int y, int z) { return (std::size_t(z) * ny + y) * nx + x; };
  std::vector<PriorClass> classes(plane * nz, PriorClass::other);
  if ((prior.layer_weight == 1.0 && prior.object_weight == 1.0) || prior.layer_height <= 0) return classes;
  // Supports: occupied below free, then only those with three flat neighbours (a lone hit on a wall's ragged
  // face or a speck of stereo noise is no surface).
  std::vector<std::uint8_t> open(plane * nz, 0), support(plane * nz, 0);
  for (int z = 0; z + 1 < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        open[key(x, y, z)] = belief.at({x, y, z}).is_solid() && belief.at({x, y, z + 1}).is_free();
  std::vector<std::size_t> supports_at(nz, 0);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (!open[key(x, y, z)]) continue;
        const int flat = (x > 0 && open[key(x - 1, y, z)]) + (x + 1 < nx && open[key(x + 1, y, z)]) +
                         (y > 0 && open[key(x, y - 1, z)]) + (y + 1 < ny && open[key(x, y + 1, z)]);
        if (flat >= 3) {
          support[key(x, y, z)] = 1;
          ++supports_at[z];
        }
      }
  const int reach = std::max(1, int(std::lround(prior.layer_height / belief.resolution())));
  const double voxel_area = belief.resolution() * belief.resolution();
  // near(x, y, z): a support within `reach` voxels across at height z (a square window, by running counts
  // along x, then along y).
  std::vector<std::uint8_t> near(plane * nz, 0);
  std::vector<int> row(std::size_t(std::max(nx, ny)) + 1);
  std::vector<std::uint8_t> across(plane);
  for (int z = 0; z < nz; ++z) {
    if (supports_at[z] == 0) continue;
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) row[x + 1] = row[x] + support[key(x, y, z)];
      for (int x = 0; x < nx; ++x)
        across[std::size_t(y) * nx + x] = row[std::min(nx, x + reach + 1)] - row[std::max(0, x - reach)] > 0;
    }
    for (int x = 0; x < nx; ++x) {
      for (int y = 0; y < ny; ++y) row[y + 1] = row[y] + across[std::size_t(y) * nx + x];
      for (int y = 0; y < ny; ++y) near[key(x, y, z)] = row[std::min(ny, y + reach + 1)] - row[std::max(0, y - reach)] > 0;
    }
  }
  // The layer: up to `reach` voxels above a nearby support, or, for an unknown voxel, above a plane; an occupied
  // layer voxel whose solid column ends in a support (a flat top) within `reach` above it is an object.
  for (int z = 1; z < nz; ++z) {
    bool above_plane = false;
    for (int below = std::max(0, z - reach); below < z; ++below)
      above_plane = above_plane || double(supports_at[below]) * voxel_area >= prior.plane_area;
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const Cell cell = belief.at({x, y, z});
        // The lowest support level within reach below (the surface this voxel would rest on).
        int support_level = -1;
        for (int below = std::max(0, z - reach); below < z && support_level < 0; ++below)
          if (near[key(x, y, below)]) support_level = below;
        const bool near_support = support_level >= 0;
        PriorClass& c = classes[key(x, y, z)];
        if (near_support && cell.is_solid()) {
          // Up through the solid column: an object when it ends in a support (its own flat top) within reach, at
          // least two voxels above the surface: a one-voxel bump is the surface's own roughness (stereo noise on
          // a floor makes patches of them), not something resting on it.
          bool topped = false;
          for (int up = z; up <= std::min(nz - 1, z + reach); ++up) {
            if (support[key(x, y, up)]) {
              topped = up - support_level >= 2;
              break;
            }
            if (!belief.at({x, y, up}).is_solid()) break;
          }
          c = topped ? PriorClass::object : PriorClass::layer;
        } else if (near_support || (above_plane && cell.label == Label::unknown)) {
          c = PriorClass::layer;
        }
      }
  }
  return classes;
}

ProbabilityMap::ProbabilityMap(const World& belief, const PresencePrior& prior)
    : dims_(belief.dims()),
      prior_(prior),
      evidence_(std::size_t(belief.voxel_count()), 1.0),
      weights_(evidence_.size(), 0.0),
      written_(evidence_.size(), 0.0f) {
  weigh(belief);
}

void ProbabilityMap::weigh(const World& belief) {
  const std::vector<PriorClass> classes = prior_classes(belief, prior_);
  const std::vector<double> per_object = prior_.object_mass > 0 ? object_shares(classes, prior_.object_mass)
                                                                 : std::vector<double>{};
  const auto prior_weight = [&](std::size_t k) {
    const PriorClass c = classes[k];
    if (c == PriorClass::object) return per_object.empty() ? prior_.object_weight : per_object[k];
    return c == PriorClass::layer ? prior_.layer_weight : 1.0;
  };
  total_ = 0;
  for (int z = 0; z < dims_.z(); ++z)
    for (int y = 0; y < dims_.y(); ++y)
      for (int x = 0; x < dims_.x(); ++x) {
        const std::size_t k = key({x, y, z});
        weights_[k] = belief.at({x, y, z}).is_free() ? 0.0 : evidence_[k] * prior_weight(k);
        total_ += weights_[k];
      }
}

std::vector<double> ProbabilityMap::object_shares(const std::vector<PriorClass>& classes, double mass) const {
  // Objects grown by a flood fill over object voxels within kObjectReach of one another; there are a few hundred
  // object voxels in a room, so the (2·reach + 1)³ neighbourhood per voxel costs nothing beside the classes.
  std::vector<double> share(classes.size(), 0.0);
  std::vector<std::uint8_t> reached(classes.size(), 0);
  std::vector<std::size_t> object, open;
  for (std::size_t first = 0; first < classes.size(); ++first) {
    if (classes[first] != PriorClass::object || reached[first]) continue;
    object.assign(1, first);
    open.assign(1, first);
    reached[first] = 1;
    while (!open.empty()) {
      const std::size_t k = open.back();
      open.pop_back();
      const int x = int(k % std::size_t(dims_.x())), y = int(k / std::size_t(dims_.x()) % std::size_t(dims_.y())),
                z = int(k / (std::size_t(dims_.x()) * std::size_t(dims_.y())));
      for (int dz = -kObjectReach; dz <= kObjectReach; ++dz)
        for (int dy = -kObjectReach; dy <= kObjectReach; ++dy)
          for (int dx = -kObjectReach; dx <= kObjectReach; ++dx) {
            const Eigen::Vector3i n(x + dx, y + dy, z + dz);
            if ((n.array() < 0).any() || (n.array() >= dims_.array()).any()) continue;
            const std::size_t nk = key(n);
            if (classes[nk] != PriorClass::object || reached[nk]) continue;
            reached[nk] = 1;
            object.push_back(nk);
            open.push_back(nk);
          }
    }
    for (const std::size_t k : object) share[k] = mass / double(object.size());
  }
  return share;
}

void ProbabilityMap::update(const World& belief, const robots::MapUpdate& seen, const std::vector<Detection>& detections,
                            const DetectorModel& model) {
  if (detections.empty()) {
    for (std::size_t k = 0; k < seen.hit_voxels.size(); ++k)
      evidence_[key(seen.hit_voxels[k])] *=
          1.0 - detection_chance(seen.hit_ranges[k], model);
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
          1.0 - detection_chance(seen.hit_ranges[k], model);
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
    for (const auto& [k, r] : ratio) evidence_[k] *= r;
  }
  // Keep the evidence inside a range whose products with the prior stay finite in float (the world's weight
  // layer): only its ratios matter.
  double largest = 0;
  for (double e : evidence_) largest = std::max(largest, e);
  if (largest > 1e30 || (largest > 0 && largest < 1e-30))
    for (double& e : evidence_) e /= largest;
  weigh(belief);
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
