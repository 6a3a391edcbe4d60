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
// whole blocks of 8 lanes:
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
// padding columns give z = 0.
//
// gp_predict computes in Lanes (lanes.hpp) of one vector register (AVX: 8 floats or 4 doubles;
// SSE2, NEON: 4 or 2; one value where there are no vector registers, as on the Cortex-M7). The
// kernel vector and the mean are one pass over the points. The forward substitution z = L^-1 k
// goes by octets of columns 8o .. 8o + 7 (the quads 2o and 2o + 1): the first quad's 4 z in
// scalars, its update of rows 8o + 4 .. 8o + 7, the second quad's z, then k_i -= L(i, 8o) z_8o,
// ..., L(i, 8o + 7) z_8o+7 for every row i below, in that order. No reduction, so no
// reassociation: every k_i sees the same subtractions in the same order as the row-by-row form,
// and |z|^2, hence var, has the same bits as a serial forward substitution (without multiply-add
// contraction). The mean's n D multiply-adds are summed in 8 lanes, then the lanes in a fixed
// tree: deterministic on every target, within (n + 1) eps sum_i |k_i alpha_i| of the exact sum.
// Neither depends on the lanes the target computes in.
//
// Cost of gp_predict (np = gp_padded(n)): np exponentials (portable_exp_lanes), np (2D + 1) +
// np (np + 8) / 2 multiply-adds (padding rows add about 4 np), np divisions; no allocation;
// `scratch` must hold gp_scratch_size(capacity) values. Reads only. Instructions of one update
// of the bundled model's 44 GPs per target: docs/architecture.md "Vectorised kernels".
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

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
// kVec<T>, the lanes the kernels compute at once (lanes.hpp): one vector register of T (AVX: 8
// floats or 4 doubles; SSE2 and NEON: 4 or 2), at most a block of kGpLanes; one value at a time
// where the target has no vector registers (the Cortex-M7's FPU: wider lanes would be split into
// scalars spilled to the stack). MF_GP_UNROLL: a loop over the vectors of a block unrolled, so
// its accumulators stay in registers (GCC keeps a rolled loop's indexed accumulators on the
// stack) and neighbouring loads pair (aarch64 ldp).
#if defined(__AVX__)
constexpr int kVecBytes = 32;
#elif defined(__SSE2__) || defined(__ARM_NEON) || defined(__ALTIVEC__)
constexpr int kVecBytes = 16;
#else
constexpr int kVecBytes = 0;
#endif
#if defined(__GNUC__) && !defined(__clang__) && (defined(__SSE2__) || defined(__ARM_NEON) || defined(__ALTIVEC__))
#define MF_GP_UNROLL _Pragma("GCC unroll 8")
#else
#define MF_GP_UNROLL
#endif
template <typename T>
constexpr int kVec = kVecBytes / static_cast<int>(sizeof(T)) > 1 ? kVecBytes / static_cast<int>(sizeof(T)) : 1;
static_assert(kVec<float> <= kGpLanes, "a vector register holds at most one block");

// 0, 1, .., kGpLanes - 1: a block's lane numbers.
template <typename T>
inline constexpr T kIota[kGpLanes] = {T(0), T(1), T(2), T(3), T(4), T(5), T(6), T(7)};

// k(x, X_i) for the kVec points i0 .. i0 + kVec - 1 (the file comment's kernel). O(D kVec) and kVec
// exponentials.
template <typename V, typename T, int D>
MF_PORTABLE_INLINE V kernel_lanes(const GpView<T, D>& g, const T (&xq)[D], int i0) noexcept {
  V d2 = lanes_splat<V>(T(0));
  for (int c = 0; c < D; ++c) {
    const V dx = xq[c] - lanes_load<V>(g.X + c * g.ld + i0);
    d2 = d2 + dx * dx;
  }
  return g.sf2 * portable_exp_lanes<T, kVec<T>>(-d2 * g.inv_two_l2);
}

