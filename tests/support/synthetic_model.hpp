// Test support: a small model built from known synthetic trajectories (no trainer pipeline),
// keeping the raw training data so tests can compute everything again with dense references.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "train/model_writer.hpp"
#include "train/preprocess.hpp"

namespace mf::test {

struct Track {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p;
};

/// A curved 3-D path of one of several families, traversed with speed profile `warp`
/// (0 = uniform, > 0 = ease-in-out of that strength), duration `dur` seconds at rate hz.
inline Track family_track(int family, double dur, double hz, double warp, double offset, double t0 = 0.0) {
  Track tr;
  const int n = static_cast<int>(std::floor(dur * hz)) + 1;
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / (n - 1);
    double s = u;
    if (warp > 0) s = u - warp * std::sin(2 * M_PI * u) / (2 * M_PI);  // monotone for warp < 1
    Eigen::Vector3d p;
    switch (family % 3) {
      case 0: p = Eigen::Vector3d(0.3 * s, 0.1 * std::sin(M_PI * s), 0.05 * s); break;
      case 1: p = Eigen::Vector3d(0.15, 0.3 * s - 0.15, 0.08 * std::sin(M_PI * s)); break;
      default: p = Eigen::Vector3d(0.2 * std::cos(M_PI * s), 0.2 * std::sin(M_PI * s), 0.1); break;
    }
    p += Eigen::Vector3d(offset, -offset, 0.5 * offset);
    tr.t.push_back(t0 + i / hz);
    tr.p.push_back(p);
  }
  return tr;
}

struct SyntheticModel {
  apps::TrainedModel model;
  std::vector<Eigen::MatrixXd> cluster_X, cluster_Y;  // raw GP training data per cluster
  std::vector<Eigen::MatrixXd> demo_X, demo_Y;
  double dt = 0.1;
};

/// Three families, `per_family` demos each; cluster GP = pooled demos of a family (all points,
/// subsampled by stride if above `max_cluster_points`).
inline SyntheticModel make_synthetic_model(int per_family, int max_cluster_points, int max_demo_points, int steps,
                                           int vel_window = 5) {
  SyntheticModel s;
  apps::TrainedModel& m = s.model;
  m.rate = 10.0;
  s.dt = 0.1;
  m.gp_lengthscale = 0.08;
  m.gp_noise_var = 0.01;
  m.demo_gp_lengthscale = 0.08;
  m.demo_gp_noise_var = 0.01;
  m.dcos_eps = 0.02;
  m.vel_fir = apps::velocity_fir(s.dt, 0.2, 1e-3, vel_window);
  for (int f = 0; f < 3; ++f) {
    std::vector<Eigen::Vector3d> px, pv;
    for (int j = 0; j < per_family; ++j) {
      const Track tr = family_track(f, 2.0 + 0.5 * j, 10.0, 0.3 * j, 0.01 * j);
      Eigen::MatrixXd x = apps::resample(tr.t, tr.p, s.dt);
      Eigen::MatrixXd v = apps::fir_velocities(x, m.vel_fir);
      const int n = static_cast<int>(x.rows());
      const int keep = std::min(n, max_demo_points);
      Eigen::MatrixXd dx(keep, 3), dv(keep, 3);
      for (int i = 0; i < keep; ++i) {
        const int src = static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / std::max(1, keep - 1)));
        dx.row(i) = x.row(src);
        dv.row(i) = v.row(src);
      }
      s.demo_X.push_back(dx);
      s.demo_Y.push_back(dv);
      m.demos.push_back(apps::fit_gp(dx, dv, m.demo_gp_lengthscale, 1.0, m.demo_gp_noise_var));
      m.demo_cluster.push_back(f);
      Eigen::MatrixXd path(steps, 3);
      for (int t = 0; t < steps; ++t) path.row(t) = Eigen::RowVector3d(0.5 + 0.1 * f, -0.3, 0.1 + 0.2 * t / (steps - 1.0));
      m.demo_robot_path.push_back(path);
      m.demo_final_pos.push_back(path.row(steps - 1).transpose());
      m.demo_final_vel.push_back(Eigen::Vector3d(0, 0, 0.2));
      for (int i = 0; i < n; ++i) {
        px.push_back(x.row(i).transpose());
        pv.push_back(v.row(i).transpose());
      }
    }
    const int total = static_cast<int>(px.size());
    const int keep = std::min(total, max_cluster_points);
    Eigen::MatrixXd X(keep, 3), Y(keep, 3);
    for (int i = 0; i < keep; ++i) {
      const int src = static_cast<int>(static_cast<long>(i) * total / keep);
      X.row(i) = px[static_cast<std::size_t>(src)].transpose();
      Y.row(i) = pv[static_cast<std::size_t>(src)].transpose();
    }
    s.cluster_X.push_back(X);
    s.cluster_Y.push_back(Y);
    m.clusters.push_back(apps::fit_gp(X, Y, m.gp_lengthscale, 1.0, m.gp_noise_var));
    m.cluster_labels.push_back("family" + std::to_string(f));
  }
  return s;
}

/// Model bytes in a buffer aligned for in-place use.
struct AlignedBytes {
  std::vector<std::uint64_t> storage;
  std::size_t size = 0;
  explicit AlignedBytes(const std::vector<unsigned char>& b) : storage((b.size() + 7) / 8 + 8), size(b.size()) {
    std::memcpy(data(), b.data(), b.size());
  }
  unsigned char* data() {
    auto p = reinterpret_cast<std::uintptr_t>(storage.data());
    return reinterpret_cast<unsigned char*>((p + 63) / 64 * 64);
  }
};

}  // namespace mf::test
