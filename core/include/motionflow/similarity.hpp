// Motion-flow similarity (paper eqs. metric / metric_k) and the motion descriptor.
//
//   d(xi_i; xi_j) = 1/L sum_t [ dcos(v_{i,t}, mean_j(x_{i,t})) + var_j(x_{i,t}) ]
//   dcos(a, b)    = 1 - a.b / max(|a||b|, eps^2)   (a (near-)zero velocity counts as 1)
//   p_k           proportional to exp(-d_k^2)       (softmax, computed stably)
//
// All functions are allocation-free; costs are stated per function.
#pragma once

#include <cmath>

#include "motionflow/gp.hpp"
#include "motionflow/math.hpp"

namespace mf {

/// Cosine distance with the zero-velocity guard; result in [0, 2]. O(D).
template <typename T, int D>
inline T dcos(const T* a, const T* b, T eps) noexcept {
  T ab = T(0), aa = T(0), bb = T(0);
  for (int c = 0; c < D; ++c) {
    ab += a[c] * b[c];
    aa += a[c] * a[c];
    bb += b[c] * b[c];
  }
  T den = std::sqrt(aa) * std::sqrt(bb);
  const T floor = eps * eps;
  if (!(den > floor)) den = floor;
  const T c = ab / den;
  if (!std::isfinite(c)) return T(1);  // an overflowing mean (a hostile model) is uninformative, like a zero velocity
  return clamp(T(1) - c, T(0), T(2));
}

/// One sample's term of d: dcos(v, mean(x)) + var(x). Cost: one gp_predict.
template <typename T, int D>
inline T flow_term(const GpView<T, D>& g, const T* x, const T* v, T eps, T* scratch) noexcept {
  T mean[D];
  T var;
  gp_predict(g, x, mean, &var, scratch);
  return dcos<T, D>(v, mean, eps) + var;
}

/// Batch similarity d(xi; g) over n samples (x: n x D, v: n x D). Cost: n gp_predict calls.
template <typename T, int D>
inline T flow_similarity(const GpView<T, D>& g, const T* x, const T* v, int n, T eps, T* scratch) noexcept {
  if (n <= 0) return T(0);
  T s = T(0);
  for (int t = 0; t < n; ++t) s += flow_term(g, x + t * D, v + t * D, eps, scratch);
  return s / static_cast<T>(n);
}

/// Descriptor p (softmax of -d_k^2) from distances d[0..k); p may alias nothing in d. O(k).
/// The same weights serve the final-pose estimate over training demos (method.md).
template <typename T>
inline void flow_descriptor(const T* d, int k, T* p) noexcept {
  for (int i = 0; i < k; ++i) p[i] = -d[i] * d[i];
  softmax(p, k, p);  // in place is safe: every logit is read before it is overwritten
}

}  // namespace mf
