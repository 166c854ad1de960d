#include "engine/world.h"

#include "engine/error.h"
#include "engine/memory_budget.h"

#include <algorithm>
#include <cmath>

namespace vantage {

std::string to_string(Label label) {
  switch (label) {
    case Label::free: return "free";
    case Label::occupied: return "occupied";
    case Label::unknown: return "unknown";
    case Label::landmark: return "landmark";
  }
  return "?";
}

std::string to_string(Texture texture) { return texture == Texture::plain ? "plain" : "noise"; }

World::World(const Eigen::Vector3d& origin, double resolution, const Eigen::Vector3i& dims, Cell fill)
    : origin_(origin), resolution_(resolution), dims_(dims) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw InputError("", 0, "resolution", quote_number(resolution), "a finite positive number of metres");
  if (!origin.allFinite())
    throw InputError("", 0, "origin", quote_number(origin.x()), "finite coordinates");
  for (int axis = 0; axis < 3; ++axis)
    if (dims[axis] <= 0 || dims[axis] > (1 << 20))
      throw InputError("", 0, "dims", std::to_string(dims[axis]), "1 to 1048576 voxels per axis");
  brick_dims_ = (dims + Eigen::Vector3i::Constant(kBrickEdge - 1)) / kBrickEdge;
  check_memory_estimate("", "memory", std::uint64_t(brick_count()) * sizeof(Brick),
                        "the brick table of a world of " + std::to_string(dims.x()) + " x " + std::to_string(dims.y()) +
                            " x " + std::to_string(dims.z()) + " voxels");
  bricks_.resize(std::size_t(brick_count()));
  for (Brick& brick : bricks_) brick.uniform = fill;
}

World World::covering(const Eigen::AlignedBox3d& bounds, double resolution, Cell fill) {
  if (bounds.isEmpty() || !bounds.min().allFinite() || !bounds.max().allFinite())
    throw InputError("", 0, "bounds", "empty or non-finite", "min < max on every axis, finite");
  const Eigen::Vector3d lo = (bounds.min() / resolution).array().floor() * resolution;
  const Eigen::Vector3d hi = (bounds.max() / resolution).array().ceil() * resolution;
  const Eigen::Vector3i dims = ((hi - lo) / resolution).array().round().cast<int>().max(1);
  return World(lo, resolution, dims, fill);
}

Eigen::AlignedBox3d World::bounds() const {
  return {origin_, origin_ + dims_.cast<double>() * resolution_};
}

std::optional<Eigen::Vector3i> World::voxel_at(const Eigen::Vector3d& point) const {
  if (!point.allFinite()) return std::nullopt;
  const Eigen::Vector3d local = (point - origin_) / resolution_;
  Eigen::Vector3i voxel;
  for (int axis = 0; axis < 3; ++axis) {
    const double f = std::floor(local[axis]);
    if (f < 0 || f >= dims_[axis]) return std::nullopt;
    voxel[axis] = int(f);
  }
  return voxel;
}

void World::set(const Eigen::Vector3i& voxel, Cell cell) {
  Brick& brick = bricks_[std::size_t(brick_of(voxel))];
  if (!brick.dense && brick.uniform == cell) return;
  make_dense(brick)[std::size_t(offset_in_brick(voxel))] = cell;
  brick.stamp = ++version_;
}

std::array<Cell, kBrickVoxels>& World::make_dense(Brick& brick) {
  if (!brick.dense) {
    account_blocks(sizeof(*brick.dense));
    brick.dense = std::make_unique<std::array<Cell, kBrickVoxels>>();
    brick.dense->fill(brick.uniform);
  }
  return *brick.dense;
}

