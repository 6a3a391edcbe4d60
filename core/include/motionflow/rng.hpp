// The project's own random numbers: the same bits on every platform for a given seed.
//
// xoshiro128** (32-bit operations, cheap on a Cortex-M7) seeded through splitmix64; normals by
// the Marsaglia polar method with the core's own logarithm (portable_math.hpp), compiled without
// FMA contraction, so only IEEE-754 +, -, *, / and sqrt are involved: results are bit-identical
// on x86-64, aarch64, armhf and Cortex-M7 (tested against golden values on every target). No std
// distributions, no allocation, no libm transcendental.
#pragma once

#include <cstdint>

namespace mf {

/// One splitmix64 step (Steele, Lea, Flood 2014): advances `state` by the golden-ratio increment
/// and returns its mix. Integer operations only; the seeding of Rng and of the desktop tools'
/// generators (apps/common/random.hpp).
inline std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) noexcept { seed_with(seed); }
  void seed_with(std::uint64_t seed) noexcept;
  std::uint32_t next_u32() noexcept;
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept;
  /// Standard normal. Two normals are produced per polar step; the second is cached.
  double normal() noexcept;

 private:
  std::uint32_t s_[4] = {};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mf
