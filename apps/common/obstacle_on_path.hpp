// A sphere on a plan's hand path for benchmarks and tests of the obstacle rounds: placed at the
// step farthest from both of the path's pinned ends (the start, at q_now, and the end, at the
// target), since a sphere over either end cannot be cleared by any plan and the planner then
// rightly holds (kObstacleNotCleared). Radius: at most max_radius and 40 % of that distance.
// Header only, no allocation, O(T).
#pragma once

#include <cmath>

#include "motionflow/planner.hpp"

namespace mf::apps {

/// Puts the sphere into rq.obstacles[0] (rq.num_obstacles = 1); returns the distance (m) of its
/// centre from the nearer pinned end.
template <class Cfg>
typename Cfg::Scalar obstacle_on_path(const Plan<Cfg>& plan, PlanRequest<Cfg>& rq, typename Cfg::Scalar max_radius) {
  using T = typename Cfg::Scalar;
  constexpr int NT = Cfg::kSteps;
  int best_t = 0;
  T best = T(0);
  for (int t = 0; t < NT; ++t) {
    T d0 = T(0), d1 = T(0);
    for (int c = 0; c < 3; ++c) {
      d0 += (plan.ee[t][c] - plan.ee[0][c]) * (plan.ee[t][c] - plan.ee[0][c]);
      d1 += (plan.ee[t][c] - plan.ee[NT - 1][c]) * (plan.ee[t][c] - plan.ee[NT - 1][c]);
    }
    const T d = std::sqrt(d0 < d1 ? d0 : d1);
    if (d > best) best = d, best_t = t;
  }
  rq.num_obstacles = 1;
  for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = plan.ee[best_t][c];
  rq.obstacles[0].radius = T(0.4) * best < max_radius ? T(0.4) * best : max_radius;
  return best;
}

}  // namespace mf::apps
