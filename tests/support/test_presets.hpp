// Test support: the presets the core's tests build their synthetic models for. No cost (types).
//
// Hosted: TestDouble and TestFloat are mf::SbcDouble and mf::SbcFloat, the controller's presets.
// On the Cortex-M7 test runner (MF_TEST_SMALL_RAM, defined by toolchains/mcu/core_tests.cmake) an
// SBC-capacity model file is over 4 MB (16 clusters of 128 GP points and 128 demos of 64, each
// with its N x N Cholesky factor) and does not fit the board's 4 MB of RAM; there TestCapacity
// is SbcCapacity with the maxima cut to what the synthetic models use (3 families, up to 4
// demos each of at most 36 grid points, up to 128 pooled points per cluster): the same counts
// in the files, the same loops over them, smaller files (about 0.7 MB in double).
#pragma once

#include "motionflow/config.hpp"

namespace mf::test {

#ifdef MF_TEST_SMALL_RAM
struct TestCapacity : SbcCapacity {
  static constexpr int kClusters = 4;
  static constexpr int kDemos = 16;
  static constexpr int kDemoPoints = 40;
};
#else
using TestCapacity = SbcCapacity;
#endif

template <class T>
using TestConfig = Config<T, TestCapacity>;
using TestDouble = TestConfig<double>;
using TestFloat = TestConfig<float>;

}  // namespace mf::test
