#include "common/kmeans.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>

#include "common/error.hpp"

namespace mf::apps {

KMeansResult kmeans(const Eigen::MatrixXd& X, int k, SplitMix64& rng, const KMeansOptions& opt) {
  const int n = static_cast<int>(X.rows());
  if (k < 1 || k > n) throw Error("kmeans: k must be in [1, n]");
  std::vector<int> best;
  double best_inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < opt.restarts; ++r) {
    // k-means++ seeding.
    Eigen::MatrixXd C(k, X.cols());
    const int first = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
    C.row(0) = X.row(first);
    Eigen::VectorXd d2(n);
    for (int i = 0; i < n; ++i) d2(i) = (X.row(i) - C.row(0)).squaredNorm();
    for (int c = 1; c < k; ++c) {
      const double total = d2.sum();
      int pick = n - 1;
      if (total > 0) {
        double u = rng.uniform() * total;
        for (int i = 0; i < n; ++i) {
          u -= d2(i);
          if (u <= 0) {
            pick = i;
            break;
          }
        }
      } else {
        pick = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
      }
      C.row(c) = X.row(pick);
      for (int i = 0; i < n; ++i) d2(i) = std::min(d2(i), (X.row(i) - C.row(c)).squaredNorm());
    }
    // Lloyd iterations.
    std::vector<int> a(static_cast<std::size_t>(n), -1);
    double inertia = 0;
    for (int it = 0; it < opt.max_iterations; ++it) {
      bool changed = false;
      inertia = 0;
      for (int i = 0; i < n; ++i) {
        int bc = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (int c = 0; c < k; ++c) {
          const double d = (X.row(i) - C.row(c)).squaredNorm();
          if (d < bd) {
            bd = d;
            bc = c;
          }
        }
        inertia += bd;
        if (a[static_cast<std::size_t>(i)] != bc) {
          a[static_cast<std::size_t>(i)] = bc;
          changed = true;
        }
      }
      if (!changed) break;
      Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, X.cols());
      Eigen::VectorXd cnt = Eigen::VectorXd::Zero(k);
      for (int i = 0; i < n; ++i) {
        sum.row(a[static_cast<std::size_t>(i)]) += X.row(i);
        cnt(a[static_cast<std::size_t>(i)]) += 1;
      }
      for (int c = 0; c < k; ++c)
        if (cnt(c) > 0) C.row(c) = sum.row(c) / cnt(c);
    }
    // An empty cluster is a degenerate solution: skip it if another restart does better.
    std::vector<int> used(static_cast<std::size_t>(k), 0);
    for (int v : a) used[static_cast<std::size_t>(v)] = 1;
    const bool all_used = std::all_of(used.begin(), used.end(), [](int u) { return u != 0; });
    const double score = all_used ? inertia : inertia + 1e300;
    if (score < best_inertia) {
      best_inertia = score;
      best = a;
    }
  }
  // Renumber by first appearance, for stable output.
  std::map<int, int> ren;
  for (int& v : best) {
    auto it = ren.find(v);
    if (it == ren.end()) it = ren.emplace(v, static_cast<int>(ren.size())).first;
    v = it->second;
  }
  return KMeansResult{best, best_inertia};
}

}  // namespace mf::apps
