#include "planners/visibility_map/search_truth.h"

#include "engine/error.h"

#include <limits>

namespace vantage::planners::visibility_map {

std::vector<Eigen::Vector3i> target_voxels(const World& truth, int target_id) {
  std::vector<Eigen::Vector3i> voxels;
  for (int z = 0; z < truth.dims().z(); ++z)
    for (int y = 0; y < truth.dims().y(); ++y)
      for (int x = 0; x < truth.dims().x(); ++x) {
        const Cell c = truth.at({x, y, z});
        if (c.label == Label::landmark && c.landmark_id == target_id) voxels.push_back({x, y, z});
      }
  if (voxels.empty()) throw InputError("", 0, "target_id", std::to_string(target_id), "a scene holding the target landmark");
  return voxels;
}

void check_start_in_free_space(const World& truth, const robots::RobotDescription& robot, const SearchParameters& p) {
  const auto voxel = truth.voxel_at({p.start_x, p.start_y, robot.camera_heights[0]});
  if (!voxel || truth.at(*voxel).is_solid())
    throw InputError("", 0, "start_x", quote_number(p.start_x) + "," + quote_number(p.start_y),
                     "a start (start_x, start_y) in free space");
}

SearchScorer::SearchScorer(const World& truth, int target_id) : truth_(truth), targets_(target_voxels(truth, target_id)) {}

nlohmann::json SearchScorer::score(const nlohmann::json& outcome, const robots::BeliefMap&) const {
  const auto& e = outcome.at("estimate_voxel");
  if (e.is_null())  // no one most probable place: nothing to be near the truth
    return {{"found_at_truth", false}, {"estimate_error_m", nullptr}, {"target_voxels", targets_.size()}};
  const Eigen::Vector3i best(e.at(0).get<int>(), e.at(1).get<int>(), e.at(2).get<int>());
  bool near = false;
  double error = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& v : targets_) {
    near = near || (v - best).cwiseAbs().maxCoeff() <= 1;
    error = std::min(error, (truth_.centre(v) - truth_.centre(best)).norm());
  }
  return {{"found_at_truth", outcome.at("found").get<bool>() && near}, {"estimate_error_m", error},
          {"target_voxels", targets_.size()}};
}

}  // namespace vantage::planners::visibility_map