// The four z of the quad at column j from k[j .. j + 3] (already reduced by every earlier
// column), its 6 entries below the diagonal t and the diagonal; adds their squares to q in row
// order. O(1): 4 divisions.
template <typename T>
MF_PORTABLE_INLINE void solve_quad(const T* k, const T* t, const T* diag, T* z, T& q) noexcept {
  z[0] = k[0] / diag[0];
  z[1] = (k[1] - t[0] * z[0]) / diag[1];
  z[2] = ((k[2] - t[1] * z[0]) - t[2] * z[1]) / diag[2];
  z[3] = (((k[3] - t[3] * z[0]) - t[4] * z[1]) - t[5] * z[2]) / diag[3];
  q += z[0] * z[0];  // padding columns give z = 0 and add nothing
  q += z[1] * z[1];
  q += z[2] * z[2];
  q += z[3] * z[3];
}

// The rows below an octet of columns (the stored quads 2o and 2o + 1: columns a + m la and b + m lb,
// m < 4), n rows, a multiple of kGpLanes: k[i] = ((k[i] - a[i] z0) - ...) - b[i + 3 lb] z7, the
// subtractions in column order, as the two quads one after the other. No overlap.
template <typename V, typename T>
MF_PORTABLE_INLINE void update_octet(T* __restrict k, const T* __restrict a, int la, const T* __restrict b, int lb,
                                     const V (&zv)[8], int n) noexcept {
  const T *a1 = a + la, *a2 = a + 2 * la, *a3 = a + 3 * la, *b1 = b + lb, *b2 = b + 2 * lb, *b3 = b + 3 * lb;
  if constexpr (kVec<T> == 1) {
    // One value at a time (no vector registers): a quad's 4 columns over the rows, then the
    // other's; 8 column pointers would not fit the Cortex-M7's registers. The same operations
    // per row in the same order (k holds the first quad's result exactly in T).
    for (int i = 0; i < n; ++i) k[i] = (((k[i] - a[i] * zv[0]) - a1[i] * zv[1]) - a2[i] * zv[2]) - a3[i] * zv[3];
    for (int i = 0; i < n; ++i) k[i] = (((k[i] - b[i] * zv[4]) - b1[i] * zv[5]) - b2[i] * zv[6]) - b3[i] * zv[7];
  } else {
    for (int b0 = 0; b0 < n; b0 += kGpLanes) {
      MF_GP_UNROLL
      for (int i = b0; i < b0 + kGpLanes; i += kVec<T>) {
        V kv = lanes_load<V>(k + i);
        kv = kv - lanes_load<V>(a + i) * zv[0];
        kv = kv - lanes_load<V>(a1 + i) * zv[1];
        kv = kv - lanes_load<V>(a2 + i) * zv[2];
        kv = kv - lanes_load<V>(a3 + i) * zv[3];
        kv = kv - lanes_load<V>(b + i) * zv[4];
        kv = kv - lanes_load<V>(b1 + i) * zv[5];
        kv = kv - lanes_load<V>(b2 + i) * zv[6];
        kv = kv - lanes_load<V>(b3 + i) * zv[7];
        lanes_store(k + i, kv);
      }
    }
  }
}
}  // namespace gp_detail

/// Kernel vector k(x, X) into k[0..gp_padded(n)), 0 beyond n.
template <typename T, int D>
inline void gp_kernel_vector(const GpView<T, D>& g, const T* x, T* __restrict k) noexcept {
  using V = Lanes<T, gp_detail::kVec<T>>;
  const int np = gp_padded(g.n);
  T xq[D];
  for (int c = 0; c < D; ++c) xq[c] = x[c];
  for (int i = 0; i < np; i += gp_detail::kVec<T>) lanes_store(k + i, gp_detail::kernel_lanes<V>(g, xq, i));
  for (int i = g.n; i < np; ++i) k[i] = T(0);
}

