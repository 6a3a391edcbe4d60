#include "train/clustering.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "common/error.hpp"
#include "common/kmeans.hpp"

namespace mf::apps {

SpectralResult spectral_cluster(const Eigen::MatrixXd& A, int k, std::uint64_t seed, int restarts) {
  const int n = static_cast<int>(A.rows());
  if (k < 1 || k > n) throw Error("spectral clustering: need at least k items");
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
  SplitMix64 rng(seed);
  KMeansResult km = kmeans(Y, k, rng, KMeansOptions{restarts, 300});
  r.assignment = std::move(km.assignment);
  r.inertia = km.inertia;
  return r;
}

double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size() || a.empty()) throw Error("ARI: labelings differ in size");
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
