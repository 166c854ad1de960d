#include "cli/count_wire.h"

namespace vantage::cli {

std::string encode_counts(std::uint64_t chunk, const std::vector<ViewCounts>& counts) {
  std::string out;
  put_bytes(out, chunk);
  put_bytes(out, std::uint64_t(counts.size()));
  for (const ViewCounts& c : counts) {
    put_bytes(out, std::int32_t(c.status));
    for (std::uint64_t v : {c.unknown_px, c.occupied_px, c.landmark_px, c.background_px, c.out_of_range_px, c.unknown_voxels})
      put_bytes(out, v);
    put_bytes(out, c.distinct_landmarks);
    put_bytes(out, c.weighted_sum);
    put_bytes(out, std::uint32_t(c.landmark_px_by_id.size()));
    for (const auto& [id, px] : c.landmark_px_by_id) {
      put_bytes(out, id);
      put_bytes(out, px);
    }
  }
  return out;
}

std::vector<ViewCounts> decode_counts(const std::string& in, std::uint64_t& chunk) {
  std::size_t at = 0;
  chunk = take_value<std::uint64_t>(in, at);
  const auto poses = take_value<std::uint64_t>(in, at);
  if (poses > in.size()) throw std::runtime_error("count_wire: a pose count beyond the record");
  std::vector<ViewCounts> counts(poses);
  for (ViewCounts& c : counts) {
    c.status = PoseStatus(take_value<std::int32_t>(in, at));
    for (std::uint64_t* v : {&c.unknown_px, &c.occupied_px, &c.landmark_px, &c.background_px, &c.out_of_range_px, &c.unknown_voxels})
      *v = take_value<std::uint64_t>(in, at);
    c.distinct_landmarks = take_value<std::uint32_t>(in, at);
    c.weighted_sum = take_value<double>(in, at);
    const auto ids = take_value<std::uint32_t>(in, at);
    for (std::uint32_t k = 0; k < ids; ++k) {
      const auto id = take_value<std::uint16_t>(in, at);
      c.landmark_px_by_id.emplace_back(id, take_value<std::uint64_t>(in, at));
    }
  }
  if (at != in.size()) throw std::runtime_error("count_wire: bytes after the record");
  return counts;
}

}  // namespace vantage::cli
