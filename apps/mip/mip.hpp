// Baseline: mixture of interaction primitives (MIP, Ewerton et al. 2015). docs/mip.md has every
// formula, the defaults, the phase estimation, the robot-start conditioning and the tuning protocol.
//
//  - ProMP weights per demo (normalised Gaussian basis over phase z = (t - t0) / duration, ridge
//    fit toward the demo's mean), human and robot, joint vector w = [w_H; w_R] of size 6B.
//  - GMM over the joint weights: EM, k-means++ seeding from a fixed seed, restarts, covariances
//    regularised relative to the data variance.
//  - Prediction from an observed human prefix with unknown phase speed: MAP duration over a grid
//    (mixture marginal likelihood of the human samples + Gaussian prior on speed), Gaussian
//    conditioning of every component on the human samples and on the robot start position,
//    updated responsibilities, robot trajectory from the conditioned robot weights.
//
// Desktop evaluation code: allocates, throws mf::apps::Error (common/error.hpp) for bad inputs and
// for numerical failures, always with a message.
#pragma once

#include "common/demos_csv.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace mf::mip {

/// How the conditioned components are combined into one robot trajectory.
enum class Combine {
  kWeightedMean,  ///< responsibility-weighted mean of the conditioned robot weights (default)
  kMapComponent,  ///< conditioned robot weights of the most responsible component
};

struct MipOptions {
  // ProMP basis and weight fit.
  int n_basis = 20;          ///< B basis functions per dimension (joint weight vector has 6B entries)
  double basis_width = 1.0;  ///< Gaussian std of a basis function, in units of the centre spacing
  double ridge = 1e-3;       ///< ridge, relative to the mean eigenvalue of Phi^T Phi of the demo
  // GMM.
  int n_components = 5;        ///< K
  int em_restarts = 5;         ///< k-means++ seeded EM runs; the best log-likelihood is kept
  int em_max_iter = 200;
  double em_tol = 1e-8;        ///< stop when |dLL| <= em_tol * (1 + |LL|)
  double gmm_reg = 1e-2;       ///< Sigma_k += gmm_reg * v I per block, v = mean per-entry weight variance
  double gmm_shrink = 0.0;     ///< Sigma_k = (1-s) S_k + s diag(S_k) + ... (shrinkage toward diagonal)
  std::uint64_t seed = 20150601;
  // Prediction.
  double obs_noise = 1e-3;          ///< sigma_H^2 = obs_noise * var_H (pooled human position variance)
  double robot_start_noise = 1e-4;  ///< sigma_R^2 = robot_start_noise * var_R
  bool condition_on_robot_start = true;
  int n_speed_candidates = 50;      ///< duration grid size (plus the observed span when feasible)
  double speed_range_widen = 0.1;   ///< grid covers [Tmin - f*span, Tmax + f*span]
  bool speed_prior = true;          ///< Gaussian prior over speed 1/T fitted to the training demos
  Combine combine = Combine::kWeightedMean;
};

/// One Gaussian mixture (weights-space).
struct Gmm {
  std::vector<double> pi;                  ///< K mixing proportions
  std::vector<Eigen::VectorXd> mu;         ///< K means (D)
  std::vector<Eigen::MatrixXd> sigma;      ///< K regularised covariances (D x D)
  Eigen::MatrixXd resp;                    ///< N x K responsibilities of the fitted data
  double log_likelihood = 0.0;             ///< sum_i log sum_k pi_k N(x_i; mu_k, Sigma_k)
  int iterations = 0;                      ///< EM iterations of the kept restart
  int restart = 0;                         ///< index of the kept restart
};

struct GmmOptions {
  int n_components = 1;
  int restarts = 5;
  int max_iter = 200;
  double tol = 1e-8;
  double reg = 1e-2;       ///< relative to reg_scale (mean per-column variance of the data unless given)
  double shrink = 0.0;
  std::uint64_t seed = 1;
};

/// EM for a GMM over the rows of X (N x D), k-means++ initialisation. reg_scale (size D, > 0):
/// the per-entry scale of the ridge added to every covariance (Sigma_k += reg * diag(reg_scale));
/// empty = the mean per-column variance of X (1 if X is constant). Throws mf::apps::Error
/// when N < 2K.
Gmm fit_gmm(const Eigen::MatrixXd& X, const GmmOptions& opt, const Eigen::VectorXd& reg_scale = {});

/// Normalised Gaussian basis, rows = phases (clamped to [0, 1]), B columns; every row sums to 1.
Eigen::MatrixXd basis_matrix(const std::vector<double>& phase, int n_basis, double width);

/// ProMP weights of one trajectory sampled at phases z (n), positions Y (n x 3): B x 3 matrix.
/// Ridge toward the trajectory's mean: w_d = mean_d 1 + (Phi^T Phi + lambda I)^-1 Phi^T (y_d - mean_d),
/// lambda = ridge * trace(Phi^T Phi) / B.
Eigen::MatrixXd fit_promp(const std::vector<double>& phase, const std::vector<Eigen::Vector3d>& y,
                          int n_basis, double width, double ridge);

