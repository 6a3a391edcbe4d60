// Gaussian-process flow model over precomputed data: predictive mean and variance of the
// velocity at a query position.
//
// Kernel k(x, x') = sf2 * exp(-|x - x'|^2 / (2 l^2)); D outputs share the kernel, so one
// Cholesky factor serves all outputs.  Stored per model (by the trainer):
//   X      n training inputs
//   alpha  n x D, alpha = (K + sw2 I)^-1 Y
//   L      lower Cholesky factor of K + sw2 I
// mean(x) = k(x, X) alpha;   var(x) = sf2 - |L^-1 k(x, X)|^2, clamped to [0, sf2].
// Always finite: should a (validated but extreme) model overflow, the prediction is the
// uninformative one (mean 0, variance sf2).
//
// Layout (the model file's GP block, gp_block_size; written by gp_write_block): every array is
// padded to ld = gp_padded(capacity), a multiple of kGpLanes = 8 scalars, so every loop runs over
// whole blocks of 8 lanes, which GCC vectorises at -O3 without -ffast-math (SSE2 / AVX2, NEON):
//   X      D rows of ld (structure of arrays: all x, then all y, ...)
//   alpha  D rows of ld
//   diag   ld values L(j, j)
//   tri    for each quad of columns 4p .. 4p + 3 (ld / 4 of them), its 6 entries below the
//          diagonal inside the quad: L(4p+1, 4p), L(4p+2, 4p), L(4p+2, 4p+1), L(4p+3, 4p),
//          L(4p+3, 4p+1), L(4p+3, 4p+2)
//   quads  for each quad, rows r0 = gp_quad_start(p) .. ld - 1 of column 4p, then of 4p + 1,
//          4p + 2, 4p + 3; entries at rows <= 4p + 3 are 0.
// Padding (points n .. ld - 1) is what gp_write_block writes: X, alpha and every factor entry 0,
// the diagonal 1; gp_padding_ok checks it (the model loader does), so padding rows stay 0 and
// padding columns give z = 0. The forward substitution z = L^-1 k is done by quads of columns
// (k_i -= L(i, 4p) z_4p, then L(i, 4p+1) z_4p+1, ..., for i > 4p + 3): no reduction, so no
// reassociation, and every k_i sees the same subtractions in the same order as the row-by-row
// form: |z|^2, hence var, has the same bits as a serial forward substitution (without
// multiply-add contraction). The mean's n D multiply-adds are summed in 8 lanes, then the lanes in
// a fixed tree: deterministic on every target, within (n + 1) eps sum_i |k_i alpha_i| of the exact
// sum.
//
// Cost of gp_predict (np = gp_padded(n)): np exponentials (portable_exp_kernel), np (2D + 1) +
// np (np + 8) / 2 multiply-adds (padding rows add about 4 np), np divisions; no allocation;
// `scratch` must hold gp_scratch_size(capacity) values. Reads only.
#pragma once

#include <cmath>
#include <cstddef>

#include "motionflow/math.hpp"
#include "motionflow/portable_math.hpp"

