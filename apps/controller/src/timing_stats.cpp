#include "motionflow/controller/timing_stats.hpp"

#include <algorithm>
#include <cmath>

namespace mf::controller {

namespace {
constexpr double kHistMinUs = 0.1;

int bin_of(double us) noexcept {
  if (!(us >= kHistMinUs)) return 0;  // underflow (and NaN)
  const double b = std::floor(std::log10(us / kHistMinUs) * TimingStats::kBinsPerDecade);
  if (b >= TimingStats::kBinsPerDecade * TimingStats::kDecades) return TimingStats::kBins - 1;
  return 1 + static_cast<int>(b);
}

// Geometric centre of bin i (1..kBins-2).
double bin_centre(int i) noexcept {
  return kHistMinUs * std::pow(10.0, (static_cast<double>(i - 1) + 0.5) / TimingStats::kBinsPerDecade);
}

std::size_t nearest_rank(double q, std::size_t n) noexcept {
  if (n == 0) return 0;
  double r = std::ceil(q * static_cast<double>(n));
  if (r < 1) r = 1;
  if (r > static_cast<double>(n)) r = static_cast<double>(n);
  return static_cast<std::size_t>(r) - 1;  // 0-based
}
}  // namespace

void TimingStats::add(double us) noexcept {
  if (!std::isfinite(us) || us < 0) us = 0;
  ring_[head_] = us;
  head_ = (head_ + 1) % kRing;
  ++count_;
  ++hist_[bin_of(us)];
  last_ = us;
  sum_ += us;
  if (us > max_) max_ = us;
}

void TimingStats::clear() noexcept {
  head_ = 0;
  count_ = 0;
  last_ = max_ = sum_ = 0;
  for (std::uint64_t& h : hist_) h = 0;
}

double TimingStats::window_quantile(double q) noexcept {
  const std::size_t n = window();
  if (n == 0) return 0;
  // The window is ring_[0..n) when the ring has not wrapped, else the whole ring.
  std::copy(ring_, ring_ + n, scratch_);
  const std::size_t k = nearest_rank(q, n);
  std::nth_element(scratch_, scratch_ + k, scratch_ + n);
  return scratch_[k];
}

double TimingStats::run_quantile(double q) noexcept {
  if (count_ <= kRing) return window_quantile(q);
  const std::uint64_t rank = static_cast<std::uint64_t>(nearest_rank(q, static_cast<std::size_t>(count_))) + 1;
  std::uint64_t cum = 0;
  for (int i = 0; i < kBins; ++i) {
    cum += hist_[i];
    if (cum >= rank) {
      if (i == 0) return kHistMinUs;
      if (i == kBins - 1) return max_;
      return std::min(bin_centre(i), max_);
    }
  }
  return max_;
}

}  // namespace mf::controller
