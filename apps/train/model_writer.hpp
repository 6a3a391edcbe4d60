// The trained model in desktop form (dynamic Eigen, double) and its serialisation to the binary
// model file of docs/model-format.md for a chosen preset (capacities) and scalar type.
// Apps only: allocates, throws mf::apps::ModelError with a clear message.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/model_io.hpp"
#include "motionflow/config.hpp"
#include "motionflow/model_format.hpp"

namespace mf::apps {


struct GpData {
  Eigen::MatrixXd X;      ///< n x 3 inputs
  Eigen::MatrixXd alpha;  ///< n x 3
  Eigen::MatrixXd L;      ///< n x n lower Cholesky factor of K + sw2 I
  int n() const { return static_cast<int>(X.rows()); }
};

/// One frame of a serial chain (robot base first). Origin: parent -> this frame at q = 0.
struct ChainFrame {
  std::string name;        ///< child link name
  std::string joint_name;  ///< the joint into this frame (URDF joint name)
  format::FrameType type = format::FrameType::kFixed;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0, upper = 0, rest = 0, gain = 0;
};

/// The model file's kChainStride values of one frame (rotation, translation, axis, limits, rest, gain).
void pack_chain_frame(const ChainFrame& f, double* out);

struct TrainedModel {
  // Recognition.
  double rate = 10.0;
  double gp_lengthscale = 0.1, gp_signal_var = 1.0, gp_noise_var = 0.01;
  double demo_gp_lengthscale = 0.1, demo_gp_signal_var = 1.0, demo_gp_noise_var = 0.01;
  double dcos_eps = 1e-3;
  double vel_lengthscale = 0.0, vel_noise_var = 0.0;
  Eigen::MatrixXd vel_fir;  ///< w x w, row n-1 holds n weights (newest first)
  std::vector<GpData> clusters;
  std::vector<std::string> cluster_labels;  ///< may be empty strings
  std::vector<GpData> demos;
  std::vector<int> demo_cluster;
  std::vector<Eigen::MatrixXd> demo_robot_path;  ///< T x 3 each (robot frame, normalised time)
  std::vector<Eigen::Vector3d> demo_final_pos, demo_final_vel;
  double mean_duration = 0.0;
  double demo_weight_temp = 1.0;
  int window = 0;  ///< default recognition window (grid samples); 0 = the preset's kWindow
  double rest_gate = 0.0;  ///< rest speed of the recognizer's gate (0: off, the paper)

  // Planning (written when has_planning).
  bool has_planning = false;
  Eigen::VectorXd reward_min, reward_max;  ///< F each
  Eigen::MatrixXd reward_inducing;         ///< n_u x F (scaled)
  Eigen::VectorXd reward_alpha;            ///< n_u
  double reward_len_phi = 0.5, reward_len_x = 0.2, reward_lambda = 1e-2, reward_beta = 1e-3;
  Eigen::MatrixXd grp_mean_weights;  ///< T x 3
  Eigen::MatrixXd grp_cov_factor;    ///< T x T lower
  double grp_eps = 0.01, grp_lengthscale = 0.0, grp_noise_var = 0.0;
  std::vector<ChainFrame> chain;
  format::ArmKind arm = format::ArmKind::kCartesian;
  std::array<int, 4> arm_points{{0, 0, 0, 0}};  ///< hand, wrist, elbow, shoulder frames
  int ik_iterations = 40;
  double ik_damping = 0.05;
  double obs_alpha = 100.0, obs_beta = -12.8, obs_gamma = 5.73e-9, obs_epsilon = 1e-6;
  double ess_fraction = 0.1;
  double reward_weight = 1.0;  ///< weight of R in the plan's sample scores (trained by leave-one-out)
  double data_to_robot_scale = 1.0;
  Eigen::Matrix3d data_to_robot_R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d data_to_robot_t = Eigen::Vector3d::Zero();
  // Partner prediction (planning group; predictor.hpp): each demo from its human onset to its end.
  std::vector<Eigen::MatrixXd> demo_human_motion;  ///< T x 3 each (data frame, normalised phase)
  std::vector<Eigen::MatrixXd> demo_robot_motion;  ///< T x 3 each (robot frame, same phases)
  std::vector<double> demo_onset, demo_motion_duration;  ///< s
  std::vector<double> demo_duration;  ///< s, each demo's recording (first to last sample); empty: onset + motion
  double predict_ridge = 1.0, predict_temp = 1.0, predict_shape = 0.0;
  int motion_pause = 0;  ///< grid samples; 0: a pause never starts a new motion
  int switch_window = 0;  ///< grid samples of the change-of-intention rule; 0 off
#ifdef MF_MODEL_TEST_SECTION
  std::vector<double> test_section;  ///< test builds: format::SectionId::kTestSection (2 K values)
#endif
};

/// Serialises for the given capacities and scalar size (4 = float, 8 = double). Throws
/// ModelError naming the capacity that cannot hold the model.
std::vector<unsigned char> serialize_model(const TrainedModel& m, const Capacities& caps, int scalar_bytes);

/// Fits a GP flow model: inputs X (n x 3), outputs Y (n x 3), SE kernel. Throws if the kernel
/// matrix is not positive definite.
GpData fit_gp(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, double lengthscale, double signal_var, double noise_var);


}  // namespace mf::apps
