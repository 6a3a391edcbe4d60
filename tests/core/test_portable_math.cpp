// The core's own exp, log, sin, cos (core/include/motionflow/portable_math.hpp): their error in
// ulps against a more precise reference, their special values, and the same bits on every target.
//
// Reference: the C library's long double functions where long double is wider than double
// (x86-64: 64-bit significand; aarch64: 113-bit), else (armhf, where long double is double) the
// double functions, whose own error (glibc: below 1 ulp) then adds to what is measured; the bound
// checked is wider by 1 ulp there. Float overloads are checked against the double functions
// rounded to float. This file is compiled without multiply-add contraction (tests/core/
// CMakeLists.txt), so the bit pattern test holds in every configuration.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "motionflow/portable_math.hpp"
#include "motionflow/rng.hpp"

namespace {

constexpr bool kWideLongDouble = LDBL_MANT_DIG > DBL_MANT_DIG;
// Allowed error in ulps of the result (the header states 1 ulp against the exact value).
constexpr double kBoundUlps = kWideLongDouble ? 1.0 : 2.0;

// |got - ref| in units of the last place of a double at ref.
double ulps(double got, long double ref) {
  if (std::isnan(got) && std::isnan(static_cast<double>(ref))) return 0;
  const double r = static_cast<double>(ref);
  if (r == 0) return got == 0 ? 0 : std::numeric_limits<double>::infinity();
  int e = 0;
  std::frexp(r, &e);
  const long double ulp = std::ldexp(1.0L, std::max(e - DBL_MANT_DIG, DBL_MIN_EXP - DBL_MANT_DIG));
  return static_cast<double>(std::fabs(static_cast<long double>(got) - ref) / ulp);
}

long double ref_exp(double x) { return kWideLongDouble ? std::exp(static_cast<long double>(x)) : std::exp(x); }
long double ref_log(double x) { return kWideLongDouble ? std::log(static_cast<long double>(x)) : std::log(x); }
long double ref_sin(double x) { return kWideLongDouble ? std::sin(static_cast<long double>(x)) : std::sin(x); }
long double ref_cos(double x) { return kWideLongDouble ? std::cos(static_cast<long double>(x)) : std::cos(x); }

struct Range {
  double lo, hi;
};

// Worst error in ulps over n uniform arguments in [lo, hi] (seeded: the same arguments everywhere).
template <typename F, typename R>
double worst_ulps(F f, R ref, Range r, int n, std::uint64_t seed) {
  mf::Rng rng(seed);
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.lo + (r.hi - r.lo) * rng.uniform();
    worst = std::max(worst, ulps(f(x), ref(x)));
  }
  return worst;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

constexpr int kN = 100000;

}  // namespace

TEST_CASE("portable_exp is within its stated ulps", "[portable_math]") {
  const auto f = [](double x) { return mf::portable_exp(x); };
  for (const Range r : {Range{-1, 1}, Range{-0.35, 0.35}, Range{-1e-8, 1e-8}, Range{-708, 709.78}, Range{-30, 30}}) {
    const double w = worst_ulps(f, ref_exp, r, kN, 11);
    INFO("exp on [" << r.lo << ", " << r.hi << "]: worst " << w << " ulp");
    CHECK(w <= kBoundUlps);
  }
  // Subnormal results: the result is rounded twice, still within 1 ulp of the subnormal grid.
  CHECK(worst_ulps(f, ref_exp, Range{-745, -708.5}, 20000, 12) <= 1.0 + kBoundUlps);
}

