#include "cli/chunk_log.h"

#include "cli/count_wire.h"
#include "engine/error.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vantage::cli {

namespace {

constexpr char kMagic[8] = {'V', 'S', 'C', 'O', 'R', 'E', '0', '1'};

std::string header(std::uint64_t fingerprint) {
  std::string h(kMagic, sizeof kMagic);
  put_bytes(h, fingerprint);
  return h;
}

}  // namespace

std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash) {
  for (const unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

ChunkLog::ChunkLog(std::string path, std::uint64_t fingerprint, bool resume) : path_(std::move(path)) {
  std::string kept = header(fingerprint);
  if (std::filesystem::exists(path_)) {
    std::ifstream in(path_, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::string bytes = text.str();
    const bool same_job = bytes.compare(0, kept.size(), kept) == 0;
    if (resume && !same_job)
      throw InputError("--resume", 0, "resume", path_,
                       "partial results of this same job (the inputs or options changed since; remove the file or run "
                       "without --resume)");
    // Whole records with a matching checksum; the first one that is not ends what can be kept.
    std::size_t at = kept.size();
    while (same_job) {
      std::uint64_t length = 0, checksum = 0;
      std::size_t next = at;
      if (!take_bytes(bytes, next, length) || next + length > bytes.size()) break;
      const std::string record = bytes.substr(next, length);
      next += length;
      if (!take_bytes(bytes, next, checksum) || checksum != fnv1a(record)) break;
      std::uint64_t chunk = 0;
      std::vector<ViewCounts> counts;
      try {
        counts = decode_counts(record, chunk);
      } catch (const std::runtime_error&) {
        break;
      }
      if (resume) finished_[chunk] = std::move(counts);
      kept.append(bytes, at, next - at);
      at = next;
    }
    if (!resume) {
      discarded_ = true;
      kept.resize(header(fingerprint).size());
    }
  }
  // The log goes on from its last whole record: rewrite what is kept (a torn tail is cut), then append.
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0) throw InputError(path_, 0, "partial results", path_, std::string("a writable file (") + std::strerror(errno) + ")");
  if (::write(fd_, kept.data(), kept.size()) != ssize_t(kept.size()))
    throw InputError(path_, 0, "partial results", path_, "room to write the partial results");
  ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND);
  if (fd_ < 0) throw InputError(path_, 0, "partial results", path_, std::string("a writable file (") + std::strerror(errno) + ")");
}

ChunkLog::~ChunkLog() {
  if (fd_ >= 0) ::close(fd_);
}

void ChunkLog::append(std::uint64_t chunk, const std::vector<ViewCounts>& counts) {
  const std::string record = encode_counts(chunk, counts);
  std::string bytes;
  put_bytes(bytes, std::uint64_t(record.size()));
  bytes += record;
  put_bytes(bytes, fnv1a(record));
  if (::write(fd_, bytes.data(), bytes.size()) != ssize_t(bytes.size()))
    throw InputError(path_, 0, "partial results", path_, "room to write the partial results");
}

void ChunkLog::remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::filesystem::remove(path_);
}

}  // namespace vantage::cli
