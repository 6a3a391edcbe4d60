// The planner's worst case of cost, for the instruction bound (motionflow-bench --bound) and its
// tests: every inducing point evaluated (PlanRequest::every_inducing) and every sampling round
// taken, with all kObstacles obstacle slots filled by spheres that enclose the whole arm (radius
// 100 m about the robot frame's origin), so every sample of every round touches them, the
// weighted plan never clears, rounds run to rq.max_rounds and the plan ends in the fallback
// (no clearing sample: hold, kObstacleNotCleared). The reward weight is 1 (positive): every
// round's samples then evaluate the reward (with w_R = 0 they are scored by the barrier alone,
// without the exponentials; the prior mean's one evaluation before the rounds does not make up
// for that). The costs that remain data-dependent are
// small (the barrier's log for feasible samples, the fallback's path write, the argument
// ranges of exp, the IK's rare fallback to a pivoted LDLT, the normal draws' rejections); docs/architecture.md "Cost"
// states them and the margin.
// Header only, no allocation, O(kObstacles).
#pragma once

#include "motionflow/planner.hpp"

namespace mf::apps {

/// Radius (m) of the enclosing spheres: far beyond any arm's reach.
constexpr double kEnclosingRadius = 100.0;

/// Turns rq into the worst case of cost: every inducing point, the full GRP factor, reward weight 1, every
/// obstacle slot filled with an enclosing sphere (so every round is taken: rq.max_rounds of them,
/// 1 if it is <= 0).
template <class Cfg>
void make_worst_case(PlanRequest<Cfg>& rq) noexcept {
  using T = typename Cfg::Scalar;
  rq.every_inducing = true;
  rq.full_grp_factor = true;  // T normals and T (T + 1) / 2 multiply-adds a sample path and joint
  rq.reward_weight = T(1);
  rq.num_obstacles = Cfg::kObstacles;
  for (int o = 0; o < Cfg::kObstacles; ++o) {
    // Distinct centres (1 cm apart) so each sphere's distance is really computed and compared.
    rq.obstacles[o].center[0] = static_cast<T>(0.01 * o);
    rq.obstacles[o].center[1] = T(0);
    rq.obstacles[o].center[2] = T(0);
    rq.obstacles[o].radius = static_cast<T>(kEnclosingRadius);
  }
}

}  // namespace mf::apps
