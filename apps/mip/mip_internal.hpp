// The parts of the MIP baseline (mip.hpp), one concept a file, and what they share:
//   mip.cpp           options and demo checks, training (ProMP weights -> GMM -> the model's
//                     conditioning terms), shared linear algebra
//   promp.cpp         ProMP: the normalised basis, a trajectory's and a demo's weights
//   gmm.cpp           the Gaussian mixture over the weights: EM with k-means++ restarts
//   conditioning.cpp  prediction: MAP duration, conditioning on the human and the robot start, RMS
//   tune.cpp          the k-fold cross-validated choice of the options
// Internal to apps/mip. Desktop code: allocates, throws mf::apps::Error.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "mip/mip.hpp"

namespace mf::mip::detail {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kLog2Pi = 1.8378770664093454835606594728112;

/// Throws apps::Error("mip: " + what).
[[noreturn]] void bad(const std::string& what);
inline bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }
double log_sum_exp(const VectorXd& v);
/// Cholesky with a jitter fallback (relative to the mean diagonal); throws naming `what`.
Eigen::LLT<MatrixXd> robust_llt(const MatrixXd& A, const char* what);
double llt_logdet(const Eigen::LLT<MatrixXd>& llt);
MatrixXd spd_inverse(const Eigen::LLT<MatrixXd>& llt, Eigen::Index n);

/// Why these options cannot train a model ("" when they can); validate_options throws it.
std::string options_problem(const MipOptions& o);
void validate_options(const MipOptions& o);
/// Why train_from_weights would refuse N demos with weights W and these options ("" when it trains).
std::string fit_problem(std::size_t N, const MatrixXd& W, const MipOptions& o);
void validate_demo(const apps::Demo& d, std::size_t i);
/// Phase z = (t - t0) / duration of every sample of a demo.
std::vector<double> demo_phase(const apps::Demo& d);
/// Model from precomputed weights (rows of W in the order of demos).
Model train_from_weights(const std::vector<apps::Demo>& demos, const MatrixXd& W, const MipOptions& opt);
Prediction predict_impl(const Model& m, const Observation& obs, const std::vector<double>& output_phase,
                        double known_duration, double obs_noise, double robot_noise);
double rms_impl(const Model& m, const apps::Demo& d, double ratio, int n_points, double obs_noise, double robot_noise);

}  // namespace mf::mip::detail
