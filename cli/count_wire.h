// The wire form of a chunk of results (chunk index, then each pose's status and counts, landmark ids included),
// shared by the MPI ranks (cli/mpi_scoring.h) and the resumable batches' log (cli/chunk_log.h). Native byte order:
// both ends are the same program on the same kind of machine.
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace vantage::cli {

// Poses per chunk, for the MPI ranks and the resumable log alike (so that either can resume the other's run):
// small enough to balance poses whose cost differs a hundredfold, large enough to keep a backend's batches busy.
constexpr std::size_t kScoreChunkPoses = 64;

// The bytes of one value appended, and read back at `at` (advanced past it); for the records of this file, the
// MPI messages of poses and the chunk log's framing alike.
template <typename T>
void put_bytes(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}
// False (and `at` unchanged) when fewer than sizeof(T) bytes are left.
template <typename T>
bool take_bytes(const std::string& in, std::size_t& at, T& value) {
  if (at + sizeof(T) > in.size()) return false;
  std::memcpy(&value, in.data() + at, sizeof(T));
  at += sizeof(T);
  return true;
}
// As take_bytes, for bytes that must hold the value: throws std::runtime_error for a truncated record.
template <typename T>
T take_value(const std::string& in, std::size_t& at) {
  T value;
  if (!take_bytes(in, at, value)) throw std::runtime_error("count_wire: a truncated record");
  return value;
}

std::string encode_counts(std::uint64_t chunk, const std::vector<ViewCounts>& counts);
// Throws std::runtime_error for bytes that are not a whole encoding (a torn record).
std::vector<ViewCounts> decode_counts(const std::string& bytes, std::uint64_t& chunk);

}  // namespace vantage::cli
