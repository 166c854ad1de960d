// `vantage score --mpi`: one pose batch scored by every rank of an MPI job (Open MPI's mpirun), for batches
// that outgrow one machine.
//
// Every rank loads the world and the camera itself (from the same paths: a shared file system, as on a
// cluster) and makes its own backend; rank 0 alone reads the poses. Rank 0 hands out chunks of poses on demand
// (dynamic load balancing: poses differ in cost a hundredfold) and scores chunks itself whenever no rank is
// waiting; the results come back to rank 0, which puts them in input order, so the output is byte-identical to a
// single process. Poses travel as their full 4 × 4 matrices, so every rank scores exactly the poses the file
// gave. A failure while setting up on any rank (bad input, a backend that cannot run there) ends every rank
// before any work, rank 0 reporting it as "rank N: <message>".
#pragma once

#include "cli/chunk_log.h"
#include "engine/evaluator.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vantage::cli {

// What one rank scores with, made by its setup.
struct RankScorer {
  Camera camera;
  EvaluateOptions options;
  std::unique_ptr<World> world;
  std::unique_ptr<Evaluator> evaluator;
};

struct MpiTraffic {
  std::string backend_description;  // rank 0's backend, after the run (JSON output names it)
  int ranks = 1;
  std::size_t chunks = 0, chunks_here = 0;  // all chunks, and those rank 0 scored itself
  std::uint64_t bytes_to_ranks = 0, bytes_from_ranks = 0;  // as rank 0 counts them
  std::uint64_t poses_to_ranks = 0;                         // poses the other ranks scored
};

// Runs on every rank (MPI is initialised and finalised here). `setup` makes this rank's scorer; `load_poses`
// runs on rank 0 only. On rank 0 returns the counts in input order; on the others nothing. Any rank's setup
// failure is printed by rank 0 ("vantage: error: rank N: <its message>") and throws CLI::RuntimeError with status
// 2 and no message on every rank.
// `open_log` (rank 0, after the poses; may return null) gives the resumable log: its finished chunks are not
// scored again, and every chunk that finishes is appended to it.
std::optional<std::vector<ViewCounts>> score_across_ranks(
    const std::function<RankScorer()>& setup, const std::function<std::vector<Pose>()>& load_poses,
    const std::function<std::unique_ptr<ChunkLog>(std::size_t poses)>& open_log, std::unique_ptr<ChunkLog>& log,
    MpiTraffic* traffic = nullptr);

}  // namespace vantage::cli