TEST_CASE("portable_log is within its stated ulps", "[portable_math]") {
  const auto f = [](double x) { return mf::portable_log(x); };
  for (const Range r : {Range{0.5, 2}, Range{0.99, 1.01}, Range{1e-3, 1e3}, Range{1, 1e300}}) {
    const double w = worst_ulps(f, ref_log, r, kN, 21);
    INFO("log on [" << r.lo << ", " << r.hi << "]: worst " << w << " ulp");
    CHECK(w <= kBoundUlps);
  }
  // Log-uniform over every binade, subnormals included.
  double worst = 0;
  for (double x = 4e-320; x < 1e308; x *= 1.37) worst = std::max(worst, ulps(mf::portable_log(x), ref_log(x)));
  INFO("log over 4e-320 .. 1e308 (x 1.37 steps): worst " << worst << " ulp");
  CHECK(worst <= kBoundUlps);
}

TEST_CASE("portable_sin and portable_cos are within their stated ulps", "[portable_math]") {
  const auto s = [](double x) { return mf::portable_sin(x); };
  const auto c = [](double x) { return mf::portable_cos(x); };
  for (const Range r : {Range{-0.785, 0.785}, Range{-3.2, 3.2}, Range{-100, 100}, Range{-8e5, 8e5}}) {
    const double ws = worst_ulps(s, ref_sin, r, kN, 31), wc = worst_ulps(c, ref_cos, r, kN, 32);
    INFO("sin / cos on [" << r.lo << ", " << r.hi << "]: worst " << ws << " / " << wc << " ulp");
    CHECK(ws <= kBoundUlps);
    CHECK(wc <= kBoundUlps);
  }
  // Joint angles next to multiples of pi/2, where the reduction cancels most.
  double worst = 0;
  for (int q = -8; q <= 8; ++q)
    for (int i = -200; i <= 200; ++i) {
      const double x = q * 1.57079632679489661923 + i * 1e-9;
      worst = std::max({worst, ulps(mf::portable_sin(x), ref_sin(x)), ulps(mf::portable_cos(x), ref_cos(x))});
    }
  INFO("sin / cos within 2e-7 of k pi/2, |k| <= 8: worst " << worst << " ulp");
  CHECK(worst <= kBoundUlps);
  // sincos gives the values of sin and cos.
  double sv, cv;
  mf::portable_sincos(0.7, &sv, &cv);
  CHECK(bits(sv) == bits(mf::portable_sin(0.7)));
  CHECK(bits(cv) == bits(mf::portable_cos(0.7)));
}

// |got - ref| in units of the last place of a float at ref (ref exact to double precision).
double ulps_float(float got, double ref) {
  if (ref == 0) return got == 0.0f ? 0 : std::numeric_limits<double>::infinity();
  int e = 0;
  std::frexp(ref, &e);
  const double ulp = std::ldexp(1.0, std::max(e - FLT_MANT_DIG, FLT_MIN_EXP - FLT_MANT_DIG));
  return std::fabs(static_cast<double>(got) - ref) / ulp;
}

TEST_CASE("portable_exp(float) is within its stated ulps, the other float overloads round the double", "[portable_math]") {
  mf::Rng rng(41);
  double worst_exp = 0;
  int off_log = 0, off_trig = 0;
  for (int i = 0; i < kN; ++i) {
    for (const double span : {175.0, 2.0}) {  // [-87, 88] and [-1, 1]
      const float x = static_cast<float>(span == 2.0 ? -1.0 + 2.0 * rng.uniform() : -87.0 + 175.0 * rng.uniform());
      worst_exp = std::max(worst_exp, ulps_float(mf::portable_exp(x), static_cast<double>(ref_exp(static_cast<double>(x)))));
    }
    const float y = static_cast<float>(std::ldexp(1.0 + rng.uniform(), static_cast<int>(rng.next_u32() % 200) - 100));
    off_log += mf::portable_log(y) != static_cast<float>(std::log(static_cast<double>(y)));
    const float a = static_cast<float>(-10.0 + 20.0 * rng.uniform());
    float s, c;
    mf::portable_sincos(a, &s, &c);
    off_trig += s != static_cast<float>(std::sin(static_cast<double>(a)));
    off_trig += c != static_cast<float>(std::cos(static_cast<double>(a)));
  }
  // Subnormal results (rounded twice).
  double worst_sub = 0;
  for (int i = 0; i < 20000; ++i) {
    const float x = static_cast<float>(-103.0 + 16.0 * rng.uniform());
    worst_sub = std::max(worst_sub, ulps_float(mf::portable_exp(x), static_cast<double>(ref_exp(static_cast<double>(x)))));
  }
  INFO("float exp: worst " << worst_exp << " ulp (normal results), " << worst_sub << " ulp (subnormal)");
  CHECK(worst_exp <= 1.0);
  CHECK(worst_sub <= 1.5);
  // log, sin, cos: the double results differ from libm's by at most an ulp of double, so the
  // float roundings differ only where libm's value is within 1 ulp (double) of a float rounding
  // boundary.
  INFO("float log / sin+cos different from libm's double rounded to float, of " << kN << ": " << off_log << " / "
                                                                               << off_trig);
  CHECK(off_log <= kN / 10000);
  CHECK(off_trig <= kN / 5000);
}

