// The planner's random numbers: the same bits on every platform (golden values recorded on x86-64
// and checked on aarch64, armhf and the Cortex-M7 image), and a sound standard normal.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "motionflow/rng.hpp"
#include "support/rng_golden.hpp"

TEST_CASE("the generator gives the same bits on every platform", "[rng]") {
  mf::Rng r(mf::test::kRngGoldenNormalSeed);
  for (std::uint64_t g : mf::test::kRngGoldenNormal) {
    const double x = r.normal();
    std::uint64_t b;
    std::memcpy(&b, &x, 8);
    CHECK(b == g);
  }
  mf::Rng u(mf::test::kRngGoldenU32Seed);
  for (std::uint32_t g : mf::test::kRngGoldenU32) CHECK(u.next_u32() == g);
}

TEST_CASE("normals have the moments of a standard normal", "[rng]") {
  mf::Rng r(99);
  const int n = 200000;
  double m1 = 0, m2 = 0, m4 = 0;
  int tail = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    m1 += x;
    m2 += x * x;
    m4 += x * x * x * x;
    tail += std::fabs(x) > 1.959964;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  CHECK(std::fabs(m1) < 0.01);
  CHECK(std::fabs(m2 - 1) < 0.015);
  CHECK(std::fabs(m4 - 3) < 0.08);
  CHECK(std::fabs(static_cast<double>(tail) / n - 0.05) < 0.003);
  // Uniforms in [0, 1).
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform();
    CHECK(u >= 0.0);
    CHECK(u < 1.0);
  }
}
