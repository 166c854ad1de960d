#include "engine/memory_budget.h"

#include "engine/error.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>

namespace vantage {

namespace {

std::mutex budget_mutex;
MemoryBudget& current_budget() {
  static MemoryBudget budget = default_memory_budget();
  return budget;
}
// The limit alone, read without the lock by the allocation sites (a world making bricks dense checks it often).
std::atomic<std::uint64_t>& current_limit() {
  static std::atomic<std::uint64_t> limit{current_budget().limit_bytes};
  return limit;
}

// cgroup v2's memory.max ("max" when unlimited), then v1's limit_in_bytes.
std::uint64_t cgroup_limit_bytes() {
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream file(path);
    std::string text;
    if (!(file >> text) || text == "max") continue;
    std::uint64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc() && end == text.data() + text.size() && value > 0) return value;
  }
  return 0;
}

}  // namespace

std::uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  std::uint64_t bytes = pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : 0;
  const std::uint64_t cgroup = cgroup_limit_bytes();
  if (cgroup > 0 && (bytes == 0 || cgroup < bytes)) bytes = cgroup;
  return bytes;
}

MemoryBudget default_memory_budget() {
  const std::uint64_t physical = physical_memory_bytes();
  if (physical == 0) return {std::uint64_t(16) << 30, "the default, 16 GiB (the physical memory is unknown)"};
  return {physical / 4 * 3, "the default, 3/4 of the " + format_bytes(physical) + " of physical memory; see --max-memory"};
}

void set_memory_budget(MemoryBudget budget) {
  const std::lock_guard lock(budget_mutex);
  current_budget() = std::move(budget);
  current_limit().store(current_budget().limit_bytes);
}

MemoryBudget memory_budget() {
  const std::lock_guard lock(budget_mutex);
  return current_budget();
}

std::uint64_t memory_limit_bytes() { return current_limit().load(std::memory_order_relaxed); }

void check_memory_estimate(const std::string& file, const std::string& field, std::uint64_t estimate_bytes,
                           const std::string& what) {
  if (estimate_bytes <= memory_limit_bytes()) return;
  const MemoryBudget budget = memory_budget();
  std::string estimate = format_bytes(estimate_bytes), limit = format_bytes(budget.limit_bytes);
  if (estimate == limit) {  // just over the limit: the rounded figures alone would not show it
    estimate = std::to_string(estimate_bytes) + " bytes";
    limit = std::to_string(budget.limit_bytes) + " bytes";
  }
  throw InputError(file, 0, field, estimate,
                   "at most " + limit + " of memory (" + budget.source + ") for " + what);
}

std::string format_bytes(std::uint64_t bytes) {
  static const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  double value = double(bytes);
  int unit = -1;
  while (value >= 1024 && unit < 5) {
    value /= 1024;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof text, value < 10 ? "%.2f %s" : value < 100 ? "%.1f %s" : "%.0f %s", value, kUnits[unit]);
  return text;
}

std::uint64_t parse_byte_size(std::string_view text, const std::string& source) {
  const std::string quoted(text);
  const std::string field = source.starts_with("--") ? source.substr(2) : source;
  const std::string expected =
      "a size in bytes, with an optional unit K, M, G or T (binary: 8G is 8 GiB), above 0 and at most 2^60";
  std::size_t digits = 0;
  while (digits < text.size() && (std::isdigit(static_cast<unsigned char>(text[digits])) || text[digits] == '.'))
    ++digits;
  double number = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + digits, number);
  if (digits == 0 || ec != std::errc() || end != text.data() + digits) throw InputError(source, 0, field, quoted, expected);
  std::string unit(text.substr(digits));
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double scale = 0;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB") scale = 0x1p10;
  else if (unit == "M" || unit == "MB" || unit == "MIB") scale = 0x1p20;
  else if (unit == "G" || unit == "GB" || unit == "GIB") scale = 0x1p30;
  else if (unit == "T" || unit == "TB" || unit == "TIB") scale = 0x1p40;
  else throw InputError(source, 0, field, quoted, expected);
  const double bytes = std::floor(number * scale);
  if (!(bytes >= 1 && bytes <= 0x1p60)) throw InputError(source, 0, field, quoted, expected);
  return std::uint64_t(bytes);
}

}  // namespace vantage
