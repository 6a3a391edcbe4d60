// Golden values of mf::Rng recorded on x86-64: the bits every platform must reproduce (checked
// by tests/core/test_rng.cpp on the hosted targets and by the Cortex-M7 image).
#pragma once

#include <cstdint>

namespace mf::test {

/// Bit patterns of the first Rng(12345).normal() values (IEEE-754 double).
constexpr std::uint64_t kRngGoldenNormal[] = {
    0x4005cd143578949aull, 0xbff80b021f536a74ull, 0xbff40fed12ec7abbull, 0xbff00f2b6697a543ull,
    0x3ff54e77ec3db802ull, 0x3ff30e19896b804dull, 0x3ffb73885bfeb103ull, 0xbfe22d78c3089ee8ull,
};
constexpr std::uint64_t kRngGoldenNormalSeed = 12345;

/// The first Rng(7).next_u32() values.
constexpr std::uint32_t kRngGoldenU32[] = {0x6b5a8e41u, 0x5ca521a4u, 0xb262844au, 0xd5eb7f3cu};
constexpr std::uint64_t kRngGoldenU32Seed = 7;

}  // namespace mf::test
