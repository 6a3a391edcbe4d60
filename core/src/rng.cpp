// Compiled with -ffp-contract=off (see core/CMakeLists.txt): no fused multiply-adds, so every
// platform rounds the same way.
#include "motionflow/rng.hpp"

#include <cmath>

#include "motionflow/portable_math.hpp"

namespace mf {

namespace {
inline std::uint32_t rotl(std::uint32_t x, int k) noexcept { return (x << k) | (x >> (32 - k)); }
}  // namespace

void Rng::seed_with(std::uint64_t seed) noexcept {
  std::uint64_t s = seed;
  const std::uint64_t a = splitmix64(s), b = splitmix64(s);
  s_[0] = static_cast<std::uint32_t>(a);
  s_[1] = static_cast<std::uint32_t>(a >> 32);
  s_[2] = static_cast<std::uint32_t>(b);
  s_[3] = static_cast<std::uint32_t>(b >> 32);
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;
  has_spare_ = false;
  spare_ = 0.0;
}

std::uint32_t Rng::next_u32() noexcept {
  const std::uint32_t result = rotl(s_[1] * 5u, 7) * 9u;
  const std::uint32_t t = s_[1] << 9;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 11);
  return result;
}

double Rng::uniform() noexcept {
  const std::uint64_t hi = next_u32() >> 5;  // 27 bits
  const std::uint64_t lo = next_u32() >> 6;  // 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

double Rng::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Polar method; the acceptance loop ends with probability 1 (pi/4 per try); bounded here at
  // 64 tries, after which a deterministic zero is returned (probability < 1e-43).
  for (int i = 0; i < 64; ++i) {
    const double u = 2.0 * uniform() - 1.0;
    const double v = 2.0 * uniform() - 1.0;
    const double s = u * u + v * v;
    if (s >= 1.0 || s == 0.0) continue;
    const double f = std::sqrt(-2.0 * portable_log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  return 0.0;
}

}  // namespace mf
