// Small allocation-free numeric helpers shared by the core (no state, no OS).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "motionflow/portable_math.hpp"

namespace mf {

template <typename T>
constexpr T sqr(T v) noexcept {
  return v * v;
}

template <typename T>
inline bool all_finite(const T* v, int n) noexcept {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

template <typename T>
constexpr T clamp(T v, T lo, T hi) noexcept {
  return v < lo ? lo : (v > hi ? hi : v);
}

/// Softmax of logits[0..n) into out, computed stably (max subtracted). Returns log-sum-exp.
/// Non-finite logits equal to -inf get weight 0; if all are -inf the result is uniform.
template <typename T>
inline T softmax(const T* logits, int n, T* out) noexcept {
  T m = -std::numeric_limits<T>::infinity();
  for (int i = 0; i < n; ++i)
    if (logits[i] > m) m = logits[i];
  if (!(m > -std::numeric_limits<T>::infinity())) {
    for (int i = 0; i < n; ++i) out[i] = T(1) / static_cast<T>(n);
    return m;
  }
  // logits - m <= 0: the kernels' exp (portable_exp's bits above -708, 0 below), vectorised.
  for (int i = 0; i < n; ++i) out[i] = portable_exp_kernel(logits[i] - m);
  T s = 0;
  for (int i = 0; i < n; ++i) s += out[i];
  for (int i = 0; i < n; ++i) out[i] /= s;
  return m + portable_log(s);
}

/// Index of the largest element (first on ties); -1 for n <= 0.
template <typename T>
inline int argmax(const T* v, int n) noexcept {
  int best = n > 0 ? 0 : -1;
  for (int i = 1; i < n; ++i)
    if (v[i] > v[best]) best = i;
  return best;
}

/// Packed lower-triangular storage (row-major): element (i, j), j <= i, at i(i+1)/2 + j.
constexpr int packed_index(int i, int j) noexcept { return i * (i + 1) / 2 + j; }
constexpr int packed_size(int n) noexcept { return n * (n + 1) / 2; }

/// In-place Cholesky factorisation A = L L^T of a symmetric positive definite n x n matrix held
/// as its packed lower triangle (row-major). False (A partly overwritten) if a pivot is not
/// positive and finite. n^3 / 6 multiply-adds, n square roots.
template <typename T>
inline bool cholesky_packed(T* a, int n) noexcept {
  for (int i = 0; i < n; ++i) {
    T* ri = a + packed_index(i, 0);
    for (int j = 0; j <= i; ++j) {
      const T* rj = a + packed_index(j, 0);
      T s = ri[j];
      for (int k = 0; k < j; ++k) s -= ri[k] * rj[k];
      if (j < i) {
        ri[j] = s / rj[j];
      } else {
        if (!(s > T(0)) || !std::isfinite(s)) return false;
        ri[i] = std::sqrt(s);
      }
    }
  }
  return true;
}

/// Solves (L L^T) x = b in place (b becomes x) with a packed lower factor. n^2 multiply-adds.
template <typename T>
inline void cholesky_solve_packed(const T* l, int n, T* b) noexcept {
  for (int i = 0; i < n; ++i) {
    const T* ri = l + packed_index(i, 0);
    T s = b[i];
    for (int k = 0; k < i; ++k) s -= ri[k] * b[k];
    b[i] = s / ri[i];
  }
  for (int i = n - 1; i >= 0; --i) {
    T s = b[i];
    for (int k = i + 1; k < n; ++k) s -= l[packed_index(k, i)] * b[k];
    b[i] = s / l[packed_index(i, i)];
  }
}

}  // namespace mf
