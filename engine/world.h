// The labelled voxel world: free, occupied, unknown, or landmark (an occupied voxel with a 16-bit id).
//
// Storage is a regular grid of 8×8×8 bricks. A brick whose voxels all carry the same cell is stored as that one
// cell (a few bytes), so large, mostly uniform worlds (a 100×100×5 m map at 5 cm is 400 M voxels) cost a brick
// table, not a dense array. Writing a voxel that differs from its brick's uniform value makes the brick dense.
//
// Every write stamps the brick with a new world version, so a backend can ask which bricks changed since the
// version it was built at and update only those (see changed_bricks_since).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <bitset>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

enum class Label : std::uint8_t { free = 0, occupied = 1, unknown = 2, landmark = 3 };

std::string to_string(Label label);

struct Cell {
  Label label = Label::free;
  std::uint16_t landmark_id = 0;  // meaningful only for Label::landmark

  static constexpr Cell free() { return {Label::free, 0}; }
  static constexpr Cell occupied() { return {Label::occupied, 0}; }
  static constexpr Cell unknown() { return {Label::unknown, 0}; }
  static constexpr Cell landmark(std::uint16_t id) { return {Label::landmark, id}; }

  bool is_free() const { return label == Label::free; }
  // Occupied and landmark voxels hide what is behind them; unknown voxels do not (for volumetric counts).
  bool is_solid() const { return label == Label::occupied || label == Label::landmark; }
  friend bool operator==(const Cell&, const Cell&) = default;
};

// How a solid voxel's surface looks to a camera (the grey render, engine/surface_texture.h): a noise texture
// fixed to world coordinates, which stereo matching can match, or one plain grey per face orientation, which it
// cannot match inside a face.
enum class Texture : std::uint8_t { noise = 0, plain = 1 };

std::string to_string(Texture texture);

// The voxel sizes a world may have (m). The backends work in float32 coordinates: at 1e-40 m a voxel is a
// denormal that Embree's bounds degenerate on, at 8e39 m it overflows float and every ray misses. No map of a robot
// is finer than 0.1 mm or coarser than 1 km, and both ends keep a voxel well resolved in float.
inline constexpr double kMinResolution = 1e-4, kMaxResolution = 1e3;
inline const std::string kResolutionRange = "a voxel size from 0.0001 to 1000 m";

inline constexpr int kBrickEdge = 8;
inline constexpr int kBrickVoxels = kBrickEdge * kBrickEdge * kBrickEdge;

class World {
 public:
  // A world whose voxel (0,0,0) has its minimum corner at `origin`, with dims voxels per axis, all `fill`.
  World(const Eigen::Vector3d& origin, double resolution, const Eigen::Vector3i& dims, Cell fill = Cell::free());

  // Move-only: the bricks own their arrays, and a copy of a large world is never wanted by accident.
  World(World&&) noexcept = default;
  World& operator=(World&&) noexcept = default;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // The smallest voxel-aligned world (voxel faces on integer multiples of the resolution) that covers `bounds`.
  static World covering(const Eigen::AlignedBox3d& bounds, double resolution, Cell fill = Cell::free());

