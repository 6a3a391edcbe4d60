// The observed human motion since its onset, kept for the partner prediction (predictor.hpp).
//
// The recognizer feeds every grid sample together with whether it moves (speed at or above the
// model's onset speed). The onset is the first moving grid sample; from there the positions are
// kept in a decimating buffer of C slots: every stride-th grid sample, and when the buffer is
// full every other slot is dropped and the stride doubles. So the whole motion since its onset is
// held by between C/2 and C evenly spaced samples plus the newest one, in fixed memory, however
// long the motion. A pause (consecutive samples at rest) longer than `pause_limit` grid samples
// after the onset ends the motion: the next moving sample is a new onset (pause_limit 0: never).
//
// Cost: O(D) per sample; a compaction (O(C D)) happens once per doubling of the motion's length.
// No allocation. All state is values: copying the object copies the track.
#pragma once

#include <cstdint>

namespace mf {

template <typename T, int D, int C>
class ObservedMotion {
  static_assert(C >= 4 && C % 2 == 0, "motionflow: ObservedMotion capacity must be even and >= 4");

 public:
  /// Forgets the motion; a pause longer than pause_limit grid samples starts a new one.
  void reset(std::uint64_t pause_limit) noexcept {
    pause_limit_ = pause_limit;
    started_ = false;
    count_ = 0;
    stride_ = 1;
    since_ = 0;
    rest_run_ = 0;
    onsets_ = 0;
  }

  /// One grid sample (grid index g since the recognizer's motion origin, position x).
  void add(std::uint64_t g, const T* x, bool moving) noexcept {
    if (started_ && moving && pause_limit_ > 0 && rest_run_ > pause_limit_) started_ = false;  // new motion
    if (!started_) {
      if (!moving) return;
      start(g, x);
      ++onsets_;
      return;
    }
    rest_run_ = moving ? 0 : rest_run_ + 1;
    append(x);
  }

  bool started() const noexcept { return started_; }                ///< an onset has been seen
  std::uint64_t onset_index() const noexcept { return onset_; }     ///< grid index of the onset
  std::uint64_t steps_since_onset() const noexcept { return since_; }  ///< newest index - onset
  std::uint64_t onsets() const noexcept { return onsets_; }          ///< onsets since reset (pauses)
  std::uint64_t stride() const noexcept { return stride_; }
  int kept() const noexcept { return count_; }

  /// Restarts the motion at grid index g (>= the onset, <= the newest sample): the onset moves
  /// there and the kept samples are taken again from the track (linear between kept samples).
  /// O(newest - g + C). Nothing happens if no onset has been seen or g is outside.
  void restart_at(std::uint64_t g) noexcept {
    if (!started_ || g < onset_ || g > onset_ + since_) return;
    const ObservedMotion old = *this;
    const std::uint64_t from = g - onset_;
    T x[D];
    old.at(static_cast<double>(from), x);
    start(g, x);
    for (std::uint64_t s = from + 1; s <= old.since_; ++s) {
      old.at(static_cast<double>(s), x);
      append(x);
    }
    rest_run_ = old.rest_run_ < old.since_ - from ? old.rest_run_ : old.since_ - from;
  }

  /// Position `steps` grid steps after the onset (fractional; linear between kept samples;
  /// clamped to [0, steps_since_onset()]). Requires started().
  void at(double steps, T* x) const noexcept {
    const double last_kept = static_cast<double>(count_ - 1) * static_cast<double>(stride_);
    if (!(steps > 0.0)) steps = 0.0;
    if (steps >= last_kept) {  // between the last kept sample and the newest one
      const double span = static_cast<double>(since_) - last_kept;
      if (!(span > 0.0)) {
        for (int c = 0; c < D; ++c) x[c] = newest_[c];
        return;
      }
      double f = (steps - last_kept) / span;
      f = f > 1.0 ? 1.0 : f;
      for (int c = 0; c < D; ++c) x[c] = slot_[count_ - 1][c] + static_cast<T>(f) * (newest_[c] - slot_[count_ - 1][c]);
      return;
    }
    const double pos = steps / static_cast<double>(stride_);
    int lo = static_cast<int>(pos);
    if (lo > count_ - 2) lo = count_ - 2;
    if (lo < 0) lo = 0;  // never taken (one kept sample returned above); tells GCC 12 so (-Warray-bounds, armhf -O3)
    const T f = static_cast<T>(pos - static_cast<double>(lo));
    for (int c = 0; c < D; ++c) x[c] = slot_[lo][c] + f * (slot_[lo + 1][c] - slot_[lo][c]);
  }

 private:
  void start(std::uint64_t g, const T* x) noexcept {
    started_ = true;
    onset_ = g;
    count_ = 0;
    stride_ = 1;
    since_ = 0;
    rest_run_ = 0;
    store(x);
    set_newest(x);
  }
  // The next grid sample after the onset: kept every stride-th; a full buffer drops every other
  // slot and doubles the stride first.
  void append(const T* x) noexcept {
    ++since_;
    set_newest(x);
    if (since_ % stride_ != 0) return;
    if (count_ == C) {
      for (int i = 0; i < C / 2; ++i)
        for (int c = 0; c < D; ++c) slot_[i][c] = slot_[2 * i][c];
      count_ = C / 2;
      stride_ *= 2;
      if (since_ % stride_ != 0) return;
    }
    store(x);
  }
  void store(const T* x) noexcept {
    for (int c = 0; c < D; ++c) slot_[count_][c] = x[c];
    ++count_;
  }
  void set_newest(const T* x) noexcept {
    for (int c = 0; c < D; ++c) newest_[c] = x[c];
  }

  T slot_[C][D] = {};
  T newest_[D] = {};
  int count_ = 0;
  std::uint64_t stride_ = 1;
  std::uint64_t since_ = 0;
  std::uint64_t onset_ = 0;
  std::uint64_t rest_run_ = 0;
  std::uint64_t pause_limit_ = 0;
  std::uint64_t onsets_ = 0;
  bool started_ = false;
};

}  // namespace mf