namespace mf {

/// Lanes of the GP kernels' blocks: one AVX2 float vector, two AVX2 double / NEON float vectors.
constexpr int kGpLanes = 8;
/// n rounded up to whole blocks of kGpLanes.
constexpr int gp_padded(int n) noexcept { return (n + kGpLanes - 1) / kGpLanes * kGpLanes; }
/// Scratch gp_predict needs for a GP of capacity n.
constexpr int gp_scratch_size(int n) noexcept { return gp_padded(n); }
/// First stored row of the quad of columns 4p .. 4p + 3: 4p + 4 rounded down to a block.
constexpr int gp_quad_start(int p) noexcept { return (4 * p + 4) / kGpLanes * kGpLanes; }
/// Scalars of the quads array of capacity n.
constexpr std::size_t gp_quads_size(int n) noexcept {
  std::size_t s = 0;
  for (int p = 0; p < gp_padded(n) / 4; ++p) s += 4 * static_cast<std::size_t>(gp_padded(n) - gp_quad_start(p));
  return s;
}
/// Scalars in one GP block of capacity n with D outputs (the layout above).
constexpr std::size_t gp_block_size(int n, int d) noexcept {
  const auto ld = static_cast<std::size_t>(gp_padded(n));
  return 2 * static_cast<std::size_t>(d) * ld + ld + 6 * (ld / 4) + gp_quads_size(n);
}

template <typename T, int D>
struct GpView {
  int n = 0;              ///< training points used (<= capacity)
  int ld = 0;             ///< padded capacity gp_padded(capacity): the arrays' row length
  T inv_two_l2 = T(0);    ///< 1 / (2 l^2)
  T sf2 = T(1);           ///< signal variance
  const T* X = nullptr;      ///< D x ld
  const T* alpha = nullptr;  ///< D x ld
  const T* diag = nullptr;   ///< ld: L(j, j)
  const T* tri = nullptr;    ///< 6 per quad of columns (file comment)
  const T* quads = nullptr;  ///< the quads' columns below them (file comment)
};

/// Coordinate c of training point i (i < n): X is stored as structure of arrays. O(1).
template <typename T, int D>
T gp_point(const GpView<T, D>& g, int i, int c) noexcept {
  return g.X[c * g.ld + i];
}

/// The view of a GP block of capacity cap holding n points (n <= cap; no checks: the model
/// loader validates the block first).
template <typename T, int D>
GpView<T, D> gp_bind_block(const T* block, int n, int cap, T inv_two_l2, T sf2) noexcept {
  GpView<T, D> g;
  g.n = n;
  g.ld = gp_padded(cap);
  g.inv_two_l2 = inv_two_l2;
  g.sf2 = sf2;
  g.X = block;
  g.alpha = block + D * g.ld;
  g.diag = block + 2 * D * g.ld;
  g.tri = g.diag + g.ld;
  g.quads = g.tri + 6 * (g.ld / 4);
  return g;
}

/// Writes a GP block of capacity cap (gp_block_size(cap, D) scalars into out) from n <= cap
/// points: X(i, c), alpha(i, c) and the lower factor L(i, j), j <= i, are callables. Padding:
/// X and alpha 0, diag 1, every other entry 0. O(cap^2), no allocation.
template <typename T, int D, class FX, class FA, class FL>
void gp_write_block(int n, int cap, FX X, FA alpha, FL L, T* out) noexcept {
  const int ld = gp_padded(cap);
  for (std::size_t i = 0; i < gp_block_size(cap, D); ++i) out[i] = T(0);
  for (int c = 0; c < D; ++c)
    for (int i = 0; i < n; ++i) {
      out[c * ld + i] = static_cast<T>(X(i, c));
      out[(D + c) * ld + i] = static_cast<T>(alpha(i, c));
    }
  T* diag = out + 2 * D * ld;
  T* tri = diag + ld;
  T* col = tri + 6 * (ld / 4);
  const auto at = [&](int i, int j) { return i < n && j < n ? static_cast<T>(L(i, j)) : T(0); };
  for (int j = 0; j < ld; ++j) diag[j] = j < n ? static_cast<T>(L(j, j)) : T(1);
  for (int p = 0; p < ld / 4; ++p) {
    const int j = 4 * p, r0 = gp_quad_start(p), len = ld - r0;
    T* t = tri + 6 * p;
    t[0] = at(j + 1, j);
    t[1] = at(j + 2, j);
    t[2] = at(j + 2, j + 1);
    t[3] = at(j + 3, j);
    t[4] = at(j + 3, j + 1);
    t[5] = at(j + 3, j + 2);
    for (int c = 0; c < 4; ++c)
      for (int i = j + 4; i < ld; ++i) col[c * len + i - r0] = at(i, j + c);
    col += 4 * len;
  }
}

/// True if the padding of a block (points g.n .. ld - 1) and every structural zero (entries at
/// or above a quad's diagonal) are what gp_write_block writes: the condition under which
/// gp_predict never reads padding into a result. O(block size).
template <typename T, int D>
bool gp_padding_ok(const GpView<T, D>& g) noexcept {
  const int n = g.n, ld = g.ld;
  for (int c = 0; c < D; ++c)
    for (int i = n; i < ld; ++i)
      if (g.X[c * ld + i] != T(0) || g.alpha[c * ld + i] != T(0)) return false;
  for (int j = n; j < ld; ++j)
    if (g.diag[j] != T(1)) return false;
  static constexpr int kRow[6] = {1, 2, 2, 3, 3, 3};  // row in the quad of each tri entry
  const T* col = g.quads;
  for (int p = 0; p < ld / 4; ++p) {
    const int j = 4 * p, r0 = gp_quad_start(p), len = ld - r0;
    for (int e = 0; e < 6; ++e)
      if (j + kRow[e] >= n && g.tri[6 * p + e] != T(0)) return false;
    for (int c = 0; c < 4; ++c)
      for (int i = r0; i < ld; ++i)
        if ((i < j + 4 || i >= n || j + c >= n) && col[c * len + i - r0] != T(0)) return false;
    col += 4 * len;
  }
  return true;
}

/// Entry L(i, j) (j <= i < n) of a bound block's factor. O(j): for tests and tools, not
/// for hot loops.
template <typename T, int D>
T gp_factor_entry(const GpView<T, D>& g, int i, int j) noexcept {
  if (i == j) return g.diag[i];
  const int p = j / 4;
  if (i < 4 * p + 4) {  // inside the quad
    static constexpr int kAt[4][4] = {{-1, -1, -1, -1}, {0, -1, -1, -1}, {1, 2, -1, -1}, {3, 4, 5, -1}};
    return g.tri[6 * p + kAt[i - 4 * p][j - 4 * p]];
  }
  const T* col = g.quads;
  for (int q = 0; q < p; ++q) col += 4 * (g.ld - gp_quad_start(q));
  const int r0 = gp_quad_start(p);
  return col[(j % 4) * (g.ld - r0) + i - r0];
}

namespace gp_detail {
// k[i] = (((k[i] - a[i] z0) - b[i] z1) - c[i] z2) - d[i] z3 for i < n, n a multiple of
// kGpLanes; the arrays do not overlap.
template <typename T>
MF_PORTABLE_INLINE void update_quad(T* __restrict k, const T* __restrict a, const T* __restrict b, const T* __restrict c,
                                    const T* __restrict d, const T (&z)[4], int n) noexcept {
  for (int i = 0; i < n; i += kGpLanes)
    for (int l = 0; l < kGpLanes; ++l)
      k[i + l] = (((k[i + l] - a[i + l] * z[0]) - b[i + l] * z[1]) - c[i + l] * z[2]) - d[i + l] * z[3];
}
}  // namespace gp_detail

/// Kernel vector k(x, X) into k[0..gp_padded(n)), 0 beyond n.
template <typename T, int D>
inline void gp_kernel_vector(const GpView<T, D>& g, const T* x, T* __restrict k) noexcept {
  const int np = gp_padded(g.n);
  T xq[D];
  for (int c = 0; c < D; ++c) xq[c] = x[c];
  for (int i = 0; i < np; ++i) {
    T d2 = T(0);
    for (int c = 0; c < D; ++c) d2 += sqr(xq[c] - g.X[c * g.ld + i]);
    k[i] = g.sf2 * portable_exp_kernel(-d2 * g.inv_two_l2);
  }
  for (int i = g.n; i < np; ++i) k[i] = T(0);
}

/// Predictive mean (D values) and variance at x. `scratch` holds >= gp_scratch_size(capacity)
/// values.
template <typename T, int D>
inline void gp_predict(const GpView<T, D>& g, const T* x, T* mean, T* var, T* scratch) noexcept {
  T* k = scratch;
  gp_kernel_vector(g, x, k);
  const int n = g.n, np = gp_padded(n), ld = g.ld;
  for (int c = 0; c < D; ++c) {
    const T* a = g.alpha + c * ld;
    T acc[kGpLanes] = {};
    for (int b = 0; b < np; b += kGpLanes)
      for (int l = 0; l < kGpLanes; ++l) acc[l] += k[b + l] * a[b + l];
    mean[c] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  }
  // Forward substitution by quads of columns (file comment); |z|^2 accumulated in row order.
  T q = T(0);
  const T* col = g.quads;
  for (int j = 0; j < n; j += 4) {
    const int p = j / 4, r0 = gp_quad_start(p), len = ld - r0;
    const T* t = g.tri + 6 * p;
    T z[4];
    z[0] = k[j] / g.diag[j];
    z[1] = (k[j + 1] - t[0] * z[0]) / g.diag[j + 1];
    z[2] = ((k[j + 2] - t[1] * z[0]) - t[2] * z[1]) / g.diag[j + 2];
    z[3] = (((k[j + 3] - t[3] * z[0]) - t[4] * z[1]) - t[5] * z[2]) / g.diag[j + 3];
    q += z[0] * z[0];  // padding columns give z = 0 and add nothing
    q += z[1] * z[1];
    q += z[2] * z[2];
    q += z[3] * z[3];
    gp_detail::update_quad(k + r0, col, col + len, col + 2 * len, col + 3 * len, z, np - r0);
    col += 4 * len;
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