TEST_CASE("portable math special values", "[portable_math]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(mf::portable_exp(0.0) == 1.0);
  CHECK(mf::portable_exp(710.0) == inf);
  CHECK(mf::portable_exp(inf) == inf);
  CHECK(mf::portable_exp(-inf) == 0.0);
  CHECK(mf::portable_exp(-746.0) == 0.0);
  CHECK(std::isnan(mf::portable_exp(nan)));
  CHECK(mf::portable_exp(709.78) < inf);
  CHECK(mf::portable_exp(709.78) > 1.7e308);
  CHECK(mf::portable_exp(-740.0) > 0.0);  // subnormal
  CHECK(mf::portable_log(1.0) == 0.0);
  CHECK(mf::portable_log(0.0) == -inf);
  CHECK(mf::portable_log(inf) == inf);
  CHECK(std::isnan(mf::portable_log(-1.0)));
  CHECK(std::isnan(mf::portable_log(nan)));
  CHECK(mf::portable_sin(0.0) == 0.0);
  CHECK(mf::portable_cos(0.0) == 1.0);
  CHECK(std::isnan(mf::portable_sin(inf)));
  CHECK(std::isnan(mf::portable_cos(-inf)));
  CHECK(std::isnan(mf::portable_sin(nan)));
  CHECK(std::fabs(mf::portable_sin(1e300)) <= 1.0);  // reduced by fmod: deterministic, bounded
  CHECK(mf::portable_exp(88.8f) == std::numeric_limits<float>::infinity());
  CHECK(mf::portable_exp(88.72f) < std::numeric_limits<float>::infinity());
  CHECK(mf::portable_exp(-104.0f) == 0.0f);
  CHECK(mf::portable_exp(0.0f) == 1.0f);
  CHECK(mf::portable_exp(-std::numeric_limits<float>::infinity()) == 0.0f);
  CHECK(mf::portable_exp(88.72f) > 3.3e38f);
  CHECK(mf::portable_exp(-100.0f) > 0.0f);  // subnormal
  CHECK(std::isnan(mf::portable_exp(std::numeric_limits<float>::quiet_NaN())));
}

