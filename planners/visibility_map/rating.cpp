#include "planners/visibility_map/rating.h"

#include <algorithm>
#include <numeric>

namespace vantage::planners::visibility_map {

BoundedRating::BoundedRating(Evaluator& evaluator, const Camera& camera, const std::vector<RatedCandidate>& candidates,
                             const std::vector<Pose>& poses, const RatingWeights& weights, bool rate_all)
    : evaluator_(evaluator), camera_(camera), weights_(weights) {
  exact_ = {.volumetric = true, .range_weighting = RangeWeighting::gaussian, .pixel_counts = false};
  rate_all = rate_all || weights.lambda_dp < 0 || weights.lambda_ni < 0;
  EvaluateOptions bound_options = exact_;
  bound_options.occlusion = rate_all;  // rating all: the "bounds" are the exact values
  const std::vector<ViewCounts> bounds = evaluator_.evaluate(camera_, poses, bound_options);
  evaluations_ += std::int64_t(poses.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (bounds[k].status != PoseStatus::ok) continue;
    RatedCandidate r = candidates[k];
    rate(bounds[k], r);
    usable_.push_back(r);
    bound_.push_back(r.rf);
    poses_.push_back(poses[k]);
  }
  by_bound_.resize(usable_.size());
  std::iota(by_bound_.begin(), by_bound_.end(), std::size_t(0));
  std::stable_sort(by_bound_.begin(), by_bound_.end(), [&](std::size_t a, std::size_t b) { return bound_[a] > bound_[b]; });
  is_exact_.assign(usable_.size(), rate_all ? 1 : 0);
  rejected_.assign(usable_.size(), 0);
  next_unrated_ = rate_all ? usable_.size() : 0;
}

void BoundedRating::rate(const ViewCounts& counts, RatedCandidate& r) const {
  r.dp = weights_.total_weight > 0 ? counts.weighted_sum / weights_.total_weight : 0.0;
  r.ni = weights_.unknown > 0 ? double(counts.unknown_voxels) / double(weights_.unknown) : 0.0;
  r.rf = weights_.lambda_dp * r.dp + weights_.lambda_ni * r.ni - weights_.lambda_mc * r.mc;
}

std::optional<std::size_t> BoundedRating::best_exact() const {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < usable_.size(); ++i)
    if (is_exact_[i] && !rejected_[i] && (!best || usable_[i].rf > usable_[*best].rf)) best = i;
  return best;
}

std::optional<std::size_t> BoundedRating::best(const Termination& termination, std::int64_t spent) {
  const std::size_t chunk = 8;  // exact ratings per engine call: enough to keep every thread busy
  std::optional<std::size_t> best = best_exact();
  // Rate on while an unrated candidate's bound reaches the best exact RF (>=, so that ties are rated too).
  while (next_unrated_ < by_bound_.size() && (!best || bound_[by_bound_[next_unrated_]] >= usable_[*best].rf)) {
    if (termination.reached(spent + evaluations_)) {
      terminated_ = true;
      return std::nullopt;
    }
    std::vector<std::size_t> batch;
    std::vector<Pose> batch_poses;
    while (next_unrated_ < by_bound_.size() && batch.size() < chunk) {
      batch.push_back(by_bound_[next_unrated_++]);
      batch_poses.push_back(poses_[batch.back()]);
    }
    const std::vector<ViewCounts> counts = evaluator_.evaluate(camera_, batch_poses, exact_);
    evaluations_ += std::int64_t(batch.size());
    for (std::size_t j = 0; j < batch.size(); ++j) {
      rate(counts[j], usable_[batch[j]]);
      is_exact_[batch[j]] = 1;
    }
    best = best_exact();
  }
  return best;
}

std::size_t BoundedRating::rated_exactly() const { return std::size_t(std::count(is_exact_.begin(), is_exact_.end(), 1)); }

}  // namespace vantage::planners::visibility_map
