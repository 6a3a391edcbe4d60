// Test support: the synthetic model of synthetic_model.hpp with planning and partner-prediction
// sections, built without the trainer pipeline: a Cartesian robot, a zero reward, a GRP with a
// small diagonal covariance, and every demo from its onset (the recognizer's rule on its stream)
// with a partner path that is an affine function of its human path, so that conditioning on
// the observed human has something to find. Each demo's stream is the family track after
// kRestPrefix grid samples at rest at its start.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "motionflow/model.hpp"
#include "support/synthetic_model.hpp"
#include "train/planning_train.hpp"
#include "train/preprocess.hpp"
#include "train/trainer.hpp"

namespace mf::test {

constexpr int kRestPrefix = 5;

/// The partner's position for a human position (robot frame): scaled, mirrored, offset.
inline Eigen::RowVector3d partner_of(const Eigen::RowVector3d& h) {
  return Eigen::RowVector3d(0.6 + 1.5 * h(0), -0.2 - 2.0 * h(1), 0.3 + 1.2 * h(2));
}

struct SyntheticPlanning {
  SyntheticModel syn;                ///< syn.model has the planning sections
  std::vector<Track> streams;        ///< each demo's hand stream: rest, then its track
  std::vector<Eigen::MatrixXd> partner;  ///< each demo's partner on its stream's grid (robot frame)
  std::vector<int> onset;            ///< grid index of each demo's onset in its stream
};

/// `per_family` demos of each of the three families (see make_synthetic_model), for a preset
/// with `steps` plan steps and `features` reward features (clusters capacity + 3).
inline SyntheticPlanning make_synthetic_planning(int per_family, int max_cluster_points, int max_demo_points, int steps,
                                                 int features, int vel_window = 5) {
  SyntheticPlanning s;
  s.syn = make_synthetic_model(per_family, max_cluster_points, max_demo_points, steps, vel_window);
  apps::TrainedModel& m = s.syn.model;
  const double dt = s.syn.dt;
  const double onset_speed = m.rest_gate > 0 ? m.rest_gate : m.dcos_eps;
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < per_family; ++j) {
      // The same tracks as make_synthetic_model, after a rest.
      const Track mv = family_track(f, 2.0 + 0.5 * j, 10.0, 0.3 * j, 0.01 * j, kRestPrefix * dt);
      Track tr;
      for (int r = 0; r < kRestPrefix; ++r) {
        tr.t.push_back(r * dt);
        tr.p.push_back(mv.p.front());
      }
      tr.t.insert(tr.t.end(), mv.t.begin(), mv.t.end());
      tr.p.insert(tr.p.end(), mv.p.begin(), mv.p.end());
      const Eigen::MatrixXd x = apps::resample(tr.t, tr.p, dt);
      const Eigen::MatrixXd v = apps::fir_velocities(x, m.vel_fir);
      const Eigen::Index n = x.rows();
      Eigen::Index on = 0;
      while (on < n && v.row(on).norm() < onset_speed) ++on;
      Eigen::MatrixXd r(n, 3);
      for (Eigen::Index i = 0; i < n; ++i) r.row(i) = partner_of(x.row(i));
      m.demo_onset.push_back(static_cast<double>(on) * dt);
      m.demo_motion_duration.push_back(static_cast<double>(n - 1 - on) * dt);
      m.demo_human_motion.push_back(apps::normalised_path(x.bottomRows(n - on), steps));
      m.demo_robot_motion.push_back(apps::normalised_path(r.bottomRows(n - on), steps));
      s.streams.push_back(tr);
      s.partner.push_back(r);
      s.onset.push_back(static_cast<int>(on));
    }
  m.has_planning = true;
  const apps::RobotDescription robot = apps::cartesian_robot(Eigen::Vector3d(-2, -2, -2), Eigen::Vector3d(2, 2, 2));
  m.chain = robot.chain;
  m.arm = robot.kind;
  m.arm_points = robot.points;
  m.reward_min = Eigen::VectorXd::Zero(features);
  m.reward_max = Eigen::VectorXd::Ones(features);
  m.reward_inducing = Eigen::MatrixXd::Zero(1, features);
  m.reward_alpha = Eigen::VectorXd::Zero(1);
  m.grp_mean_weights = Eigen::MatrixXd::Zero(steps, 3);
  for (int t = 0; t < steps; ++t) {
    const double u = t / (steps - 1.0);
    m.grp_mean_weights.row(t) = Eigen::RowVector3d(1 - u, 0, u);
  }
  m.grp_cov_factor = 0.01 * Eigen::MatrixXd::Identity(steps, steps);
  m.predict_temp = 0.1;
  return s;
}

/// A TrainedModel serialised for Cfg and loaded in place (the bytes live with the view).
template <class Cfg>
struct LoadedModel {
  std::unique_ptr<AlignedBytes> bytes;
  std::unique_ptr<Model<Cfg>> model = std::make_unique<Model<Cfg>>();
  explicit LoadedModel(const apps::TrainedModel& m) {
    bytes = std::make_unique<AlignedBytes>(
        apps::serialize_model(m, apps::Capacities::of<Cfg>("test"), static_cast<int>(sizeof(typename Cfg::Scalar))));
    status = load_model<Cfg>(bytes->data(), bytes->size, model.get());
  }
  Status status = Status::kNotReady;
};

}  // namespace mf::test
