// k-means over the rows of a matrix, for the desktop tools: the trainer's spectral clustering
// (apps/train/clustering.cpp) and MIP's EM initialisation (apps/mip/mip.cpp).
//
// Per restart: k-means++ seeding (the first centre a uniformly drawn row, next() mod n; then
// D^2 sampling: U * sum d2 minus the rows' d2 in order until it is <= 0; when every row sits on a
// centre, a uniformly drawn row), then Lloyd iterations until no assignment changes (at most
// max_iterations; ties go to the lower centre; an empty cluster keeps its centre). The restarts
// draw from the one generator in turn; the lowest inertia wins, and a restart that leaves a
// cluster empty loses to any that does not. Clusters are numbered by first appearance.
// Deterministic for a given generator state. Cost: O(restarts (k n + iterations k n)) row
// distances; dynamic Eigen, allocates.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/random.hpp"

namespace mf::apps {

struct KMeansOptions {
  int restarts = 1;          ///< seedings, one after another from the same generator
  int max_iterations = 300;  ///< Lloyd iterations per restart, at most
};

struct KMeansResult {
  std::vector<int> assignment;  ///< cluster of each row, 0..k-1, numbered by first appearance
  double inertia = 0;           ///< sum of squared distances to the centres (+1e300 with an empty cluster)
};

/// k-means of the rows of X into k clusters (1 <= k <= rows; mf::apps::Error otherwise).
KMeansResult kmeans(const Eigen::MatrixXd& X, int k, SplitMix64& rng, const KMeansOptions& opt = {});

}  // namespace mf::apps
