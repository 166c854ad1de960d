// The finaliser of splitmix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators", 2014): a
// bijection of 64-bit words whose outputs look independent even for inputs one bit apart. The surface texture
// hashes lattice points with it; the planners derive the seeds of independent random streams with it.
#pragma once

#include <cstdint>

namespace vantage {

constexpr std::uint64_t splitmix64_finalise(std::uint64_t h) {
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return h;
}

}  // namespace vantage
