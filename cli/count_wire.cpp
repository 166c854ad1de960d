#include "cli/count_wire.h"

#include <cstring>
#include <stdexcept>

namespace vantage::cli {

namespace {

template <typename T>
void put(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
T take(const std::string& in, std::size_t& at) {
  if (at + sizeof(T) > in.size()) throw std::runtime_error("count_wire: a truncated record");
  T value;
  std::memcpy(&value, in.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

}  // namespace

std::string encode_counts(std::uint64_t chunk, const std::vector<ViewCounts>& counts) {
  std::string out;
  put(out, chunk);
  put(out, std::uint64_t(counts.size()));
  for (const ViewCounts& c : counts) {
    put(out, std::int32_t(c.status));
    for (std::uint64_t v : {c.unknown_px, c.occupied_px, c.landmark_px, c.background_px, c.out_of_range_px, c.unknown_voxels})
      put(out, v);
    put(out, c.distinct_landmarks);
    put(out, c.weighted_sum);
    put(out, std::uint32_t(c.landmark_px_by_id.size()));
    for (const auto& [id, px] : c.landmark_px_by_id) {
      put(out, id);
      put(out, px);
    }
  }
  return out;
}

std::vector<ViewCounts> decode_counts(const std::string& in, std::uint64_t& chunk) {
  std::size_t at = 0;
  chunk = take<std::uint64_t>(in, at);
  const auto poses = take<std::uint64_t>(in, at);
  if (poses > in.size()) throw std::runtime_error("count_wire: a pose count beyond the record");
  std::vector<ViewCounts> counts(poses);
  for (ViewCounts& c : counts) {
    c.status = PoseStatus(take<std::int32_t>(in, at));
    for (std::uint64_t* v : {&c.unknown_px, &c.occupied_px, &c.landmark_px, &c.background_px, &c.out_of_range_px, &c.unknown_voxels})
      *v = take<std::uint64_t>(in, at);
    c.distinct_landmarks = take<std::uint32_t>(in, at);
    c.weighted_sum = take<double>(in, at);
    const auto ids = take<std::uint32_t>(in, at);
    for (std::uint32_t k = 0; k < ids; ++k) {
      const auto id = take<std::uint16_t>(in, at);
      c.landmark_px_by_id.emplace_back(id, take<std::uint64_t>(in, at));
    }
  }
  if (at != in.size()) throw std::runtime_error("count_wire: bytes after the record");
  return counts;
}

}  // namespace vantage::cli
