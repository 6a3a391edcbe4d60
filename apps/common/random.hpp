// The desktop tools' random numbers: the same bits on every platform for a given seed (std
// distributions are implementation-defined, so none is used). Two generators, each written once:
//  - SplitMix64 (Steele, Lea, Flood 2014): the trainer's clustering, MIP's restarts and folds;
//  - xoshiro256** (Blackman, Vigna 2018) with its state from four splitmix64 outputs: the
//    synthetic demonstrations (apps/synth, docs/synth.md "Random numbers").
// Uniforms carry the top 53 bits of a 64-bit output: [0, 1), every value a multiple of 2^-53.
// The core has its own (mf::Rng, xoshiro128**: 32-bit operations for the Cortex-M7); the
// splitmix64 step is the core's, shared by all three.
// Header-only, no allocation.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "motionflow/rng.hpp"

namespace mf::apps {

using mf::splitmix64;  // one splitmix64 step, the core's (motionflow/rng.hpp)

/// [0, 1) from the top 53 bits of a 64-bit word.
inline double unit_double(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// The splitmix64 sequence of a seed.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return splitmix64(s_); }
  /// U[0, 1) with 53 random bits.
  double uniform() { return unit_double(next()); }
  /// An index in [0, n) (n >= 1): floor(U n), at most n - 1.
  std::size_t index(std::size_t n) { return std::min(static_cast<std::size_t>(uniform() * static_cast<double>(n)), n - 1); }

 private:
  std::uint64_t s_;
};

/// xoshiro256**; the state is the first four outputs of the splitmix64 sequence of `seed`.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// U[0, 1) with 53 random bits.
  double uniform() { return unit_double(next()); }
  /// U[a, b): a + (b - a) U.
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace mf::apps
