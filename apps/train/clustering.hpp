// Spectral clustering (Ng, Jordan, Weiss 2002) of a symmetric distance matrix (its k-means:
// common/kmeans.hpp, SplitMix64 from the seed), and clustering scores. Desktop code (dynamic Eigen).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace mf::apps {

struct SpectralResult {
  std::vector<int> assignment;  ///< cluster of each item, 0..k-1, clusters numbered by first appearance
  double sigma = 0;             ///< affinity scale used (median off-diagonal distance)
  double inertia = 0;           ///< k-means inertia of the embedded rows
  Eigen::VectorXd eigenvalues;  ///< top-k eigenvalues of D^-1/2 W D^-1/2
};

/// A: symmetric distances (n x n). W_ij = exp(-A_ij^2 / (2 s^2)), W_ii = 0, s = median
/// off-diagonal A; top-k eigenvectors of D^-1/2 W D^-1/2, rows normalised, k-means++ (restarts,
/// lowest inertia). Deterministic for a given seed.
SpectralResult spectral_cluster(const Eigen::MatrixXd& A, int k, std::uint64_t seed, int restarts = 20);

/// Adjusted Rand index of two labelings of the same items.
double adjusted_rand_index(const std::vector<int>& a, const std::vector<int>& b);

/// Maps string labels to integers (order of first appearance).
std::vector<int> label_ids(const std::vector<std::string>& labels);

}  // namespace mf::apps
