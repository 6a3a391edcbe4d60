#include "motionflow/controller/hysteresis.hpp"

namespace mf::controller {

void Hysteresis::configure(int samples, double margin, int clusters) noexcept {
  samples_ = samples < 1 ? 1 : samples;
  margin_ = margin;
  clusters_ = clusters < 1 ? 1 : clusters;
  reset();
}

void Hysteresis::reset() noexcept {
  committed_ = -1;
  candidate_ = -1;
  run_ = 0;
}

bool Hysteresis::update(int b, const double* p) noexcept {
  if (b < 0 || b >= clusters_ || b == committed_) {
    candidate_ = -1;
    run_ = 0;
    return false;
  }
  if (b == candidate_) {
    ++run_;
  } else {
    candidate_ = b;
    run_ = 1;
  }
  const double old_p = committed_ >= 0 ? p[committed_] : 1.0 / clusters_;
  if (run_ >= samples_ && p[b] - old_p > margin_) {
    committed_ = b;
    candidate_ = -1;
    run_ = 0;
    return true;
  }
  return false;
}

}  // namespace mf::controller