// The kernels' branch-free exp: portable_exp's bits on its range, +0 below, NaN for NaN.
TEST_CASE("portable_exp_kernel gives portable_exp's bits on its range and 0 below", "[portable_math]") {
  mf::Rng rng(11);
  int differ = 0, differ_f = 0;
  static double x[256], y[256];  // static: 6 KB off the Cortex-M7 test image's stack
  static float xf[256], yf[256];
  for (int rep = 0; rep < 400; ++rep) {
    for (int i = 0; i < 256; ++i) {
      const double u = rng.uniform();
      x[i] = rep % 2 ? -708.0 + 1417.0 * u : -50.0 * u;  // the whole range; the kernels' usual arguments
      xf[i] = static_cast<float>(rep % 2 ? -86.5 + 174.5 * u : -20.0 * u);
    }
    for (int i = 0; i < 256; ++i) y[i] = mf::portable_exp_kernel(x[i]);  // a loop the compiler may vectorise
    for (int i = 0; i < 256; ++i) yf[i] = mf::portable_exp_kernel(xf[i]);
    for (int i = 0; i < 256; ++i) {
      const double r = mf::portable_exp(x[i]);
      const float rf = mf::portable_exp(xf[i]);
      differ += std::memcmp(&r, &y[i], sizeof r) != 0;
      differ_f += std::memcmp(&rf, &yf[i], sizeof rf) != 0;
    }
  }
  CHECK(differ == 0);
  CHECK(differ_f == 0);
  const double inf = std::numeric_limits<double>::infinity();
  const float inff = std::numeric_limits<float>::infinity();
  for (double v : {-708.01, -745.0, -1e5, -1e300, -inf}) {
    CAPTURE(v);
    CHECK(mf::portable_exp_kernel(v) == 0.0);
    CHECK(!std::signbit(mf::portable_exp_kernel(v)));
  }
  for (float v : {-86.51f, -104.0f, -1e30f, -inff}) {
    CAPTURE(v);
    CHECK(mf::portable_exp_kernel(v) == 0.0f);
  }
  CHECK(mf::portable_exp_kernel(-708.0) == mf::portable_exp(-708.0));
  CHECK(mf::portable_exp_kernel(0.0) == 1.0);
  CHECK(mf::portable_exp_kernel(0.0f) == 1.0f);
  CHECK(std::isnan(mf::portable_exp_kernel(std::numeric_limits<double>::quiet_NaN())));
  CHECK(std::isnan(mf::portable_exp_kernel(std::numeric_limits<float>::quiet_NaN())));
}

// The kernels' lanes (lanes.hpp): each lane of portable_exp_lanes gives portable_exp_kernel's bits.
TEST_CASE("portable_exp_lanes gives portable_exp_kernel's bits in every lane", "[portable_math][lanes]") {
  mf::Rng rng(12);
  int differ = 0, differ_f = 0;
  for (int rep = 0; rep < 20000; ++rep) {
    double x[4];
    float xf[4];
    for (int l = 0; l < 4; ++l) {
      const double u = rng.uniform();
      x[l] = rep % 3 == 0 ? -800.0 + 1509.0 * u : -40.0 * u;  // below -708 and above 0 included
      xf[l] = static_cast<float>(rep % 3 == 0 ? -100.0 + 188.0 * u : -20.0 * u);
    }
    if (rep == 0) x[1] = std::numeric_limits<double>::quiet_NaN();
    double y[4];
    float yf[4];
    mf::lanes_store(y, mf::portable_exp_lanes<double, 4>(mf::lanes_load<mf::Lanes<double, 4>>(x)));
    mf::lanes_store(yf, mf::portable_exp_lanes<float, 4>(mf::lanes_load<mf::Lanes<float, 4>>(xf)));
    for (int l = 0; l < 4; ++l) {
      const double r = mf::portable_exp_kernel(x[l]);
      const float rf = mf::portable_exp_kernel(xf[l]);
      differ += std::memcmp(&r, &y[l], sizeof r) != 0;
      differ_f += std::memcmp(&rf, &yf[l], sizeof rf) != 0;
    }
  }
  CHECK(differ == 0);
  CHECK(differ_f == 0);
}

