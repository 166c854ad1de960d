// The wire form of a chunk of results (chunk index, then each pose's status and counts, landmark ids included),
// shared by the MPI ranks (cli/mpi_scoring.h) and the resumable batches' log (cli/chunk_log.h). Native byte order:
// both ends are the same program on the same kind of machine.
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vantage::cli {

// Poses per chunk, for the MPI ranks and the resumable log alike (so that either can resume the other's run):
// small enough to balance poses whose cost differs a hundredfold, large enough to keep a backend's batches busy.
constexpr std::size_t kScoreChunkPoses = 64;

std::string encode_counts(std::uint64_t chunk, const std::vector<ViewCounts>& counts);
// Throws std::runtime_error for bytes that are not a whole encoding (a torn record).
std::vector<ViewCounts> decode_counts(const std::string& bytes, std::uint64_t& chunk);

}  // namespace vantage::cli
