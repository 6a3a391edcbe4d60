// Heap-allocation counting for the no-allocation tests. alloc_counter.cpp interposes malloc,
// calloc, realloc, free, posix_memalign, aligned_alloc, memalign, valloc and every operator new /
// delete; it is linked only into the allocation test binaries (never together with ASan or valgrind).
//
// Eigen's own check: this binary defines EIGEN_RUNTIME_NO_MALLOC and an eigen_assert that counts
// failures instead of aborting (and is active regardless of NDEBUG), so a dynamic Eigen
// allocation inside a guarded region is seen twice: by the interposer and by Eigen.
#pragma once

#include <cstddef>

namespace mf::test {
struct AllocStats {
  std::size_t allocations = 0;
  std::size_t frees = 0;
  std::size_t eigen_assert_failures = 0;
};
/// Starts counting (and forbids Eigen allocations); returns nothing.
void alloc_guard_begin();
/// Stops counting and returns what happened since alloc_guard_begin().
AllocStats alloc_guard_end();
/// Called by the eigen_assert of this binary.
void eigen_assert_failed();

/// Counts the allocations of the calling thread only, from construction to stop(): for code
/// whose libraries run threads of their own (Cyclone DDS's receive and delivery threads).
/// Leaves Eigen's check alone; not to be nested.
class ThreadAllocCount {
 public:
  ThreadAllocCount();
  ~ThreadAllocCount();
  std::size_t stop();
};
}  // namespace mf::test