// The branch-free sincos of the kernels: portable_sincos's bits where that takes one reduction
// step, within 2.3e-16 next to multiples of pi/2, the same bits in lanes of 4, NaN for NaN and inf.
TEST_CASE("portable_sincos_kernel gives portable_sincos's bits but next to multiples of pi/2", "[portable_math][lanes]") {
  mf::Rng rng(13);
  int differ = 0, lanes_differ = 0, near = 0;
  double worst = 0;
  const double half_pi = 1.57079632679489661923;
  for (int rep = 0; rep < 25000; ++rep) {
    double x[4];
    for (int l = 0; l < 4; ++l) {
      const double u = rng.uniform();
      switch ((rep + l) % 4) {
        case 0: x[l] = -7.0 + 14.0 * u; break;                                            // joint angles
        case 1: x[l] = (u - 0.5) * 2.0 * 823549.0; break;                                 // the whole range
        case 2: x[l] = std::floor((u - 0.5) * 2000.0) * half_pi + (rng.uniform() - 0.5) * 1e-6; break;  // next to n pi/2
        default: x[l] = std::floor((u - 0.5) * 16.0) * half_pi; break;                     // at n pi/2 (rounded)
      }
    }
    double s4[4], c4[4];
    mf::Lanes<double, 4> sv, cv;
    mf::portable_sincos_kernel(mf::lanes_load<mf::Lanes<double, 4>>(x), &sv, &cv);
    mf::lanes_store(s4, sv);
    mf::lanes_store(c4, cv);
    for (int l = 0; l < 4; ++l) {
      double s, c, ks, kc;
      mf::portable_sincos(x[l], &s, &c);
      mf::portable_sincos_kernel(x[l], &ks, &kc);
      lanes_differ += std::memcmp(&ks, &s4[l], sizeof ks) != 0 || std::memcmp(&kc, &c4[l], sizeof kc) != 0;
      const bool same = std::memcmp(&ks, &s, sizeof s) == 0 && std::memcmp(&kc, &c, sizeof c) == 0;
      if (!same) {
        // Only where portable_sincos takes a further reduction step: x within 2^-16 relative of n pi/2.
        const double n = std::nearbyint(x[l] / half_pi);
        const bool near_multiple = n != 0 && std::fabs(x[l] - n * half_pi) <= std::ldexp(std::fabs(x[l]), -15);
        near += near_multiple;
        differ += !near_multiple;
        worst = std::max({worst, std::fabs(ks - s), std::fabs(kc - c)});
      }
    }
  }
  INFO("differing next to multiples of pi/2: " << near << ", worst |kernel - portable_sincos| " << worst);
  CHECK(differ == 0);
  CHECK(lanes_differ == 0);
  CHECK(worst <= 2.3e-16);
  CHECK(near > 0);  // the test reaches the case it bounds
  for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    double s, c;
    mf::portable_sincos_kernel(v, &s, &c);
    CHECK(std::isnan(s));
    CHECK(std::isnan(c));
  }
  double s, c;
  mf::portable_sincos_kernel(0.0, &s, &c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
}

// The same arguments give the same bits on every target: an FNV-1a hash of the results' bits over
// fixed arguments, recorded on x86-64 (the cross stages and the Cortex-M7 runner check it).
TEST_CASE("portable math gives the same bits on every target", "[portable_math]") {
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](double v) {
    const std::uint64_t b = bits(v);
    for (int i = 0; i < 8; ++i) {
      h ^= (b >> (8 * i)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  mf::Rng rng(51);
  for (int i = 0; i < 20000; ++i) {
    const double u = rng.uniform();
    mix(mf::portable_exp(-700.0 + 1400.0 * u));
    mix(mf::portable_log(std::ldexp(0.5 + u, static_cast<int>(rng.next_u32() % 2000) - 1000)));
    double s, c;
    mf::portable_sincos(-1e4 + 2e4 * u, &s, &c);
    mix(s);
    mix(c);
    mix(static_cast<double>(mf::portable_exp(static_cast<float>(-80.0 + 160.0 * u))));
    mix(static_cast<double>(mf::portable_sin(static_cast<float>(-4.0 + 8.0 * u))));
  }
  // Two 32-bit halves: newlib-nano's printf (Cortex-M7) has no %llx.
  std::printf("portable math bit hash: 0x%08lx%08lx\n", static_cast<unsigned long>(h >> 32),
              static_cast<unsigned long>(h & 0xffffffffu));
  CHECK(h == 0xa7c32a002839b2b1ull);
}
