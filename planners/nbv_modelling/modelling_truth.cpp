#include "planners/nbv_modelling/modelling_truth.h"

#include "planners/nbv_modelling/object_modelling.h"

#include <nlohmann/json.hpp>

#include <tuple>

namespace vantage::planners::nbv_modelling {

World initial_belief(const World& truth, const ModellingParameters& parameters) {
  World belief(truth.origin(), truth.resolution(), truth.dims(), Cell::free());
  for (int z = 0; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x)
        if (const Cell c = truth.at({x, y, z}); !c.is_free()) belief.set({x, y, z}, c.is_solid() ? Cell::occupied() : c);
  const auto [lo, hi] = grid_voxels(truth, parameters.grid);
  belief.fill(lo, hi, Cell::unknown());
  return belief;
}

ModellingScorer::ModellingScorer(const World& truth, const ModellingParameters& parameters) : truth_(truth) {
  std::tie(lo_, hi_) = grid_voxels(truth, parameters.grid);
}

nlohmann::json ModellingScorer::score(const nlohmann::json&, const robots::BeliefMap& map) const {
  const World& belief = map.world();
  std::int64_t surface = 0, observed = 0, falsely_occupied = 0;
  for (int z = lo_.z(); z < hi_.z(); ++z)
    for (int y = lo_.y(); y < hi_.y(); ++y)
      for (int x = lo_.x(); x < hi_.x(); ++x) {
        const Eigen::Vector3i v(x, y, z);
        const bool solid = truth_.at(v).is_solid(), believed_solid = belief.at(v).is_solid();
        if (!solid && believed_solid) ++falsely_occupied;
        if (!solid || !has_free_neighbour(truth_, v)) continue;
        ++surface;
        observed += believed_solid;
      }
  return {{"true_surface_voxels", surface},
          {"observed_true_surface", surface > 0 ? double(observed) / double(surface) : 0.0},
          {"falsely_occupied_voxels", falsely_occupied}};
}

}  // namespace vantage::planners::nbv_modelling
