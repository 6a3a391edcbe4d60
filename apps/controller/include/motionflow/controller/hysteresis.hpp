// When the recognised intention has changed enough to replan (docs/node.md, "Planning").
//
// A new cluster must be the most likely for `samples` consecutive updates AND its probability
// must exceed the committed cluster's by `margin` (before any commit, the committed probability
// is 1/K). Cost: O(1) per update, a few ints; no allocation.
#pragma once

namespace mf::controller {

class Hysteresis {
 public:
  void configure(int samples, double margin, int clusters) noexcept;
  void reset() noexcept;
  /// After an accepted sample: most likely cluster b and the probabilities p[0..clusters).
  /// True when the committed cluster changes (to b).
  bool update(int b, const double* p) noexcept;
  int committed() const noexcept { return committed_; }

 private:
  int samples_ = 3;
  double margin_ = 0.1;
  int clusters_ = 1;
  int committed_ = -1;
  int candidate_ = -1;
  int run_ = 0;
};

}  // namespace mf::controller
