// Internal to mf_synth (apps/synth/*.cpp): the random numbers, the exact 3-vector, paths, timing
// and output rounding shared by the default generator (synth.cpp) and the families
// (families.cpp). docs/synth.md, "Random numbers" and "Generative model of one demo", is the
// specification. Compiled with -ffp-contract=off like every source of mf_synth.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/random.hpp"
#include "common/text.hpp"

namespace mf::synth::detail {

constexpr double kPi = 3.14159265358979323846;

// ---- random numbers: xoshiro256** (apps/common/random.hpp) seeded per stream --------------------
class Rng : public apps::Xoshiro256 {
 public:
  // One independent stream per (seed, stream id): the splitmix64 output for the id, xor the seed,
  // seeds a splitmix64 sequence whose first four outputs are the xoshiro256** state.
  Rng(std::uint64_t seed, std::uint64_t stream) : Xoshiro256(seed ^ apps::splitmix64(stream)) {}
  /// N(0,1) by Box-Muller (cosine branch only; two uniforms per normal).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  /// N(0, sd^2) truncated to |x| <= 2.5 sd (rejection).
  double truncated_normal(double sd) {
    for (;;) {
      const double z = normal();
      if (std::fabs(z) <= 2.5) return sd * z;
    }
  }
};

// ---- tiny exact 3-vector (no SIMD, no contraction) ----------------------------------------------
struct V3 {
  double x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 from_eigen(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d to_eigen(V3 v) { return {v.x, v.y, v.z}; }

inline V3 truncated_normal3(Rng& rng, double sd) {
  const double x = rng.truncated_normal(sd);
  const double y = rng.truncated_normal(sd);
  const double z = rng.truncated_normal(sd);
  return {x, y, z};
}

/// Cubic Bezier path A -> B through control points on the chord's thirds, offset by u1, u2.
struct Path {
  V3 a, p1, p2, b;
  V3 at(double s) const {
    const double r = 1.0 - s;
    const double b0 = r * r * r, b1 = 3.0 * r * r * s, b2 = 3.0 * r * s * s, b3 = s * s * s;
    return b0 * a + b1 * p1 + b2 * p2 + b3 * b;
  }
};

inline Path make_path(V3 a, V3 b, V3 u1, V3 u2) {
  const V3 d = b - a;
  return {a, a + (1.0 / 3.0) * d + u1, a + (2.0 / 3.0) * d + u2, b};
}

/// Movement timing: start t0, duration T, monotone warp w(tau) = tau + c1 sin(pi tau)/pi +
/// c2 sin(2 pi tau)/(2 pi) (w' >= 1 - |c1| - |c2| > 0), then the minimum-jerk profile.
struct Timing {
  double t0, dur, c1, c2;
  double phase(double t) const {
    if (t <= t0) return 0.0;
    if (t >= t0 + dur) return 1.0;
    const double tau = (t - t0) / dur;
    double w = tau + c1 * std::sin(kPi * tau) / kPi + c2 * std::sin(2.0 * kPi * tau) / (2.0 * kPi);
    w = std::min(1.0, std::max(0.0, w));
    return w * w * w * (10.0 + w * (-15.0 + 6.0 * w));
  }
};

inline double round_um(double x) {
  return std::round(x * 1e6) / 1e6 + 0.0;  // + 0.0 turns -0 into +0
}

/// n values stratified over [lo, hi): a Fisher-Yates shuffle perm of 0..n-1 (j = floor(U (i + 1))
/// for i = n-1 down to 1), then value k = lo + (hi - lo) ((perm[k] + U_k) / n). With lo = 1, hi = 2
/// this is bit for bit 1 + (perm[k] + U_k) / n.
inline std::vector<double> stratified(Rng& rng, int n, double lo, double hi) {
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  for (int i = n - 1; i > 0; --i) {
    int j = static_cast<int>(rng.uniform() * static_cast<double>(i + 1));
    if (j > i) j = i;
    std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(j)]);
  }
  std::vector<double> f(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    f[static_cast<std::size_t>(k)] =
        lo + (hi - lo) * ((static_cast<double>(perm[static_cast<std::size_t>(k)]) + rng.uniform()) / static_cast<double>(n));
  return f;
}

/// "<label>_<index + 1>" with the number zero-padded to max(2, digits(n)).
inline std::string padded_id(const std::string& label, int index, int n) {
  std::size_t width = 2;
  for (int k = n; k >= 100; k /= 10) ++width;
  std::string num = std::to_string(index + 1);
  if (num.size() < width) num.insert(0, width - num.size(), '0');
  return label + "_" + num;
}

}  // namespace mf::synth::detail
