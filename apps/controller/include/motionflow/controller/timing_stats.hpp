// Cycle-time statistics of the controller (recognise and plan cycles).
//
// Cost: 72 KB of fixed arrays (a ring of the last kRing values, its scratch copy, a histogram);
// add() is O(1); window_quantile() is O(kRing) (nth_element on the scratch copy); nothing
// allocates. Quantiles are nearest-rank: the q-quantile is the ceil(q n)-th smallest value.
// Over the last window() values they are exact; over the whole run they come from a log-spaced
// histogram (50 bins per decade from 0.1 us to 1e8 us: within 2.3 %), exact while the run holds
// no more than kRing values. Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mf::controller {

class TimingStats {
 public:
  static constexpr std::size_t kRing = 4096;
  static constexpr int kBinsPerDecade = 50;
  static constexpr int kDecades = 9;  // 1e-1 .. 1e8 us
  static constexpr int kBins = kBinsPerDecade * kDecades + 2;  // + underflow, overflow

  void add(double us) noexcept;  ///< negative or non-finite values count as 0
  void clear() noexcept;
  std::uint64_t count() const noexcept { return count_; }
  double last() const noexcept { return last_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  std::uint32_t window() const noexcept {
    return static_cast<std::uint32_t>(count_ < kRing ? count_ : kRing);
  }
  /// Nearest-rank quantile (0 < q <= 1) over the last window() values; 0 when empty.
  double window_quantile(double q) noexcept;
  /// Over the whole run: exact while count() <= kRing, else from the histogram.
  double run_quantile(double q) noexcept;

 private:
  double ring_[kRing] = {};
  double scratch_[kRing] = {};
  std::uint64_t hist_[kBins] = {};
  std::size_t head_ = 0;
  std::uint64_t count_ = 0;
  double last_ = 0, max_ = 0, sum_ = 0;
};

}  // namespace mf::controller
