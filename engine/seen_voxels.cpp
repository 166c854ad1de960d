#include "engine/seen_voxels.h"

#include <optional>
#include <stdexcept>
#include <string>

namespace vantage {

SeenVoxels::SeenVoxels(const World& world)
    : dims_(world.dims()),
      brick_dims_((world.dims().array() + kBrickEdge - 1) / kBrickEdge),
      slot_(std::size_t(world.brick_count()), -1) {}

void SeenVoxels::insert(const Eigen::Vector3i& voxel) {
  if ((voxel.array() < 0).any() || (voxel.array() >= dims_.array()).any())
    throw std::out_of_range("SeenVoxels: voxel (" + std::to_string(voxel.x()) + ", " + std::to_string(voxel.y()) +
                            ", " + std::to_string(voxel.z()) + ") outside the world");
  const Eigen::Vector3i brick = voxel / kBrickEdge;
  const std::size_t b = (std::size_t(brick.z()) * brick_dims_.y() + brick.y()) * brick_dims_.x() + brick.x();
  if (slot_[b] < 0) {
    slot_[b] = std::int32_t(bits_.size() / kWordsPerBrick);
    bits_.resize(bits_.size() + kWordsPerBrick, 0);
  }
  const int offset = World::brick_offset(voxel);
  std::uint64_t& word = bits_[std::size_t(slot_[b]) * kWordsPerBrick + std::size_t(offset >> 6)];
  const std::uint64_t mask = std::uint64_t(1) << (offset & 63);
  size_ += (word & mask) == 0;
  word |= mask;
}

void SeenVoxels::insert(std::span<const Eigen::Vector3i> voxels) {
  for (const Eigen::Vector3i& v : voxels) insert(v);
}

bool SeenVoxels::contains(const Eigen::Vector3i& voxel) const {
  if ((voxel.array() < 0).any() || (voxel.array() >= dims_.array()).any()) return false;
  const Eigen::Vector3i brick = voxel / kBrickEdge;
  const std::uint64_t* bits =
      brick_bits(std::int64_t((std::size_t(brick.z()) * brick_dims_.y() + brick.y()) * brick_dims_.x() + brick.x()));
  return bits && bit(bits, World::brick_offset(voxel));
}

namespace {

void check_shape(const SeenVoxels& seen, const World& world) {
  if (seen.dims() != world.dims()) throw std::invalid_argument("SeenVoxels: the set is not shaped like the world");
}

}  // namespace

std::vector<PoseStatus> add_seen(SeenVoxels& seen, Evaluator& evaluator, const Camera& camera, std::span<const Pose> poses,
                                 EvaluateOptions options) {
  options.volumetric = true;
  options.pixel_counts = false;
  options.list_counted = true;
  options.seen = &seen;  // what is already in needs no listing
  // One view at a time: only one view's list is held, and each view lists only what the views before it missed.
  std::vector<PoseStatus> status;
  for (const Pose& pose : poses) {
    std::vector<ViewCounts> counts = evaluator.evaluate(camera, std::span<const Pose>(&pose, 1), options);
    status.push_back(counts.front().status);
    seen.insert(counts.front().counted_voxels);
  }
  return status;
}

std::vector<GreedyPick> greedy_views(Evaluator& evaluator, const World& world, const Camera& camera,
                                     std::span<const Pose> candidates, std::size_t k, GreedyGain gain,
                                     EvaluateOptions options, const std::function<void(const GreedyPick&)>& on_pick) {
  if (options.seen) check_shape(*options.seen, world);
  SeenVoxels seen = options.seen ? *options.seen : SeenVoxels(world);
  options.volumetric = true;
  options.pixel_counts = false;
  options.list_counted = false;
  options.seen = &seen;
  std::vector<std::size_t> remaining(candidates.size());
  for (std::size_t c = 0; c < remaining.size(); ++c) remaining[c] = c;
  std::vector<GreedyPick> picks;
  std::vector<Pose> batch;
  while (picks.size() < k && !remaining.empty()) {
    batch.clear();
    for (std::size_t c : remaining) batch.push_back(candidates[c]);
    const std::vector<ViewCounts> counts = evaluator.evaluate(camera, batch, options);
    std::optional<std::size_t> best;  // into remaining
    const auto value = [&](const ViewCounts& c) {
      return gain == GreedyGain::unknown_voxels ? double(c.unknown_voxels) : c.weighted_sum;
    };
    for (std::size_t r = 0; r < remaining.size(); ++r)
      if (counts[r].status == PoseStatus::ok && value(counts[r]) > 0 && (!best || value(counts[r]) > value(counts[*best])))
        best = r;
    if (!best) break;
    picks.push_back({remaining[*best], counts[*best].unknown_voxels, counts[*best].weighted_sum});
    if (on_pick) on_pick(picks.back());
    add_seen(seen, evaluator, camera, std::span<const Pose>(&candidates[remaining[*best]], 1), options);
    remaining.erase(remaining.begin() + std::ptrdiff_t(*best));
  }
  return picks;
}

}  // namespace vantage
