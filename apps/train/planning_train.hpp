// Trainer, planning part (docs/training.md, docs/planning.md): the robot chain, the data-to-robot
// frame, robot paths for the final pose and the demo prior, the kernel-DMRL reward and the GRP
// matrices. Desktop code.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "train/model_writer.hpp"

namespace mf::apps {

struct TrainResult;
struct TrainOptions;

/// A serial arm: its chain (base first) and the frames of hand, wrist, elbow, shoulder.
struct RobotDescription {
  std::string name;
  format::ArmKind kind = format::ArmKind::kCartesian;
  std::vector<ChainFrame> chain;
  std::array<int, 4> points{{0, 0, 0, 0}};
  int joints() const;
};

/// Cartesian "robot": three prismatic joints along x, y, z with the given limits.
RobotDescription cartesian_robot(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper);

/// Fills the planning sections of res.model (and the robot paths). Uses opt.robot, or a
/// Cartesian robot spanning the data when opt.robot has no chain.
void train_planning(TrainResult& res, const TrainOptions& opt, const Capacities& caps);

/// Kernel DMRL (method.md): inducing points U and training pairs D (rows: k descriptor values,
/// then 3 robot coordinates, all scaled), product SE kernel. Returns alpha, the maximiser of
/// mu^T K_UU a - lambda/2 a^T K_UU a - beta/2 a^T a with mu = mean over D of k(U, d):
/// alpha = (lambda K_UU + beta I)^-1 K_UU mu.
Eigen::VectorXd dmrl_fit(const Eigen::MatrixXd& U, const Eigen::MatrixXd& D, int k, double len_phi, double len_x,
                         double lambda, double beta);
Eigen::MatrixXd dmrl_kernel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, int k, double len_phi, double len_x);

/// Desktop forward kinematics / IK over a RobotDescription through the core's Chain.
class DesktopArm {
 public:
  explicit DesktopArm(const RobotDescription& r);
  int joints() const { return nj_; }
  Eigen::VectorXd rest() const;
  Eigen::VectorXd lower() const;
  Eigen::VectorXd upper() const;
  Eigen::Vector3d point(const Eigen::VectorXd& q, int a) const;  ///< a: 0 hand .. 3 shoulder
  /// IK of the hand toward x from q (in/out); returns the final error.
  double ik(const Eigen::Vector3d& x, Eigen::VectorXd& q, int iterations, double damping) const;
  double reach() const;

 private:
  std::vector<std::uint32_t> types_;
  std::vector<double> data_;
  int nj_ = 0, nf_ = 0;
  std::array<int, 4> points_{};
};

}  // namespace mf::apps
