// The core's own exp, log, sin and cos: the same bits on every target.
//
// libm is not the same function everywhere: glibc picks FMA variants of exp and sincos on x86-64
// CPUs that have FMA (so a result depends on the CPU it runs on), and newlib's (Cortex-M7) are
// other algorithms again. The core calls these instead, in every configuration. Each is built from
// IEEE-754 +, -, *, / on binary64, conversions between integers and doubles, and exact bit
// operations only, in a fixed order; compiled without multiply-add contraction (the deterministic
// configuration, MF_DETERMINISTIC, docs/determinism.md) every result is bit-identical on x86-64,
// aarch64, armhf and the Cortex-M7. The float exp (the float presets' hot kernel) works in float;
// the other float overloads compute in double and round once (the Cortex-M7's FPU has double
// precision); they are deterministic in the same way.
//
// Error against the exact value (tests/core/test_portable_math.cpp measures it against the C
// library's long double functions over 10^5 seeded arguments per range, and fails above 1 ulp):
//   portable_exp(double)    0.93 ulp   x in [-708, 709.78]; x > 709.78 -> +inf, x < -745.13 -> 0;
//                                      results below 2^-1022 are subnormal and rounded twice
//   portable_log(double)    0.78 ulp   x > 0, subnormals included; 0 -> -inf, x < 0 -> NaN, +inf -> +inf
//   portable_sin/cos(double) 0.76 ulp  |x| <= 2^19 pi/2 (about 8.2e5 rad), next to multiples of
//                                      pi/2 included; beyond, x is first reduced by fmod(x, 2 pi)
//                                      (exact, so still deterministic) and the absolute error
//                                      grows like |x| 2^-53
//   portable_exp(float)     0.98 ulp   in float arithmetic (x > 88.7228 -> +inf, x < -103.97 -> 0;
//                                      subnormal results 0.74 ulp, rounded twice)
//   other float overloads              the double result rounded once (0 of 10^5 seeded arguments
//                                      differ from the C library's double result rounded to float)
// Non-finite arguments: NaN in -> NaN out; exp(+inf) = +inf, exp(-inf) = 0; sin/cos(+-inf) = NaN.
// The polynomials and reductions are fdlibm's (Sun Microsystems, 1993: "Permission to use, copy,
// modify, and distribute this software is freely granted, provided that this notice is
// preserved."), exp's is a Taylor polynomial.
//
// Cost: no allocation, no state, no table, no branch on data beyond range checks. exp: 13
// multiply-adds and 8 other operations; log: one division and 11 multiply-adds; sincos: one
// reduction (2 more steps when x is within 2^-16 relative of a multiple of pi/2) and two
// polynomials of 6 terms, shared by sin and cos. Instructions per call (callgrind, x86-64 GCC 12
// -O3, 10^6 calls, the loop subtracted) beside glibc 2.36's: exp 48 (54), log 63 (55), sincos 85
// (sin + cos 146), float exp 36 (expf 33). Command: motionflow-bench-math (apps/bench/math_cost.cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "motionflow/lanes.hpp"

// Every function here is inlined at each call (always_inline), so it is compiled with the flags
// of the translation unit that calls it: the RNG (compiled without contraction in every build)
// can never be linked to an out-of-line copy that another translation unit compiled with FMA.
#if defined(__GNUC__) || defined(__clang__)
#define MF_PORTABLE_INLINE inline __attribute__((always_inline))
#else
#define MF_PORTABLE_INLINE inline
#endif