namespace {

// Visits each brick that the voxel box [lo, hi), clipped to the world, touches: visit(brick coordinates, the
// box's part of it [from, to), whether that part is the whole brick as far as it lies in the world).
template <typename Visit>
void for_each_brick_of_box(const Eigen::Vector3i& dims, const Eigen::Vector3i& lo_in, const Eigen::Vector3i& hi_in,
                           Visit&& visit) {
  const Eigen::Vector3i lo = lo_in.cwiseMax(0);
  const Eigen::Vector3i hi = hi_in.cwiseMin(dims);
  if ((lo.array() >= hi.array()).any()) return;
  const Eigen::Vector3i brick_lo = lo / kBrickEdge;
  const Eigen::Vector3i brick_hi = (hi - Eigen::Vector3i::Ones()) / kBrickEdge;
  for (int bz = brick_lo.z(); bz <= brick_hi.z(); ++bz)
    for (int by = brick_lo.y(); by <= brick_hi.y(); ++by)
      for (int bx = brick_lo.x(); bx <= brick_hi.x(); ++bx) {
        const Eigen::Vector3i first = Eigen::Vector3i(bx, by, bz) * kBrickEdge;
        const Eigen::Vector3i last = (first + Eigen::Vector3i::Constant(kBrickEdge)).cwiseMin(dims);
        const Eigen::Vector3i from = first.cwiseMax(lo), to = last.cwiseMin(hi);
        visit(Eigen::Vector3i(bx, by, bz), from, to, from == first && to == last);
      }
}

}  // namespace

void World::fill(const Eigen::Vector3i& lo_in, const Eigen::Vector3i& hi_in, Cell cell) {
  for_each_brick_of_box(dims_, lo_in, hi_in, [&](const Eigen::Vector3i& brick_at, const Eigen::Vector3i& from,
                                                  const Eigen::Vector3i& to, bool whole) {
    if (whole) {
      Brick& brick = bricks_[std::size_t(brick_index(brick_at))];
      if (!brick.dense && brick.uniform == cell) return;
      if (brick.dense) account_blocks(-std::int64_t(sizeof(*brick.dense)));
      brick.dense.reset();
      brick.uniform = cell;
      brick.stamp = ++version_;
      return;
    }
    // Part of a brick: made dense once, then filled run by run along x (the fastest index within a brick).
    Brick& brick = bricks_[std::size_t(brick_index(brick_at))];
    if (!brick.dense && brick.uniform == cell) return;
    auto& cells = make_dense(brick);
    const int run = to.x() - from.x();
    for (int z = from.z(); z < to.z(); ++z)
      for (int y = from.y(); y < to.y(); ++y) std::fill_n(cells.begin() + offset_in_brick({from.x(), y, z}), run, cell);
    brick.stamp = ++version_;
  });
}

float World::weight(const Eigen::Vector3i& voxel) const {
  if (weights_.empty()) return 0.0f;
  const auto& layer = weights_[std::size_t(brick_of(voxel))];
  return layer ? (*layer)[std::size_t(offset_in_brick(voxel))] : 0.0f;
}

void World::set_weight(const Eigen::Vector3i& voxel, float weight) {
  if (!std::isfinite(weight))
    throw InputError("", 0, "weight", quote_number(weight), "a finite number");
  if (weights_.empty()) weights_.resize(bricks_.size());
  auto& layer = weights_[std::size_t(brick_of(voxel))];
  if (!layer) {
    if (weight == 0.0f) return;
    account_blocks(sizeof(*layer));
    layer = std::make_unique<std::array<float, kBrickVoxels>>();
    layer->fill(0.0f);
  }
  (*layer)[std::size_t(offset_in_brick(voxel))] = weight;
  bricks_[std::size_t(brick_of(voxel))].stamp = ++version_;
}

Texture World::texture(const Eigen::Vector3i& voxel) const {
  if (plain_.empty()) return Texture::noise;
  const auto& bits = plain_[std::size_t(brick_of(voxel))];
  return bits && bits->test(std::size_t(offset_in_brick(voxel))) ? Texture::plain : Texture::noise;
}

void World::set_texture(const Eigen::Vector3i& voxel, Texture texture) {
  const bool plain = texture == Texture::plain;
  if (plain_.empty()) {
    if (!plain) return;
    plain_.resize(bricks_.size());
  }
  auto& bits = plain_[std::size_t(brick_of(voxel))];
  if (!bits) {
    if (!plain) return;
    account_blocks(sizeof(*bits));
    bits = std::make_unique<std::bitset<kBrickVoxels>>();
  }
  bits->set(std::size_t(offset_in_brick(voxel)), plain);
}