  double resolution() const { return resolution_; }
  const Eigen::Vector3d& origin() const { return origin_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  Eigen::AlignedBox3d bounds() const;
  std::int64_t voxel_count() const { return std::int64_t(dims_.x()) * dims_.y() * dims_.z(); }
  // The voxel's place in a dense array of one entry per voxel (x fastest, then y, then z).
  std::int64_t voxel_index(const Eigen::Vector3i& voxel) const {
    return (std::int64_t(voxel.z()) * dims_.y() + voxel.y()) * dims_.x() + voxel.x();
  }

  bool contains(const Eigen::Vector3i& voxel) const {
    return voxel.x() >= 0 && voxel.y() >= 0 && voxel.z() >= 0 && voxel.x() < dims_.x() &&
           voxel.y() < dims_.y() && voxel.z() < dims_.z();
  }
  // The voxel containing a world point, or nothing when the point lies outside the bounds.
  std::optional<Eigen::Vector3i> voxel_at(const Eigen::Vector3d& point) const;
  Eigen::Vector3d centre(const Eigen::Vector3i& voxel) const {
    return origin_ + (voxel.cast<double>() + Eigen::Vector3d::Constant(0.5)) * resolution_;
  }

  // Precondition: contains(voxel). Inline: the volumetric counts read a voxel per step of every segment walk.
  Cell at(const Eigen::Vector3i& voxel) const {
    const Brick& brick = bricks_[std::size_t(brick_of(voxel))];
    return brick.dense ? (*brick.dense)[std::size_t(offset_in_brick(voxel))] : brick.uniform;
  }
  void set(const Eigen::Vector3i& voxel, Cell cell);
  // Sets every voxel in [lo, hi) (clipped to the world); whole bricks become uniform without allocation.
  void fill(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, Cell cell);

  // Optional per-voxel weight layer (e.g. target-presence probability). Unset voxels weigh 0 once any weight
  // was set; a world without a weight layer reports has_weights() == false.
  bool has_weights() const { return !weights_.empty(); }
  float weight(const Eigen::Vector3i& voxel) const;
  void set_weight(const Eigen::Vector3i& voxel, float weight);

  // Optional per-voxel texture layer: one bit per voxel, allocated per brick only once some voxel of the brick is
  // plain, so a world without plain voxels (OctoMap and generated worlds) has none and every voxel reads noise.
  // The texture is kept apart from the cell: writing a cell does not change it, and only solid voxels show it.
  // It is not part of the change tracking: no backend reads it, the grey shading reads it on every call.
  bool has_texture_layer() const { return !plain_.empty(); }
  Texture texture(const Eigen::Vector3i& voxel) const;
  void set_texture(const Eigen::Vector3i& voxel, Texture texture);
  // Sets the texture of every voxel in [lo, hi) (clipped to the world); noise over a whole brick frees its bits.
  void fill_texture(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, Texture texture);

  // --- bricks, for backends ---
  const Eigen::Vector3i& brick_dims() const { return brick_dims_; }
  std::int64_t brick_count() const { return std::int64_t(brick_dims_.x()) * brick_dims_.y() * brick_dims_.z(); }
  std::int64_t brick_index(const Eigen::Vector3i& brick) const {
    return (std::int64_t(brick.z()) * brick_dims_.y() + brick.y()) * brick_dims_.x() + brick.x();
  }
  Eigen::Vector3i brick_coords(std::int64_t index) const;
  // The cell shared by every voxel of the brick, if it is uniform. Voxels of a brick that lie outside the world
  // (the last brick along an axis may stick out) count as its uniform value.
  std::optional<Cell> uniform_cell(std::int64_t brick) const;
  bool brick_has_weights(std::int64_t brick) const;
  // Direct reads for loops over a brick's voxels (index with brick_offset): the brick's cells, or nullptr while it
  // is uniform (then every voxel is brick_fill); its weights, or nullptr when they are all 0 or there is no layer.
  const Cell* brick_cells(std::int64_t brick) const {
    const Brick& b = bricks_[std::size_t(brick)];
    return b.dense ? b.dense->data() : nullptr;
  }
  Cell brick_fill(std::int64_t brick) const { return bricks_[std::size_t(brick)].uniform; }
  const float* brick_weights(std::int64_t brick) const {
    return weights_.empty() || !weights_[std::size_t(brick)] ? nullptr : weights_[std::size_t(brick)]->data();
  }
  // Where a voxel sits in its brick's arrays.
  static int brick_offset(const Eigen::Vector3i& voxel) { return offset_in_brick(voxel); }
  std::int64_t dense_brick_count() const;
  std::size_t memory_bytes() const;
  // Every allocation of the world (its brick table when built, each dense brick, weight or texture block when
  // made) is first checked against the process's memory budget (engine/memory_budget.h): an InputError with no
  // file, field "memory", the world's size so far and the limit, which the readers restate with their file.

  // --- change tracking ---
  std::uint64_t version() const { return version_; }
  // Indices of the bricks written after `version` (ascending).
  std::vector<std::int64_t> changed_bricks_since(std::uint64_t version) const;

 private:
  struct Brick {
    Cell uniform;                                        // the value of all voxels while dense == nullptr
    std::unique_ptr<std::array<Cell, kBrickVoxels>> dense;  // per-voxel cells once the brick is mixed
    std::uint64_t stamp = 0;                             // world version of the last write
  };
  static int offset_in_brick(const Eigen::Vector3i& voxel) {
    return ((voxel.z() & 7) * kBrickEdge + (voxel.y() & 7)) * kBrickEdge + (voxel.x() & 7);
  }
  std::int64_t brick_of(const Eigen::Vector3i& voxel) const {
    return brick_index({voxel.x() >> 3, voxel.y() >> 3, voxel.z() >> 3});
  }
  // The brick's per-voxel cells, allocated (filled with its uniform value) if it has none yet.
  std::array<Cell, kBrickVoxels>& make_dense(Brick& brick);
  // Counts `bytes` more of blocks (dense bricks, weights, texture) after checking the total against the budget;
  // called before each allocation, and with a negative count after each release.
  void account_blocks(std::int64_t bytes);

  Eigen::Vector3d origin_;
  double resolution_;
  Eigen::Vector3i dims_;
  Eigen::Vector3i brick_dims_;
  std::vector<Brick> bricks_;
  std::vector<std::unique_ptr<std::array<float, kBrickVoxels>>> weights_;  // empty = no weight layer
  // Bit brick_offset(voxel) set = plain; empty = no texture layer, a null brick = all noise.
  std::vector<std::unique_ptr<std::bitset<kBrickVoxels>>> plain_;
  std::uint64_t version_ = 0;
  std::uint64_t block_bytes_ = 0;  // the blocks allocated so far (memory_bytes() without the tables)
};

}  // namespace vantage
