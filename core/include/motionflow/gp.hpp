// Gaussian-process flow model over precomputed data: predictive mean and variance of the
// velocity at a query position.
//
// Kernel k(x, x') = sf2 * exp(-|x - x'|^2 / (2 l^2)); D outputs share the kernel, so one
// Cholesky factor serves all outputs.  Stored per model (by the trainer):
//   X      n x D training inputs (row-major)
//   alpha  n x D, alpha = (K + sw2 I)^-1 Y
//   L      lower Cholesky factor of K + sw2 I, packed row-major (row i at i(i+1)/2)
// mean(x) = k(x, X) alpha;   var(x) = sf2 - |L^-1 k(x, X)|^2, clamped to [0, sf2].
// Always finite: should a (validated but extreme) model overflow, the prediction is the
// uninformative one (mean 0, variance sf2).
//
// Cost of gp_predict: n exponentials, n*(2D + 1) + n^2 multiply-adds and n divisions; no
// allocation; `scratch` must hold n values (capacity of the model). Reads only.
#pragma once

#include <cmath>

#include "motionflow/math.hpp"
#include "motionflow/portable_math.hpp"

namespace mf {

template <typename T, int D>
struct GpView {
  int n = 0;              ///< training points used (<= capacity)
  T inv_two_l2 = T(0);    ///< 1 / (2 l^2)
  T sf2 = T(1);           ///< signal variance
  const T* X = nullptr;      ///< n x D
  const T* alpha = nullptr;  ///< n x D
  const T* L = nullptr;      ///< packed lower-triangular n x n
};

/// Kernel vector k(x, X) into k[0..n).
template <typename T, int D>
inline void gp_kernel_vector(const GpView<T, D>& g, const T* x, T* k) noexcept {
  for (int i = 0; i < g.n; ++i) {
    const T* xi = g.X + i * D;
    T d2 = T(0);
    for (int c = 0; c < D; ++c) d2 += sqr(x[c] - xi[c]);
    k[i] = g.sf2 * portable_exp(-d2 * g.inv_two_l2);
  }
}

/// Predictive mean (D values) and variance at x. `scratch` holds >= n values.
template <typename T, int D>
inline void gp_predict(const GpView<T, D>& g, const T* x, T* mean, T* var, T* scratch) noexcept {
  T* k = scratch;
  gp_kernel_vector(g, x, k);
  for (int c = 0; c < D; ++c) mean[c] = T(0);
  for (int i = 0; i < g.n; ++i)
    for (int c = 0; c < D; ++c) mean[c] += k[i] * g.alpha[i * D + c];
  // Forward substitution in place: z = L^-1 k; accumulate |z|^2.
  T q = T(0);
  for (int i = 0; i < g.n; ++i) {
    const T* row = g.L + packed_index(i, 0);
    T s = k[i];
    for (int j = 0; j < i; ++j) s -= row[j] * k[j];
    const T z = s / row[i];
    k[i] = z;
    q += z * z;
  }
  bool finite = std::isfinite(q);
  for (int c = 0; c < D; ++c) finite = finite && std::isfinite(mean[c]);
  if (!finite) {
    for (int c = 0; c < D; ++c) mean[c] = T(0);
    *var = g.sf2;
    return;
  }
  *var = clamp(g.sf2 - q, T(0), g.sf2);
}

}  // namespace mf
