// Streaming recognition: push one hand sample (time, position) at a time; read the motion
// descriptor p, the most likely cluster and a confidence.
//
// Each pushed sample is interpolated onto the model's time grid (GridResampler, as the trainer
// does); each grid sample gets a velocity from the model's FIR estimator and one term
// dcos(v, mean_k(x)) + var_k(x) per cluster. d_k is the mean of the terms of the last
// min(n, window) grid samples (a sliding window over a ring buffer of per-sample terms), so
// d_k equals the batch formula (paper eq. metric_k) over the same window. With track_demos the
// same is done for every training demo's GP (final-pose weights for the planner).
//
// Change of intention (the model's switch window r, trained; 0 off): while the newest r
// windowed samples alone favour another cluster than the whole window, a counter runs; after
// r / 2 such samples in a row the older samples are dropped (the window keeps the newest r) and
// the observed motion restarts at the first of them. A change is so followed within about
// 1.5 r grid samples of the new motion dominating the newest r, whatever the window's length.
// The observed motion (motion(): ObservedMotion, for the predictor) keeps the positions since the
// human's onset, the first grid sample at or above the model's rest speed; a pause longer than
// the model's motion pause starts a new one.
//
// Cost per grid sample: K gp_predict (O(K N^2)) + [track_demos] M gp_predict (O(M Nd^2)) + a
// window sum O((K + M) w) + the change rule O(K r) + O(D) for the motion track, independent of
// how long the stream has run. A push emits at most kWindow grid samples: a gap longer than that
// starts a new motion (see push()). Memory: sizeof(Recognizer<Cfg>), (K + M) L scalars plus
// small state; allocate it statically or as a member, not on a small stack. No allocation, no
// exceptions.
//
// Invalid samples (NaN/Inf time or position, time not after the previous one) return an error
// and leave the recognizer exactly as it was.
#pragma once

#include <cmath>
#include <cstdint>

#include "motionflow/config.hpp"
#include "motionflow/math.hpp"
#include "motionflow/model.hpp"
#include "motionflow/motion_stream.hpp"
#include "motionflow/observed_motion.hpp"
#include "motionflow/similarity.hpp"
#include "motionflow/status.hpp"

namespace mf {

enum class RestGate : std::uint8_t { kModel = 0, kOff = 1, kOn = 2 };

struct RecognizerOptions {
  bool track_demos = true;  ///< also track per-demo similarity (needed by the planner)
  int window = 0;           ///< recognition window in grid samples; 0 = the model's default; <= kWindow
  RestGate rest_gate = RestGate::kModel;  ///< kOn uses the model's rest speed (its dcos eps if it has none)
  int switch_window = -1;   ///< change-of-intention rule's recent samples; -1: the model's; 0: off; < window
};

template <class Cfg>
class Recognizer {
 public:
  using T = typename Cfg::Scalar;
  static constexpr int D = Cfg::kDim;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int L = Cfg::kWindow;
  static constexpr int W = Cfg::kVelWindow;
  static constexpr int kScratch = gp_scratch_size(Cfg::kClusterPoints > Cfg::kDemoPoints ? Cfg::kClusterPoints : Cfg::kDemoPoints);
  /// Slots of the observed-motion track (observed_motion.hpp): twice the plan's steps.
  static constexpr int kTrack = 2 * Cfg::kSteps;
  using Motion = ObservedMotion<T, D, kTrack>;

  Recognizer() noexcept = default;

  /// Binds a loaded model (kept by pointer; it must outlive the recognizer) and resets.
  Status bind(const Model<Cfg>& model, const RecognizerOptions& opt = {}) noexcept {
    if (!model.valid) return Status::kInvalidArgument;
    if (opt.window < 0 || opt.window > L || opt.window == 1 || opt.switch_window < -1) return Status::kInvalidArgument;
    model_ = &model;
    opt_ = opt;
    window_ = opt.window > 0 ? opt.window : (model.window >= 2 && model.window <= L ? model.window : L);
    recent_ = opt.switch_window >= 0 ? opt.switch_window : model.switch_window;
    if (recent_ >= window_) recent_ = 0;  // a recent part as long as the window cannot displace it
    switch (opt.rest_gate) {
      case RestGate::kModel: gate_ = model.rest_gate; break;
      case RestGate::kOff: gate_ = T(0); break;
      case RestGate::kOn: gate_ = model.rest_gate > T(0) ? model.rest_gate : model.dcos_eps; break;
    }
    // The motion's onset (predictor) is the first grid sample at or above the model's rest speed
    // (its dcos eps if it has none), whether or not the gate keeps samples at rest out of the window.
    onset_speed_ = model.rest_gate > T(0) ? model.rest_gate : model.dcos_eps;
    reset();
    return Status::kOk;
  }

