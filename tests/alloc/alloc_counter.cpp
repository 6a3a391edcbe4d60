#include "eigen_guard.hpp"

#include <Eigen/Core>
#include <atomic>
#include <cstdlib>
#include <malloc.h>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<bool> g_counting{false};
std::atomic<std::size_t> g_allocs{0}, g_frees{0}, g_eigen{0};
thread_local bool t_counting = false;
thread_local std::size_t t_allocs = 0;
inline void count_alloc() {
  if (t_counting) ++t_allocs;
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
inline void count_free(void* p) {
  if (p && g_counting.load(std::memory_order_relaxed)) g_frees.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace mf::test {
void alloc_guard_begin() {
  g_allocs = 0;
  g_frees = 0;
  g_eigen = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
}
AllocStats alloc_guard_end() {
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return AllocStats{g_allocs.load(), g_frees.load(), g_eigen.load()};
}
void eigen_assert_failed() { g_eigen.fetch_add(1); }
ThreadAllocCount::ThreadAllocCount() {
  t_allocs = 0;
  t_counting = true;
}
ThreadAllocCount::~ThreadAllocCount() { t_counting = false; }
std::size_t ThreadAllocCount::stop() {
  t_counting = false;
  return t_allocs;
}
}  // namespace mf::test

extern "C" {
void* malloc(std::size_t n) {
  count_alloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count_alloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count_alloc();
  return __libc_realloc(p, n);
}
void free(void* p) {
  count_free(p);
  __libc_free(p);
}
void* memalign(std::size_t a, std::size_t n) {
  count_alloc();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count_alloc();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count_alloc();
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  count_alloc();
  return __libc_memalign(4096, n);
}
}

void* operator new(std::size_t n) {
  count_alloc();
  void* p = __libc_malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  count_alloc();
  return __libc_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a) {
  count_alloc();
  void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept {
  count_free(p);
  __libc_free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
void operator delete(void* p, std::align_val_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { operator delete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { operator delete(p); }