void World::fill_texture(const Eigen::Vector3i& lo_in, const Eigen::Vector3i& hi_in, Texture texture) {
  const bool plain = texture == Texture::plain;
  if (plain_.empty() && !plain) return;  // all noise already: no layer to make
  if ((lo_in.cwiseMax(0).array() >= hi_in.cwiseMin(dims_).array()).any()) return;
  if (plain_.empty()) plain_.resize(bricks_.size());
  for_each_brick_of_box(dims_, lo_in, hi_in, [&](const Eigen::Vector3i& brick_at, const Eigen::Vector3i& from,
                                                  const Eigen::Vector3i& to, bool whole) {
    auto& bits = plain_[std::size_t(brick_index(brick_at))];
    if (whole) {
      if (!plain && bits) {
        account_blocks(-std::int64_t(sizeof(*bits)));
        bits.reset();
      } else if (plain && !bits) {
        account_blocks(sizeof(*bits));
        bits = std::make_unique<std::bitset<kBrickVoxels>>();
      }
      if (plain) bits->set();
      return;
    }
    if (!bits) {
      if (!plain) return;
      account_blocks(sizeof(*bits));
      bits = std::make_unique<std::bitset<kBrickVoxels>>();
    }
    for (int z = from.z(); z < to.z(); ++z)
      for (int y = from.y(); y < to.y(); ++y)
        for (int x = from.x(); x < to.x(); ++x) bits->set(std::size_t(offset_in_brick({x, y, z})), plain);
  });
}

Eigen::Vector3i World::brick_coords(std::int64_t index) const {
  const int x = int(index % brick_dims_.x());
  const std::int64_t rest = index / brick_dims_.x();
  return {x, int(rest % brick_dims_.y()), int(rest / brick_dims_.y())};
}

std::optional<Cell> World::uniform_cell(std::int64_t brick) const {
  const Brick& b = bricks_[std::size_t(brick)];
  if (!b.dense) return b.uniform;
  // A dense brick may still hold one value everywhere inside the world (e.g. after voxel-by-voxel writes).
  const Eigen::Vector3i first = brick_coords(brick) * kBrickEdge;
  const Eigen::Vector3i last = (first + Eigen::Vector3i::Constant(kBrickEdge)).cwiseMin(dims_);
  const Cell value = (*b.dense)[std::size_t(offset_in_brick(first))];
  for (int z = first.z(); z < last.z(); ++z)
    for (int y = first.y(); y < last.y(); ++y)
      for (int x = first.x(); x < last.x(); ++x)
        if ((*b.dense)[std::size_t(offset_in_brick({x, y, z}))] != value) return std::nullopt;
  return value;
}

bool World::brick_has_weights(std::int64_t brick) const {
  return !weights_.empty() && weights_[std::size_t(brick)] != nullptr;
}

void World::account_blocks(std::int64_t bytes) {
  if (bytes > 0) {
    const std::uint64_t total = sizeof(*this) + bricks_.capacity() * sizeof(Brick) +
                                (weights_.capacity() + plain_.capacity()) * sizeof(void*) + block_bytes_ + bytes;
    if (total > memory_limit_bytes())
      check_memory_estimate("", "memory", total,
                            "a world of " + std::to_string(dims_.x()) + " x " + std::to_string(dims_.y()) + " x " +
                                std::to_string(dims_.z()) + " voxels with " + std::to_string(dense_brick_count()) +
                                " mixed bricks so far");
  }
  block_bytes_ += std::uint64_t(bytes);
}

std::int64_t World::dense_brick_count() const {
  return std::count_if(bricks_.begin(), bricks_.end(), [](const Brick& b) { return b.dense != nullptr; });
}

std::size_t World::memory_bytes() const {
  std::size_t bytes = sizeof(*this) + bricks_.capacity() * sizeof(Brick) + weights_.capacity() * sizeof(void*) +
                      plain_.capacity() * sizeof(void*);
  for (const Brick& b : bricks_)
    if (b.dense) bytes += sizeof(*b.dense);
  for (const auto& w : weights_)
    if (w) bytes += sizeof(*w);
  for (const auto& bits : plain_)
    if (bits) bytes += sizeof(*bits);
  return bytes;
}

std::vector<std::int64_t> World::changed_bricks_since(std::uint64_t version) const {
  std::vector<std::int64_t> changed;
  for (std::size_t i = 0; i < bricks_.size(); ++i)
    if (bricks_[i].stamp > version) changed.push_back(std::int64_t(i));
  return changed;
}

}  // namespace vantage