  /// Forgets the observed motion (a new motion starts with the next sample). O(K + M).
  void reset() noexcept {
    resampler_.reset(model_ ? model_->dt : 0.1);
    hist_count_ = 0;
    hist_newest_ = W - 1;
    win_count_ = 0;
    win_head_ = 0;
    grid_total_ = 0;
    last_push_restarted_ = false;
    const int k = clusters();
    for (int i = 0; i < K; ++i) {
      d_[i] = T(0);
      p_[i] = i < k ? T(1) / static_cast<T>(k) : T(0);
    }
    for (int i = 0; i < M; ++i) dd_[i] = T(0);
    best_ = k > 0 ? 0 : -1;
    switch_run_ = 0;
    switches_ = 0;
    motion_.reset(model_ ? static_cast<std::uint64_t>(model_->motion_pause) : 0);
  }

  /// Feeds one sample. Errors (state unchanged): kNotReady (no model), kNonFiniteTime,
  /// kNonFinitePosition, kDuplicateTime, kTimeBackwards. A sample more than kWindow grid steps
  /// after the previous one starts a new motion at this sample (restarted() is then true).
  Status push(double t, const T* x) noexcept {
    if (model_ == nullptr) return Status::kNotReady;
    if (!std::isfinite(t)) return Status::kNonFiniteTime;
    for (int c = 0; c < D; ++c)
      if (!std::isfinite(x[c])) return Status::kNonFinitePosition;
    if (resampler_.started()) {
      const double prev = resampler_.last_time();
      if (t == prev) return Status::kDuplicateTime;
      if (t < prev) return Status::kTimeBackwards;
    }
    last_push_restarted_ = false;
    if (resampler_.started() && resampler_.pending(t) > static_cast<std::uint64_t>(L)) {
      reset();
      last_push_restarted_ = true;
    }
    resampler_.push(t, x, [this](const T* xg) { emit(xg); });
    return Status::kOk;
  }

  /// Same as push(t, x) for an Eigen-like vector with operator[] (or a T[3]).
  template <class Vec>
  Status push_vec(double t, const Vec& v) noexcept {
    T x[D];
    for (int c = 0; c < D; ++c) x[c] = static_cast<T>(v[c]);
    return push(t, x);
  }

  // ---- results (valid after every push; before the first grid sample p is uniform) ----
  int clusters() const noexcept { return model_ ? model_->num_clusters : 0; }
  int demos() const noexcept { return (model_ && opt_.track_demos) ? model_->num_demos : 0; }
  const T* descriptor() const noexcept { return p_; }   ///< p[0..clusters())
  const T* distances() const noexcept { return d_; }    ///< d_k[0..clusters())
  const T* demo_distances() const noexcept { return dd_; }  ///< d(xi_O; xi_H_i)[0..demos())
  int most_likely() const noexcept { return best_; }
  T confidence() const noexcept { return best_ >= 0 ? p_[best_] : T(0); }  ///< p of the most likely cluster
  int window_count() const noexcept { return win_count_; }  ///< grid samples in the window (moving ones, with the gate)
  int window() const noexcept { return window_; }           ///< window length in use
  std::uint64_t grid_samples() const noexcept { return grid_total_; }  ///< since the motion started
  bool restarted() const noexcept { return last_push_restarted_; }
  bool empty() const noexcept { return grid_total_ == 0; }  ///< no sample since the motion started
  T rest_gate() const noexcept { return gate_; }
  const Model<Cfg>* model() const noexcept { return model_; }
  /// Changes of intention followed since the motion started (file comment, follow_change).
  std::uint64_t switches() const noexcept { return switches_; }
  int switch_window() const noexcept { return recent_; }
  /// The observed motion since its onset (positions for the partner prediction).
  const Motion& motion() const noexcept { return motion_; }

  /// Final-pose weights over training demos: softmax of -d(xi_O; xi_H_i)^2 / temperature, with
  /// the model's trained temperature (default) or an explicit one (the paper's is 1). O(M).
  /// kEmptyObservation before the first sample; uniform weights while no sample has entered the
  /// window (the hand has only rested: nothing is known yet).
  Status demo_weights(T* w) const noexcept { return demo_weights(w, model_ ? model_->demo_weight_temp : T(1)); }
  Status demo_weights(T* w, T temperature) const noexcept {
    if (model_ == nullptr || !opt_.track_demos) return Status::kNotReady;
    if (!(temperature > T(0))) return Status::kInvalidArgument;
    if (grid_total_ == 0) return Status::kEmptyObservation;
    const int n = model_->num_demos;
    if (win_count_ == 0) {
      for (int i = 0; i < n; ++i) w[i] = T(1) / static_cast<T>(n);
      return Status::kOk;
    }
    for (int i = 0; i < n; ++i) w[i] = -dd_[i] * dd_[i] / temperature;
    softmax(w, n, w);
    return Status::kOk;
  }

  /// Newest grid position and velocity (D values each); false before the first grid sample.
  bool latest(T* x, T* v) const noexcept {
    if (hist_count_ == 0) return false;
    for (int c = 0; c < D; ++c) {
      x[c] = hist_[hist_newest_][c];
      v[c] = v_last_[c];
    }
    return true;
  }

