// A set of voxels of one world: those that earlier views saw, for marginal counts (EvaluateOptions::seen). One bit
// per voxel, kept per brick of the world and only for the bricks that hold a member (64 bytes each), beside an
// index of 4 bytes per brick of the world.
#pragma once

#include "engine/evaluator.h"
#include "engine/world.h"

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace vantage {

class SeenVoxels {
 public:
  // An empty set over the voxels of `world` (its dimensions; the world itself is not kept).
  explicit SeenVoxels(const World& world);

  // Throws std::out_of_range for a voxel outside the world.
  void insert(const Eigen::Vector3i& voxel);
  void insert(std::span<const Eigen::Vector3i> voxels);
  bool contains(const Eigen::Vector3i& voxel) const;
  std::size_t size() const { return size_; }
  const Eigen::Vector3i& dims() const { return dims_; }

  // The 512 bits (8 words, bit World::brick_offset(v) of a voxel v) of brick `brick` (World::brick_index), or
  // nullptr when the brick holds no member: the counting loop reads a whole brick through this.
  const std::uint64_t* brick_bits(std::int64_t brick) const {
    const std::int32_t slot = slot_[std::size_t(brick)];
    return slot < 0 ? nullptr : &bits_[std::size_t(slot) * kWordsPerBrick];
  }
  static bool bit(const std::uint64_t* bits, int offset) { return (bits[offset >> 6] >> (offset & 63)) & 1u; }

 private:
  static constexpr int kWordsPerBrick = kBrickVoxels / 64;
  Eigen::Vector3i dims_, brick_dims_;
  std::vector<std::int32_t> slot_;   // per brick: its block of bits_, or −1
  std::vector<std::uint64_t> bits_;  // kWordsPerBrick words per brick that holds a member
  std::size_t size_ = 0;
};

// Adds to `seen` what the volumetric counts of `poses` count (with `options`; this sets its seen, list_counted and
// pixel_counts): the union of the views, so that later counts with EvaluateOptions::seen give what a view adds to
// them. Scores one pose at a time. Returns each pose's status; a pose that is not ok adds nothing.
std::vector<PoseStatus> add_seen(SeenVoxels& seen, Evaluator& evaluator, const Camera& camera, std::span<const Pose> poses,
                                 EvaluateOptions options = {});

// One pick of greedy_views: the candidate's index and what it adds to the views picked before it (and to the
// `seen` the selection started from).
struct GreedyPick {
  std::size_t pose = 0;
  std::uint64_t unknown_voxels = 0;
  double weighted_sum = 0.0;
};
enum class GreedyGain { unknown_voxels, weighted_sum };

// Picks up to `k` of `candidates` one at a time, each the candidate that adds most (by `gain`, ties to the lower
// index) to the views picked before it and to `options.seen` if set: the greedy set cover, within 1 − 1/e of the
// best k views for coverage without range weighting. Every round rates every remaining candidate in one batch and
// adds the pick to the seen set (add_seen). Throws std::invalid_argument for an options.seen not shaped like `world`. Stops early when no candidate adds anything; candidates whose status is not ok are never
// picked. `on_pick`, if given, hears of each pick as it is made (for a progress line).
std::vector<GreedyPick> greedy_views(Evaluator& evaluator, const World& world, const Camera& camera,
                                     std::span<const Pose> candidates, std::size_t k, GreedyGain gain,
                                     EvaluateOptions options = {},
                                     const std::function<void(const GreedyPick&)>& on_pick = {});

}  // namespace vantage
