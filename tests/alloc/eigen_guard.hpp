// Include before any Eigen header in the allocation test binary.
#pragma once
#include "alloc_counter.hpp"
#define EIGEN_RUNTIME_NO_MALLOC 1
#define eigen_assert(x)                                   \
  do {                                                    \
    if (!static_cast<bool>(x)) mf::test::eigen_assert_failed(); \
  } while (false)
