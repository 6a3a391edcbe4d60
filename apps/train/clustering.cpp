#include "train/clustering.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace mf::apps {

std::vector<int> kmeans(const Eigen::MatrixXd& X, int k, std::uint64_t seed, int restarts, double* inertia_out) {
  const int n = static_cast<int>(X.rows());
  if (k < 1 || k > n) throw std::invalid_argument("kmeans: k must be in [1, n]");
  SplitMix64 rng(seed);
  std::vector<int> best;
  double best_inertia = std::numeric_limits<double>::infinity();
  for (int r = 0; r < restarts; ++r) {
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
    for (int it = 0; it < 300; ++it) {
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
  if (inertia_out) *inertia_out = best_inertia;
  return best;
}

SpectralResult spectral_cluster(const Eigen::MatrixXd& A, int k, std::uint64_t seed, int restarts) {
  const int n = static_cast<int>(A.rows());
  if (k < 1 || k > n) throw std::invalid_argument("spectral clustering: need at least k items");
  SpectralResult r;
  std::vector<double> off;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) off.push_back(A(i, j));
  if (off.empty()) {
    r.assignment.assign(static_cast<std::size_t>(n), 0);
    return r;
  }
  std::nth_element(off.begin(), off.begin() + static_cast<long>(off.size() / 2), off.end());
  r.sigma = std::max(off[off.size() / 2], 1e-12);
  Eigen::MatrixXd W(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) W(i, j) = i == j ? 0.0 : std::exp(-A(i, j) * A(i, j) / (2 * r.sigma * r.sigma));
  Eigen::VectorXd dinv = W.rowwise().sum().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Lm = dinv.asDiagonal() * W * dinv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Lm);
  // Eigenvalues ascending: the top k are the last k columns.
  Eigen::MatrixXd Y = es.eigenvectors().rightCols(k);
  r.eigenvalues = es.eigenvalues().tail(k).reverse();
  for (int i = 0; i < n; ++i) {
    const double nr = Y.row(i).norm();
    if (nr > 0) Y.row(i) /= nr;
  }
  r.assignment = kmeans(Y, k, seed, restarts, &r.inertia);
  return r;
}

double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size() || a.empty()) throw std::invalid_argument("ARI: labelings differ in size");
  std::map<std::pair<int, int>, long> nij;
  std::map<int, long> ai, bj;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ++nij[{a[i], b[i]}];
    ++ai[a[i]];
    ++bj[b[i]];
  }
  auto c2 = [](long x) { return static_cast<double>(x) * static_cast<double>(x - 1) / 2.0; };
  double sij = 0, sa = 0, sb = 0;
  for (auto& e : nij) sij += c2(e.second);
  for (auto& e : ai) sa += c2(e.second);
  for (auto& e : bj) sb += c2(e.second);
  const double n2 = c2(static_cast<long>(a.size()));
  const double expected = sa * sb / n2;
  const double maxi = 0.5 * (sa + sb);
  if (maxi == expected) return 1.0;
  return (sij - expected) / (maxi - expected);
}

std::vector<int> label_ids(const std::vector<std::string>& labels) {
  std::map<std::string, int> ids;
  std::vector<int> out;
  for (const auto& l : labels) {
    auto it = ids.find(l);
    if (it == ids.end()) it = ids.emplace(l, static_cast<int>(ids.size())).first;
    out.push_back(it->second);
  }
  return out;
}

}  // namespace mf::apps
