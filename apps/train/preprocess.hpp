// Preprocessing shared by the trainer, the evaluation and the tests: resampling onto the model
// grid and velocities, both through the core's own run-time code (GridResampler, fir_velocity)
// so that training and the controller see identical numbers; and the GP-derivative FIR weights.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mf::apps {

/// A trajectory on the model grid: positions and velocities, one row per grid sample.
struct GridTrajectory {
  Eigen::MatrixXd x;  ///< n x 3
  Eigen::MatrixXd v;  ///< n x 3
  double t0 = 0.0;    ///< time of the first grid sample
  int n() const { return static_cast<int>(x.rows()); }
};

/// Resamples (t, p) onto t0 + k dt (k = 0.. while <= t_last) with the core GridResampler.
Eigen::MatrixXd resample(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p, double dt);

/// Velocities of grid positions with the FIR table (w x w, row n-1 = n weights newest first),
/// exactly as the run-time recognizer computes them (core fir_velocity, causal).
Eigen::MatrixXd fir_velocities(const Eigen::MatrixXd& x, const Eigen::MatrixXd& fir);

/// FIR table of the derivative at the newest sample of a GP posterior mean (SE kernel in time,
/// lengthscale `len` seconds, noise-to-signal ratio `ratio`, prior mean = the window's mean),
/// for every window length n = 1..w at spacing dt. Each row sums to zero; row 0 is zero.
Eigen::MatrixXd velocity_fir(double dt, double len, double ratio, int w);

/// Chooses (len, ratio) for velocity_fir by maximising the GP log marginal likelihood of all
/// length-w windows of the given grid position tracks (all dimensions pooled, signal variance
/// profiled out). Grid: len in {1, 1.5, 2, 3, 4, 6} dt, ratio in {1e-4 .. 1e-1}.
struct VelocityHyper {
  double len = 0, ratio = 0, lml = 0;
};
VelocityHyper fit_velocity_hyper(const std::vector<Eigen::MatrixXd>& tracks, double dt, int w);

}  // namespace mf::apps