 private:
  void emit(const T* xg) noexcept {
    const Model<Cfg>& m = *model_;
    hist_newest_ = (hist_newest_ + 1) % W;
    for (int c = 0; c < D; ++c) hist_[hist_newest_][c] = xg[c];
    if (hist_count_ < W) ++hist_count_;
    const int n = hist_count_ < m.vel_window ? hist_count_ : m.vel_window;
    fir_velocity<T, D>(m.vel_fir, W, hist_, hist_newest_, n, v_last_);
    ++grid_total_;
    T vv = T(0);
    for (int c = 0; c < D; ++c) vv += v_last_[c] * v_last_[c];
    motion_.add(grid_total_ - 1, xg, vv >= onset_speed_ * onset_speed_);
    if (gate_ > T(0) && vv < gate_ * gate_) return;  // at rest: the window (and the belief) stays as it is

    // Ring slot for this sample: overwrite the oldest when the window is full.
    const int slot = (win_head_ + win_count_) % L;
    slot_grid_[slot] = grid_total_ - 1;
    if (win_count_ < window_) {
      ++win_count_;
    } else {
      win_head_ = (win_head_ + 1) % L;
    }
    const int nk = m.num_clusters;
    for (int k = 0; k < nk; ++k) {
      terms_[k][slot] = flow_term(m.cluster[k], xg, v_last_, m.dcos_eps, scratch_);
      d_[k] = window_mean(terms_[k]);
    }
    if (opt_.track_demos) {
      for (int i = 0; i < m.num_demos; ++i) {
        dterms_[i][slot] = flow_term(m.demo[i], xg, v_last_, m.dcos_eps, scratch_);
        dd_[i] = window_mean(dterms_[i]);
      }
    }
    flow_descriptor(d_, nk, p_);
    best_ = argmax(p_, nk);
    follow_change(nk);
  }

  // Change of intention: while the newest recent_ windowed samples alone favour another cluster
  // than the whole window, count; after recent_ / 2 such samples in a row the older samples are
  // dropped (the window keeps the recent ones) and the observed motion restarts at the first of
  // them. O(K recent_) per sample.
  void follow_change(int nk) noexcept {
    if (recent_ <= 0 || win_count_ <= recent_) return;
    T dr[K] = {}, pr[K] = {};
    const int first = win_head_ + win_count_ - recent_;
    for (int k = 0; k < nk; ++k) {
      T s = T(0);
      for (int i = 0; i < recent_; ++i) s += terms_[k][(first + i) % L];
      dr[k] = s / static_cast<T>(recent_);
    }
    flow_descriptor(dr, nk, pr);
    if (argmax(pr, nk) == best_) {
      switch_run_ = 0;
      return;
    }
    if (++switch_run_ < (recent_ + 1) / 2) return;
    win_head_ = first % L;
    win_count_ = recent_;
    for (int k = 0; k < nk; ++k) d_[k] = window_mean(terms_[k]);
    if (opt_.track_demos)
      for (int i = 0; i < model_->num_demos; ++i) dd_[i] = window_mean(dterms_[i]);
    flow_descriptor(d_, nk, p_);
    best_ = argmax(p_, nk);
    motion_.restart_at(slot_grid_[win_head_]);
    switch_run_ = 0;
    ++switches_;
  }

  // Sum oldest to newest: the same order as the batch formula over the window.
  // The ring in two contiguous runs (head to the end, then from slot 0): no index arithmetic.
  T window_mean(const T* ring) const noexcept {
    const int first = win_count_ < L - win_head_ ? win_count_ : L - win_head_;
    T s = T(0);
    for (int i = 0; i < first; ++i) s += ring[win_head_ + i];
    for (int i = 0; i < win_count_ - first; ++i) s += ring[i];
    return s / static_cast<T>(win_count_);
  }

  const Model<Cfg>* model_ = nullptr;
  RecognizerOptions opt_{};
  GridResampler<T, D> resampler_{};
  T hist_[W][D] = {};
  int hist_count_ = 0;
  int hist_newest_ = W - 1;
  T v_last_[D] = {};
  T terms_[K][L] = {};
  T dterms_[M][L] = {};
  int win_count_ = 0;
  int win_head_ = 0;
  int window_ = L;
  int recent_ = 0;                  // change-of-intention rule (0 off)
  int switch_run_ = 0;
  std::uint64_t switches_ = 0;
  std::uint64_t slot_grid_[L] = {};  // grid index of each window slot's sample
  T gate_ = T(0);
  T onset_speed_ = T(0);
  Motion motion_{};
  std::uint64_t grid_total_ = 0;
  bool last_push_restarted_ = false;
  T d_[K] = {};
  T p_[K] = {};
  T dd_[M] = {};
  int best_ = -1;
  T scratch_[kScratch] = {};
};

}  // namespace mf
