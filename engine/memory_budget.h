// A bound on the memory one run may take, checked against an estimate before each large allocation (a world's
// brick table and its dense bricks, a backend's buffers, a batch of images), so that a world or an image too big
// for the machine is refused with the estimate and the limit (an InputError, exit status 2) instead of the
// process being killed when the machine runs out of memory.
//
// The bound is process-wide: worlds are built deep inside the readers, which take no options. The command sets
// it from --max-memory; a library caller may set it with set_memory_budget(); until then it is the default below.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace vantage {

struct MemoryBudget {
  std::uint64_t limit_bytes = 0;
  std::string source;  // where the limit came from, quoted in errors ("--max-memory", "the default: ...")
};

// The machine's physical memory, or the limit of this process's cgroup where that is lower (0 if unknown).
std::uint64_t physical_memory_bytes();
// Three quarters of physical_memory_bytes() (leaving room for the rest of the machine); 16 GiB when unknown.
MemoryBudget default_memory_budget();

void set_memory_budget(MemoryBudget budget);
MemoryBudget memory_budget();
// The limit alone, cheap enough for a check per allocation.
std::uint64_t memory_limit_bytes();

// Throws InputError(file, 0, field, "<estimate>", "at most <limit> of memory (<source>) for <what>") when the
// estimate is over the limit.
void check_memory_estimate(const std::string& file, const std::string& field, std::uint64_t estimate_bytes,
                           const std::string& what);

// "1.5 GiB", "512 MiB", "37 bytes": how errors and notes show sizes.
std::string format_bytes(std::uint64_t bytes);
// A size as a user types it: a whole or decimal number with an optional binary unit K, M, G, T (also KiB, MiB,
// GiB, TiB, or KB, MB, ... meaning the same), e.g. "8G", "1.5GiB", "500M", "1073741824". Throws InputError naming
// `source` for anything else, and for a size of 0 or above 2^60 bytes.
std::uint64_t parse_byte_size(std::string_view text, const std::string& source);

}  // namespace vantage
