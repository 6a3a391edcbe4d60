// The offline trainer: demonstrations CSV -> trained model (docs/training.md).
// Desktop code: allocates, throws DataError / ModelError with clear messages.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/gp.hpp"
#include "train/model_writer.hpp"
#include "train/planning_train.hpp"
#include "train/preprocess.hpp"

namespace mf::apps {

struct TrainOptions {
  int clusters = 4;
  std::string arm = "baxter";   ///< baxter | manipulator-x | cartesian
  std::string urdf;             ///< URDF file overriding the arm's bundled description
  std::uint64_t seed = 1;
  double rate = 10.0;           ///< model rate (Hz)
  double lengthscale = 0.0;     ///< GP lengthscale override; 0 = maximise marginal likelihood
  bool planning = true;         ///< also train reward, GRP and chain sections
  RobotDescription robot;       ///< the arm (no chain: a Cartesian robot spanning the data)
  double ess_fraction = 0.1;    ///< target effective sample size / S of the plan softmax
  double window_s = 0.0;        ///< recognition window (s); 0 = chosen by leave-one-out
  bool rest_gate = true;        ///< samples at rest do not enter the window (false: the paper)
  std::function<void(const std::string&)> log;  ///< progress lines (may be empty)
};

/// One demonstration on the model grid.
struct PreparedDemo {
  std::string id, label;
  double duration = 0;  ///< seconds, first to last sample
  double t0 = 0;
  Eigen::MatrixXd hx, hv;  ///< human grid positions / velocities (data frame)
  Eigen::MatrixXd rx, rv;  ///< robot grid positions / velocities (data frame)
};

struct ClusterSummary {
  int size = 0;
  std::string label;  ///< majority label ("" without labels)
  double purity = 0;  ///< fraction of members with the majority label
  int gp_points = 0;
};

struct TrainReport {
  int demos = 0, grid_samples = 0;
  std::vector<ClusterSummary> clusters;
  double ari = -2;          ///< adjusted Rand index vs labels (-2 without labels)
  double purity = -1;       ///< overall label purity (-1 without labels)
  double sigma = 0;         ///< spectral affinity scale
  double gp_lengthscale = 0, gp_noise_var = 0, data_scale = 0, p90_speed = 0;
  double vel_lengthscale = 0, vel_ratio = 0;
  double demo_weight_temp = 1;
  double seconds = 0;
  std::vector<std::string> notes;  ///< extra summary lines (planning)
};

struct TrainResult {
  TrainedModel model;
  TrainReport report;
  std::vector<int> assignment;        ///< cluster of each demo
  std::vector<PreparedDemo> demos;    ///< the grid data used
  Eigen::MatrixXd similarity;         ///< Abar_ij = d(xi_i; xi_j)
  /// The kernel-DMRL fit in parts, for the leave-one-out of the reward weight: alpha =
  /// reward_solve * mean over training pairs of k(U, pair); reward_demo_sum[i] = the sum of
  /// k(U, pair) over demo i's pairs, reward_demo_pairs[i] their number.
  Eigen::MatrixXd reward_solve;
  std::vector<Eigen::VectorXd> reward_demo_sum;
  std::vector<int> reward_demo_pairs;
};

/// Resamples every demo onto the grid at `rate` and validates lengths (>= min_samples grid
/// samples). Throws DataError naming the demo.
std::vector<PreparedDemo> prepare_demos(const DemoSet& set, double rate, int min_samples);

/// Trains for the capacities `caps`. Throws on data the preset cannot hold.
TrainResult train_model(const DemoSet& set, const TrainOptions& opt, const Capacities& caps);

/// Greedy farthest-point subsample of rows of X to at most m indices (deterministic: starts at
/// the row nearest the centroid; ties go to the lower index). Returns indices in time order.
std::vector<int> farthest_point_subsample(const Eigen::MatrixXd& X, int m);

/// A GpData with packed storage, viewable by the core's GP functions.
struct PackedGp {
  std::vector<double> block;  ///< the GP block in the model file's layout (gp.hpp), capacity n
  GpView<double, 3> view;
  PackedGp(const GpData& g, double lengthscale, double signal_var);
  PackedGp(const PackedGp&) = delete;
  PackedGp& operator=(const PackedGp&) = delete;
};

/// d(xi; g) over every sample of a grid trajectory, with the core's flow_similarity.
double similarity(const PackedGp& g, const Eigen::MatrixXd& x, const Eigen::MatrixXd& v, double eps);

/// GP flow model of cluster k from the pooled grid samples of its demos (assignment[i] == k),
/// without demo `exclude` (-1: none; the leave-one-out), farthest-point subsampled to capacity.
GpData fit_cluster_gp(const std::vector<PreparedDemo>& demos, const std::vector<int>& assignment, int k, int exclude,
                      int capacity, double lengthscale, double noise_var);

/// Rows of a velocity track whose speed is at least `gate` (all rows when gate <= 0).
std::vector<int> moving_rows(const Eigen::MatrixXd& v, double gate);

/// Robot path resampled at `steps` normalised times s in [0, 1] (linear interpolation on the grid).
Eigen::MatrixXd normalised_path(const Eigen::MatrixXd& grid, int steps);

}  // namespace mf::apps