/// Joint weight vector [w_Hx; w_Hy; w_Hz; w_Rx; w_Ry; w_Rz] (6B) of one demo, its own duration as phase.
Eigen::VectorXd demo_weights(const apps::Demo& d, int n_basis, double width, double ridge);

struct Model {
  MipOptions opt;
  int n_basis = 0;                       ///< B
  Gmm gmm;                               ///< over the 6B joint weights
  Eigen::MatrixXd weights;               ///< N x 6B training weights (row i = demo i)
  double var_h = 1.0, var_r = 1.0;       ///< pooled per-axis variance of human / robot positions
  double speed_mean = 1.0, speed_std = 1.0;  ///< Gaussian prior over speed 1/T (1/s)
  std::vector<double> durations;         ///< training durations (s)
  std::vector<double> candidate_durations;   ///< the duration grid (s), increasing
  // Precomputed per component: inverses and log-determinants of Sigma and of its human block.
  std::vector<Eigen::MatrixXd> sigma_inv, sigma_hh_inv;
  std::vector<double> logdet, logdet_hh;
};

/// Trains the MIP on demos with robot data. Throws mf::apps::Error for fewer than
/// 2K demos, demos without robot samples, fewer than 2 samples, zero duration, non-finite values,
/// or bad options.
Model train(const std::vector<apps::Demo>& demos, const MipOptions& opt);

/// An observed human prefix: positions at times t (seconds, strictly increasing; t[0] is the start
/// of the motion, phase 0), and the robot's position at the start of the motion.
struct Observation {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> h;
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();
};

struct Prediction {
  std::vector<Eigen::Vector3d> r;           ///< robot positions at the requested output phases
  double duration = 0.0;                    ///< MAP duration used to place the observed samples (s)
  double speed = 0.0;                       ///< 1 / duration
  Eigen::VectorXd responsibilities;         ///< posterior p(k | observation) at the MAP speed
  int map_component = 0;
  Eigen::VectorXd robot_weights;            ///< 3B combined conditioned robot weights
  std::vector<double> candidate_durations;  ///< feasible grid that was scored (empty if known duration)
  std::vector<double> log_score;            ///< log prior + log mixture marginal, per candidate
};

/// Predicts the robot trajectory at output phases in [0, 1] (clamped): for evaluation, the caller
/// passes (t_k - t_0) / duration of the test demo. known_duration > 0 skips the phase estimation
/// and places the observed samples at (t - t0) / known_duration. Throws mf::apps::Error for
/// an empty observation, mismatched sizes, non-increasing times or non-finite values.
Prediction predict(const Model& model, const Observation& obs, const std::vector<double>& output_phase,
                   double known_duration = 0.0);

/// The same with output times in seconds from the start of the motion and the test demo's duration.
Prediction predict_at_times(const Model& model, const Observation& obs, const std::vector<double>& output_times,
                            double output_duration, double known_duration = 0.0);

/// The observation of the first ratio of a demo (samples with t - t0 <= ratio * duration, at least
/// one) and its robot start position r[0].
Observation observe_prefix(const apps::Demo& d, double ratio);

/// Evaluation RMS: the demo's robot trajectory and the prediction, both at n_points phases
/// k/(n_points-1) (the demo's robot linearly interpolated in time); sqrt(mean_k |r - r_hat|^2).
double rms_vs_demo(const Model& model, const apps::Demo& d, double ratio, int n_points = 50);

/// Tuning by k-fold cross-validation on the training demos only.
struct TuneGrid {
  std::vector<int> n_basis = {10, 15, 20, 25};
  std::vector<double> ridge = {1e-4, 1e-2, 1e-1};
  std::vector<double> obs_noise = {1e-4, 1e-3, 1e-2, 1e-1};
  std::vector<double> gmm_reg = {1e-3, 1e-2, 1e-1};
  std::vector<int> n_components = {};       ///< empty: keep base.n_components
  std::vector<double> ratios = {0.2, 0.4, 0.6, 0.8, 1.0};
  int folds = 5;                            ///< <= 1 or >= N: leave-one-out
  int n_points = 50;                        ///< output points of the RMS
  bool full_search = false;                 ///< false: coordinate descent from base (see docs)
  int coordinate_passes = 2;
  std::uint64_t fold_seed = 7;
};

struct TuneEntry {
  int n_basis;
  double ridge, obs_noise, gmm_reg;
  int n_components;
  double cv_rms;  ///< mean over held-out demos and ratios; +inf if some fold could not be trained
};

struct TuneResult {
  MipOptions best;             ///< base with the chosen values
  double best_rms = 0.0;
  std::vector<TuneEntry> evaluated;  ///< every configuration scored, in evaluation order
  double seconds = 0.0;
};

/// Chooses n_basis, ridge, obs_noise, gmm_reg (and n_components if the grid has values) by k-fold
/// CV prediction RMS of the robot trajectory over the grid's observation ratios. Deterministic.
/// Every other option (robot_start_noise, restarts, seed, ...) is taken from base.
TuneResult tune(const std::vector<apps::Demo>& demos, const MipOptions& base, const TuneGrid& grid = {});

std::string describe(const MipOptions& opt);

}  // namespace mf::mip
