// Where the arm is along a published plan: the configuration at normalised time s.
//
// Cost: O(joints); no allocation. The node uses it for q_now (the start of the next plan) and
// for the partner's start of a new motion.
#pragma once

#include <cstddef>

namespace mf::controller {

/// q at normalised time s (clamped to [0, 1]; NaN is 0) along a trajectory of `points`
/// configurations (row p at q + p * stride, `joints` values each), linearly interpolated
/// between points. points <= 0: out is left as it is.
void interpolate_path(const double* q, int points, std::ptrdiff_t stride, int joints, double s, double* out) noexcept;

}  // namespace mf::controller