/// Predictive mean (D values) and variance at x. `scratch` holds >= gp_scratch_size(capacity)
/// values.
template <typename T, int D>
inline void gp_predict(const GpView<T, D>& view, const T* x, T* mean, T* var, T* scratch) noexcept {
  constexpr int W = gp_detail::kVec<T>, S = kGpLanes / W;
  using V = Lanes<T, W>;
  const GpView<T, D> g = view;  // a local copy: the stores to k cannot alias it, so nothing is reloaded
  T* __restrict k = scratch;
  const int n = g.n, np = gp_padded(n), ld = g.ld;
  T xq[D];
  for (int c = 0; c < D; ++c) xq[c] = x[c];
  // The kernel vector and the mean in one pass (each block of kernel values used while it is in
  // registers), lane l of a block of kGpLanes summed in acc[c][l / W] lane l % W. Padding points
  // give a finite k times alpha = 0: +0 in every lane, as a zeroed k would; k is zeroed there
  // afterwards for the substitution. One value at a time (W = 1), gp_kernel_vector first, then
  // the mean of each coordinate over it: the 8 accumulators of one coordinate fit in registers,
  // the 8 D of one pass would not.
  V acc[D][S];
  for (int c = 0; c < D; ++c)
    for (int s = 0; s < S; ++s) acc[c][s] = lanes_splat<V>(T(0));
  if constexpr (W == 1) {
    gp_kernel_vector(g, xq, k);
    for (int c = 0; c < D; ++c) {
      const T* a = g.alpha + c * ld;
      for (int b = 0; b < np; b += kGpLanes)
        for (int l = 0; l < kGpLanes; ++l) acc[c][l] += k[b + l] * a[b + l];
    }
  } else {
    for (int b = 0; b < np; b += kGpLanes) {
      MF_GP_UNROLL
      for (int s = 0; s < S; ++s) {
        const V kv = gp_detail::kernel_lanes<V>(g, xq, b + s * W);
        lanes_store(k + b + s * W, kv);
        for (int c = 0; c < D; ++c) acc[c][s] = acc[c][s] + kv * lanes_load<V>(g.alpha + c * ld + b + s * W);
      }
    }
    if (n < np) {  // the last block's padding lanes zeroed by a mask (no call to memset)
      using U = Lanes<std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>, W>;
      const T valid = static_cast<T>(n - (np - kGpLanes));
      for (int s = 0; s < S; ++s) {
        T* kb = k + np - kGpLanes + s * W;
        const U keep = lanes_less_mask<U>(lanes_load<V>(gp_detail::kIota<T> + s * W), valid);
        lanes_store(kb, lanes_bits<V>(lanes_bits<U>(lanes_load<V>(kb)) & keep));
      }
    }
  }
  for (int c = 0; c < D; ++c) {
    T a[kGpLanes];
    for (int s = 0; s < S; ++s) lanes_store(a + s * W, acc[c][s]);
    mean[c] = ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
  }
  // Forward substitution by octets of columns j .. j + 7, the stored quads 2o (rows from j) and
  // 2o + 1 (rows from j + 8): the first quad's z, its update of rows j + 4 .. j + 7, the second
  // quad's z, then both quads' update of the rows below, in column order (file comment).
  T q = T(0);
  const T *col = g.quads, *t = g.tri, *dg = g.diag;
  T* kj = k;
  for (int j = 0, la = ld; j < n; j += 8, la -= 8, t += 12, dg += 8, kj += 8) {
    const int lb = la - 8;  // rows stored for the two quads' columns: la from row j, lb from j + 8
    T z[8];
    V zv[8];
    gp_detail::solve_quad(kj, t, dg, z, q);
    if (j + 4 >= n) break;  // the last octet holds no second quad: nothing below it either
    // Rows j + 4 .. j + 7 by the first quad's columns, stored from row j. With 8 lanes the whole
    // block: rows j .. j + 3 are 0 there, and k's rows j .. j + 3 are used up.
    for (int m = 0; m < 4; ++m) zv[m] = lanes_splat<V>(z[m]);
    for (int s = W < kGpLanes ? 4 / W : 0; s < S; ++s) {
      V kv = lanes_load<V>(kj + s * W);
      for (int m = 0; m < 4; ++m) kv = kv - lanes_load<V>(col + m * la + s * W) * zv[m];
      lanes_store(kj + s * W, kv);
    }
    gp_detail::solve_quad(kj + 4, t + 6, dg + 4, z + 4, q);
    for (int m = 4; m < 8; ++m) zv[m] = lanes_splat<V>(z[m]);
    const T* cb = col + 4 * la;
    gp_detail::update_octet(kj + 8, col + 8, la, cb, lb, zv, np - j - 8);
    col = cb + 4 * lb;
  }
  // A non-finite mean or q (a validated but extreme model) makes the check's sum NaN.
  T check = q * T(0);
  for (int c = 0; c < D; ++c) check += mean[c] * T(0);
  if (!(check == T(0))) {
    for (int c = 0; c < D; ++c) mean[c] = T(0);
    *var = g.sf2;
    return;
  }
  *var = clamp(g.sf2 - q, T(0), g.sf2);
}

}  // namespace mf