namespace mf {

namespace portable_detail {

MF_PORTABLE_INLINE double from_bits(std::uint64_t b) noexcept {
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}

MF_PORTABLE_INLINE int biased_exponent(double v) noexcept {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return static_cast<int>((b >> 52) & 0x7ff);
}

/// c[0] r^(N-1) + ... + c[N-1] by Horner's rule, in this order (the same roundings everywhere).
template <typename V, typename E, int N>  // V: E, or Lanes of E
MF_PORTABLE_INLINE V horner(const V& r, const E (&c)[N]) noexcept {
  V q = c[0] - V{};  // c[0] in every lane
  for (int i = 1; i < N; ++i) q = q * r + c[i];
  return q;
}

/// 2^k for -1022 <= k <= 1023, exactly.
MF_PORTABLE_INLINE double pow2(int k) noexcept { return from_bits(static_cast<std::uint64_t>(k + 1023) << 52); }

/// The integer nearest to x (ties to even) for |x| < 2^51, as a double: x + 1.5 2^52 rounds to
/// an integer in the default rounding mode.
MF_PORTABLE_INLINE double round_to_integer(double x) noexcept {
  const double shifter = 6755399441055744.0;  // 1.5 * 2^52
  return (x + shifter) - shifter;
}

// sin and cos of x + y, |x + y| <= pi/4, y the tail of the argument reduction: fdlibm's
// __kernel_sin and __kernel_cos (the cos in FreeBSD's more accurate form).
// Templates on the type of x and y: double, or Lanes of doubles (lanes.hpp; the same operations
// on each lane).
template <class V>
MF_PORTABLE_INLINE V kernel_sin(const V& x, const V& y) noexcept {
  const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03, S3 = -1.98412698298579493134e-04,
               S4 = 2.75573137070700676789e-06, S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const V z = x * x, v = z * x;
  const V r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

template <class V>
MF_PORTABLE_INLINE V kernel_cos(const V& x, const V& y) noexcept {
  const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03, C3 = 2.48015872894767294178e-05,
               C4 = -2.75573143513906633035e-07, C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const V z = x * x;
  const V r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const V hz = 0.5 * z, w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + (z * r - x * y));
}

// e^x = 2^k e^r: returns e^r for x = k ln2 + r, |r| <= ln2 / 2, and t = x log2(e) + 1.5 2^52,
// whose low mantissa bits hold k (kd = t - 1.5 2^52 exactly). ln2_hi has 32 significant bits, so
// k ln2_hi is exact. e^r = 1 + (r + r^2 q(r)), q the Taylor polynomial of (e^r - 1 - r) / r^2 to
// degree 11 (truncation below 2^-57 on |r| <= 0.347), Horner; the 1 is added last.
template <class V>  // double, or Lanes of doubles (lanes.hpp): each lane as the double
MF_PORTABLE_INLINE V exp_reduced(const V& x, V* t) noexcept {
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const double shifter = 6755399441055744.0;  // 1.5 * 2^52
  *t = x * 1.44269504088896338700e+00 + shifter;
  const V kd = *t - shifter;
  const V r = (x - kd * ln2_hi) - kd * ln2_lo;
  static constexpr double c[] = {1.0 / 6227020800.0, 1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0,
                                 1.0 / 362880.0,     1.0 / 40320.0,     1.0 / 5040.0,      1.0 / 720.0,
                                 1.0 / 120.0,        1.0 / 24.0,        1.0 / 6.0,         0.5};  // 1/13! .. 1/2!
  return 1.0 + (r + (r * r) * horner(r, c));
}

// The float reduction: fdlibm's e_expf.c constants (ln2_hi: 16 significant bits), t = x log2(e)
// + 1.5 2^23, e^r by its Taylor polynomial of degree 7 (truncation below 2^-27 relative on
// |r| <= 0.347).
template <class V>  // float, or Lanes of floats
MF_PORTABLE_INLINE V exp_reduced_f(const V& x, V* t) noexcept {
  const float ln2_hi = 6.9314575195e-01f, ln2_lo = 1.4286067653e-06f;
  *t = x * 1.44269502162933349609f + 12582912.0f;
  const V kd = *t - 12582912.0f;
  const V r = (x - kd * ln2_hi) - kd * ln2_lo;
  static constexpr float c[] = {1.0f / 5040.0f, 1.0f / 720.0f, 1.0f / 120.0f, 1.0f / 24.0f, 1.0f / 6.0f, 0.5f};
  return 1.0f + (r + (r * r) * horner(r, c));
}

MF_PORTABLE_INLINE float exp_reduced(float x, float* t) noexcept { return exp_reduced_f(x, t); }

MF_PORTABLE_INLINE float from_bits_f(std::uint32_t b) noexcept {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

}  // namespace portable_detail

/// e^x (double). See the top of this file for the error and the special values.
MF_PORTABLE_INLINE double portable_exp(double x) noexcept {
  using namespace portable_detail;
  if (x != x) return x;
  if (x > 709.782712893383973096) return std::numeric_limits<double>::infinity();
  if (x < -745.13321910194110842) return 0.0;
  double t;
  const double p = exp_reduced(x, &t);
  const int k = static_cast<int>(t - 6755399441055744.0);
  if (k > 1023) return p * pow2(k - 1) * 2.0;
  if (k < -1021) return p * pow2(k + 600) * pow2(-600);  // subnormal or near it: rounded twice
  return p * pow2(k);
}

/// Natural logarithm (double). See the top of this file for the error and the special values.
MF_PORTABLE_INLINE double portable_log(double x) noexcept {
  if (x != x || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  // x = m 2^e with m in [sqrt(1/2), sqrt(2)), from the bits (exact; what frexp does, inline).
  using namespace portable_detail;
  int e = 0;
  if (x < 2.2250738585072014e-308) {  // subnormal: scale into the normal range first
    x *= 18014398509481984.0;          // 2^54, exact
    e = -54;
  }
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  e += static_cast<int>((b >> 52) & 0x7ff) - 1022;
  double m = from_bits((b & 0x000fffffffffffffull) | 0x3fe0000000000000ull);  // in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m = m * 2.0;  // exact
    e -= 1;
  }
  // log(m) = log(1 + f) = 2 atanh(s), s = f / (2 + f): fdlibm's e_log.c, a
  // minimax polynomial R in s^2 and the rounding kept to the last addition.
  const double Lg1 = 6.666666666666735130e-01, Lg2 = 3.999999999940941908e-01, Lg3 = 2.857142874366239149e-01,
               Lg4 = 2.222219843214978396e-01, Lg5 = 1.818357216161805012e-01, Lg6 = 1.531383769920937332e-01,
               Lg7 = 1.479819860511658591e-01;
  const double f = m - 1.0;  // exact
  const double sr = f / (2.0 + f), z = sr * sr, w = z * z;
  const double t1 = w * (Lg2 + w * (Lg4 + w * Lg6)), t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const double R = t2 + t1, hfsq = 0.5 * f * f;
  // log 2 split into a high part (e ln2_hi exact) and a low part.
  const double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  const double de = static_cast<double>(e);
  return de * ln2_hi - ((hfsq - (sr * (hfsq + R) + de * ln2_lo)) - f);
}

/// sin x and cos x together (double). See the top of this file for the error.
MF_PORTABLE_INLINE void portable_sincos(double x, double* s, double* c) noexcept {
  using namespace portable_detail;
  if (!(x - x == 0.0)) {  // NaN or +-inf
    *s = *c = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double two_pi = 6.28318530717958623200e+00;
  if (std::fabs(x) > 823549.6654) x = std::fmod(x, two_pi);  // exact; beyond 2^19 pi/2
  // x = n pi/2 + (y + y_tail): fdlibm's __ieee754_rem_pio2 for |x| < 2^19 pi/2. pi/2 is split
  // into parts of 33 significant bits (n pio2_k exact for |n| < 2^20) and tails; a second and a
  // third part are taken only when the first ones cancel most of x (x near a multiple of pi/2),
  // which keeps y accurate to ~2^-100 relative even there.
  const double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
  const double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
  const double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
  const double nd = round_to_integer(x * 6.36619772367581382433e-01);
  double r = x - nd * pio2_1, w = nd * pio2_1t, y = r - w;
  const int ex = biased_exponent(x);
  if (ex - biased_exponent(y) > 16) {
    double t = r;
    w = nd * pio2_2;
    r = t - w;
    w = nd * pio2_2t - ((t - r) - w);
    y = r - w;
    if (ex - biased_exponent(y) > 49) {
      t = r;
      w = nd * pio2_3;
      r = t - w;
      w = nd * pio2_3t - ((t - r) - w);
      y = r - w;
    }
  }
  const double y_tail = (r - y) - w;
  const double ks = kernel_sin(y, y_tail), kc = kernel_cos(y, y_tail);
  switch (static_cast<int>(static_cast<std::int64_t>(nd) & 3)) {
    case 0: *s = ks; *c = kc; break;
    case 1: *s = kc; *c = -ks; break;
    case 2: *s = -ks; *c = -kc; break;
    default: *s = -kc; *c = ks; break;
  }
}

MF_PORTABLE_INLINE double portable_sin(double x) noexcept {
  double s, c;
  portable_sincos(x, &s, &c);
  return s;
}

MF_PORTABLE_INLINE double portable_cos(double x) noexcept {
  double s, c;
  portable_sincos(x, &s, &c);
  return c;
}

/// e^x (float), in float arithmetic: the hot kernel of the float presets (GP kernels, reward).
/// The same reduction as the double one (portable_detail::exp_reduced).
MF_PORTABLE_INLINE float portable_exp(float x) noexcept {
  using namespace portable_detail;
  if (x != x) return x;
  if (x > 88.72283172607421875f) return std::numeric_limits<float>::infinity();  // e^x > FLT_MAX
  if (x < -103.972084045410156f) return 0.0f;  // below half the smallest subnormal
  float t;
  const float p = exp_reduced(x, &t);
  const int k = static_cast<int>(t - 12582912.0f);
  const auto pow2f = [](int e) noexcept { return from_bits_f(static_cast<std::uint32_t>(e + 127) << 23); };  // -126 <= e <= 127
  if (k > 127) return p * pow2f(k - 1) * 2.0f;
  if (k < -125) return p * pow2f(k + 64) * pow2f(-64);  // subnormal or near it: rounded twice
  return p * pow2f(k);
}

/// e^x for the kernels' loops (GP kernel vectors, the planner's reward): the same bits as
/// portable_exp for -708 <= x <= 709 (float: -86.5 <= x <= 88), +0 below (where portable_exp
/// gives less than 3.4e-308, float 2.8e-38, so the absolute difference is below that), NaN for
/// NaN; above that range the result is not e^x (the kernels pass x <= 0). No branch: the range
/// is applied by a bit mask, so GCC vectorises a loop of these at -O3 without -ffast-math (checked
/// with -fopt-info-vec: AVX2 double and float, SSE2 float, aarch64 NEON double and float; SSE2
/// double and armhf stay scalar). Cost per lane: portable_exp's normal path (13 multiply-adds in
/// double, 7 in float, and 8 other operations) plus a compare and an and.
template <typename T, int L>
MF_PORTABLE_INLINE Lanes<T, L> portable_exp_lanes(const Lanes<T, L>& x) noexcept;

MF_PORTABLE_INLINE double portable_exp_kernel(double x) noexcept { return portable_exp_lanes<double, 1>(x); }
MF_PORTABLE_INLINE float portable_exp_kernel(float x) noexcept { return portable_exp_lanes<float, 1>(x); }

/// portable_exp_kernel on each of L lanes (lanes.hpp), T double or float: for kernels whose loop
/// the vectoriser does not take as written (the planner's reward, with the steps as lanes). The
/// same bits as portable_exp_kernel in every lane; portable_exp_kernel is this with L = 1.
template <typename T, int L>
MF_PORTABLE_INLINE Lanes<T, L> portable_exp_lanes(const Lanes<T, L>& x) noexcept {
  using namespace portable_detail;
  using V = Lanes<T, L>;
  if constexpr (std::is_same_v<T, double>) {
    using U = Lanes<std::uint64_t, L>;
    V t;
    const V p = exp_reduced(x, &t);
    // 2^k: (k + 1023) mod 2^12 in the exponent field; below -708 every bit cleared (also a garbage 2^k)
    const V e = p * lanes_bits<V>((lanes_bits<U>(t) + std::uint64_t{1023}) << 52);
    return lanes_bits<V>(lanes_bits<U>(e) & ~lanes_less_mask<U>(x, -708.0));
  } else {
    static_assert(std::is_same_v<T, float>, "double or float lanes");
    using U = Lanes<std::uint32_t, L>;
    V t;
    const V p = exp_reduced_f(x, &t);
    const V e = p * lanes_bits<V>((lanes_bits<U>(t) + std::uint32_t{127}) << 23);
    return lanes_bits<V>(lanes_bits<U>(e) & ~lanes_less_mask<U>(x, -86.5f));
  }
}

/// sin x and cos x for the kernels' loops (the planner's forward kinematics of 4 configurations
/// at once): portable_sincos with one reduction step always (pi/2 in 33 + 33 + 53 bits, n pi/2_1
/// exact for |n| < 2^20) and the quadrant chosen by bit masks, no branch, so a loop of these
/// vectorises (AVX2, NEON; SSE2 in 2 lanes). For |x| <= 2^19 pi/2 the same bits as
/// portable_sincos wherever that one takes one reduction step too (x not within 2^-16 relative
/// of a multiple of pi/2: every joint angle in practice), and within 2.3e-16 absolute of it next
/// to a multiple (its extra steps keep 1 ulp relative to a result near 0; the absolute error
/// stays that of one step). NaN and +-inf give NaN; beyond 2^19 pi/2 the result is not sin x
/// (callers pass joint angles clamped to their limits). Cost per lane: portable_sincos's
/// polynomials, the first reduction step and 8 bit operations.
template <class V>  // double, or Lanes of doubles (lanes.hpp): each lane as the double
MF_PORTABLE_INLINE void portable_sincos_kernel(const V& x, V* s, V* c) noexcept {
  using namespace portable_detail;
  using U = LanesBits64<V>;
  const double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
  const double shifter = 6755399441055744.0;  // 1.5 * 2^52: t's low mantissa bits hold n
  const V t = x * 6.36619772367581382433e-01 + shifter;
  const V nd = t - shifter;
  const V r = x - nd * pio2_1, w = nd * pio2_1t, y = r - w;
  const V y_tail = (r - y) - w;
  const V ks = kernel_sin(y, y_tail), kc = kernel_cos(y, y_tail);
  const U tb = lanes_bits<U>(t), sb = lanes_bits<U>(ks), cb = lanes_bits<U>(kc);
  const U odd = U{} - (tb & std::uint64_t{1});  // n mod 4 in {1, 3}: sin and cos swap
  const U s_sign = (tb & std::uint64_t{2}) << 62, c_sign = ((tb + std::uint64_t{1}) & std::uint64_t{2}) << 62;
  *s = lanes_bits<V>(((cb & odd) | (sb & ~odd)) ^ s_sign);
  *c = lanes_bits<V>(((sb & odd) | (cb & ~odd)) ^ c_sign);
}

// The other float overloads compute in double and round once (called a few times a plan).
MF_PORTABLE_INLINE float portable_log(float x) noexcept { return static_cast<float>(portable_log(static_cast<double>(x))); }
MF_PORTABLE_INLINE void portable_sincos(float x, float* s, float* c) noexcept {
  double sd, cd;
  portable_sincos(static_cast<double>(x), &sd, &cd);
  *s = static_cast<float>(sd);
  *c = static_cast<float>(cd);
}
MF_PORTABLE_INLINE float portable_sin(float x) noexcept { return static_cast<float>(portable_sin(static_cast<double>(x))); }
MF_PORTABLE_INLINE float portable_cos(float x) noexcept { return static_cast<float>(portable_cos(static_cast<double>(x))); }

}  // namespace mf
