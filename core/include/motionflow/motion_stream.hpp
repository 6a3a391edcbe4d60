// Turning timestamped hand samples into the model's uniform grid of (position, velocity).
//
// GridResampler: linear interpolation in t onto t0 + g * dt (t0 = first sample's time). The
//   trainer resamples every demonstration with this same class, so training and run time see
//   identical grid samples for identical input.
// VelocityFir: the one velocity estimator of the project, a fixed FIR filter over the last W
//   grid positions (weights computed by the trainer from a GP derivative, stored in the model;
//   row n-1 of the table is used while only n < W positions exist).
// No allocation; O(D) per interpolated sample and O(W D) per velocity.
#pragma once

#include <cmath>
#include <cstdint>

#include "motionflow/math.hpp"

namespace mf {

template <typename T, int D>
class GridResampler {
 public:
  /// Tolerance (fraction of dt) under which a sample time counts as lying on a grid time.
  static constexpr double kGridTolerance = 1e-6;
  /// pending() returns UINT64_MAX from this grid index on (2^63: every value below converts exactly).
  static constexpr double kSaturate = 9223372036854775808.0;

  void reset(double dt) noexcept {
    dt_ = dt;
    have_ = false;
    next_ = 0;
  }
  bool started() const noexcept { return have_; }
  double last_time() const noexcept { return t_prev_; }

  /// Number of grid samples that push(t, .) would emit, without changing state.
  std::uint64_t pending(double t) const noexcept {
    if (!have_) return 1;
    const double k = std::floor((t - t0_) / dt_ + kGridTolerance);
    if (!(k >= static_cast<double>(next_))) return 0;
    if (!(k < kSaturate)) return ~std::uint64_t(0);  // far beyond any capacity (no out-of-range cast)
    return static_cast<std::uint64_t>(k) - next_ + 1;
  }

  /// Feeds one sample (t strictly after the previous one; the caller validates). Calls
  /// emit(const T* x_grid) once per grid time in (t_prev, t].
  template <class Emit>
  void push(double t, const T* x, Emit&& emit) noexcept {
    if (!have_) {
      have_ = true;
      t0_ = t;
      t_prev_ = t;
      for (int c = 0; c < D; ++c) x_prev_[c] = x[c];
      next_ = 1;
      emit(x_prev_);
      return;
    }
    const std::uint64_t n = pending(t);
    const double span = t - t_prev_;
    for (std::uint64_t i = 0; i < n; ++i) {
      const double tg = t0_ + static_cast<double>(next_) * dt_;
      double f = (tg - t_prev_) / span;
      f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
      T xg[D];
      for (int c = 0; c < D; ++c) xg[c] = x_prev_[c] + static_cast<T>(f) * (x[c] - x_prev_[c]);
      ++next_;
      emit(static_cast<const T*>(xg));
    }
    t_prev_ = t;
    for (int c = 0; c < D; ++c) x_prev_[c] = x[c];
  }

 private:
  double dt_ = 0.1;
  double t0_ = 0.0;
  double t_prev_ = 0.0;
  bool have_ = false;
  std::uint64_t next_ = 0;
  T x_prev_[D] = {};
};

/// Velocity from the last n <= W grid positions with the FIR table fir (W x W, row n-1 holds n
/// weights, newest position first; the weights of a row sum to zero, so the estimate does not
/// depend on the coordinate origin). `hist` is a ring of W positions whose newest entry is at
/// index `newest`. O(n D).
template <typename T, int D>
inline void fir_velocity(const T* fir, int W, const T (*hist)[D], int newest, int n, T* v) noexcept {
  for (int c = 0; c < D; ++c) v[c] = T(0);
  if (n <= 0) return;
  const T* w = fir + (n - 1) * W;
  for (int j = 0; j < n; ++j) {
    const int idx = (newest - j + W) % W;
    for (int c = 0; c < D; ++c) v[c] += w[j] * hist[idx][c];
  }
}

}  // namespace mf
