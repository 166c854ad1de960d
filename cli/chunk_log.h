// The finished chunks of a long `vantage score` batch, kept on disk as they finish (OUT.partial beside OUT), so
// that a run stopped by a kill, Ctrl-C, a crash or a dead MPI rank can go on with --resume and write the very file
// an uninterrupted run would have written.
//
// One file, only appended to: a header naming the job (a fingerprint of every input file's bytes and every option
// that changes a count), then one record per chunk: its length, its bytes (cli/count_wire.h) and an FNV-1a
// checksum. A record torn by the interruption fails its length or checksum; it and whatever follows are dropped
// and computed again.
#pragma once

#include "engine/evaluator.h"

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vantage::cli {

// FNV-1a, 64 bits: a stable hash across builds and machines (std::hash promises neither).
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = 14695981039346656037ull);

class ChunkLog {
 public:
  // With `resume`, keeps the chunks of an existing log of the same job (InputError naming --resume when the log
  // is of another job); without, an existing log is discarded (and `discarded()` says so).
  ChunkLog(std::string path, std::uint64_t fingerprint, bool resume);
  ~ChunkLog();
  ChunkLog(const ChunkLog&) = delete;
  ChunkLog& operator=(const ChunkLog&) = delete;
  const std::map<std::uint64_t, std::vector<ViewCounts>>& finished() const { return finished_; }
  bool discarded() const { return discarded_; }
  // Appends one record with a single write, so that a kill leaves whole records and at most one torn one.
  void append(std::uint64_t chunk, const std::vector<ViewCounts>& counts);
  // Once the output is written.
  void remove();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::uint64_t, std::vector<ViewCounts>> finished_;
  bool discarded_ = false;
  int fd_ = -1;
};

}  // namespace vantage::cli
