// The rating of a candidate batch (eq. 3, RF = λ_DP·DP + λ_NI·NI − λ_MC·MC) by branch and bound (ours; the
// paper rates every candidate).
//
// DP and NI without occlusion are upper bounds of the true ones, and cost only the enumeration of the voxels
// in view, not a visibility test per voxel (which was ~60 % of the rating). So the whole batch is bounded in
// one engine call first, then candidates are rated exactly in the order of their bound until no unrated bound
// reaches the best exact RF: the best candidate is the one rating every candidate would choose (rate_all does
// that, and the tests compare the two), usually after a handful of exact ratings instead of ~1000. The bound
// holds for λ_DP, λ_NI >= 0; with a negative one every candidate is rated.
#pragma once

#include "engine/evaluator.h"
#include "planners/view_planner.h"
#include "planners/visibility_map/visibility_map.h"

#include <optional>
#include <vector>

namespace vantage::planners::visibility_map {

struct RatedCandidate {
  const Candidate* candidate = nullptr;
  Eigen::Vector2i cell{0, 0};  // its navigation cell
  double mc = 0;
  double dp = 0, ni = 0, rf = 0;  // the bound until rated exactly
};

struct RatingWeights {
  double lambda_dp = 0, lambda_ni = 0, lambda_mc = 0;
  double total_weight = 0;       // Σ w(v) of the belief's weight layer: DP = weighted_sum / this
  std::int64_t unknown = 0;      // unknown voxels of the belief: NI = unknown_voxels / this
};

class BoundedRating {
 public:
  // Bounds every candidate (poses[k] is the left-camera pose of candidates[k]) in one engine call; those whose
  // pose the engine cannot score drop out.
  BoundedRating(Evaluator& evaluator, const Camera& camera, const std::vector<RatedCandidate>& candidates,
                const std::vector<Pose>& poses, const RatingWeights& weights, bool rate_all);
  // The best candidate not rejected, rated exactly (ties to the earlier candidate); nothing when none is left,
  // or when `termination` is reached before the best is certain (then terminated() is true). `spent`: the
  // evaluations this plan made before this rating's own, which count towards the same budget.
  std::optional<std::size_t> best(const Termination& termination, std::int64_t spent = 0);
  void reject(std::size_t i) { rejected_[i] = 1; }
  const RatedCandidate& operator[](std::size_t i) const { return usable_[i]; }
  std::size_t rateable() const { return usable_.size(); }
  std::size_t rated_exactly() const;
  std::int64_t evaluations() const { return evaluations_; }
  bool terminated() const { return terminated_; }

 private:
  void rate(const ViewCounts& counts, RatedCandidate& r) const;
  std::optional<std::size_t> best_exact() const;

  Evaluator& evaluator_;
  const Camera& camera_;
  RatingWeights weights_;
  EvaluateOptions exact_;
  std::vector<RatedCandidate> usable_;  // rateable candidates, in candidate order
  std::vector<Pose> poses_;
  std::vector<double> bound_;
  std::vector<std::size_t> by_bound_;
  std::vector<std::uint8_t> is_exact_, rejected_;
  std::size_t next_unrated_ = 0;  // into by_bound_
  std::int64_t evaluations_ = 0;
  bool terminated_ = false;
};

}  // namespace vantage::planners::visibility_map
