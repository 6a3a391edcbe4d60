#include "train/preprocess.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/error.hpp"
#include "motionflow/motion_stream.hpp"

namespace mf::apps {

Eigen::MatrixXd resample(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p, double dt) {
  if (t.size() != p.size() || t.empty()) throw Error("resample: empty or mismatched input");
  mf::GridResampler<double, 3> rs;
  rs.reset(dt);
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < t.size(); ++i)
    rs.push(t[i], p[i].data(), [&](const double* x) { out.emplace_back(x[0], x[1], x[2]); });
  Eigen::MatrixXd m(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
  return m;
}

Eigen::MatrixXd fir_velocities(const Eigen::MatrixXd& x, const Eigen::MatrixXd& fir) {
  const int w = static_cast<int>(fir.rows());
  std::vector<double> table(static_cast<std::size_t>(w * w));
  for (int r = 0; r < w; ++r)
    for (int c = 0; c < w; ++c) table[static_cast<std::size_t>(r * w + c)] = fir(r, c);
  std::vector<double> ring(static_cast<std::size_t>(w * 3), 0.0);
  auto* hist = reinterpret_cast<double(*)[3]>(ring.data());
  Eigen::MatrixXd v(x.rows(), 3);
  int newest = w - 1, count = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    newest = (newest + 1) % w;
    for (int c = 0; c < 3; ++c) hist[newest][c] = x(i, c);
    if (count < w) ++count;
    double vv[3];
    mf::fir_velocity<double, 3>(table.data(), w, hist, newest, count, vv);
    for (int c = 0; c < 3; ++c) v(i, c) = vv[c];
  }
  return v;
}

namespace {
// Times of a window of n samples, newest first: 0, -dt, -2dt, ...
Eigen::MatrixXd time_kernel(int n, double dt, double len, double ratio) {
  Eigen::MatrixXd K(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double d = (i - j) * dt;
      K(i, j) = std::exp(-d * d / (2 * len * len));
    }
  K.diagonal().array() += ratio;
  return K;
}
}  // namespace

Eigen::MatrixXd velocity_fir(double dt, double len, double ratio, int w) {
  Eigen::MatrixXd fir = Eigen::MatrixXd::Zero(w, w);
  for (int n = 2; n <= w; ++n) {
    const Eigen::MatrixXd K = time_kernel(n, dt, len, ratio);
    Eigen::VectorXd kd(n);  // d/dt k(t, t_j) at t = 0, t_j = -j dt
    for (int j = 0; j < n; ++j) {
      const double tj = -j * dt;
      kd(j) = std::exp(-tj * tj / (2 * len * len)) * (tj / (len * len));
    }
    Eigen::VectorXd a = K.llt().solve(kd);  // v = a^T (x - mean(x))
    const double s = a.sum();
    for (int j = 0; j < n; ++j) fir(n - 1, j) = a(j) - s / n;
  }
  return fir;
}

VelocityHyper fit_velocity_hyper(const std::vector<Eigen::MatrixXd>& tracks, double dt, int w) {
  static const double lens[] = {1.0, 1.5, 2.0, 3.0, 4.0, 6.0};
  static const double ratios[] = {1e-4, 1e-3, 1e-2, 1e-1};
  VelocityHyper best;
  best.lml = -std::numeric_limits<double>::infinity();
  for (double lf : lens)
    for (double r : ratios) {
      const double len = lf * dt;
      // Centring by the window mean: work in the (w-1)-dim complement of the constant vector.
      Eigen::MatrixXd K = time_kernel(w, dt, len, r);
      Eigen::MatrixXd C = Eigen::MatrixXd::Identity(w, w) - Eigen::MatrixXd::Constant(w, w, 1.0 / w);
      Eigen::MatrixXd Kc = C * K * C + Eigen::MatrixXd::Constant(w, w, 1.0 / w);  // full rank, same on centred data
      Eigen::LLT<Eigen::MatrixXd> llt(Kc);
      if (llt.info() != Eigen::Success) continue;
      double logdet = 0;
      for (int i = 0; i < w; ++i) logdet += 2 * std::log(llt.matrixL()(i, i));
      double quad = 0;
      long count = 0;
      for (const auto& x : tracks) {
        for (Eigen::Index s = 0; s + w <= x.rows(); ++s)
          for (int c = 0; c < 3; ++c) {
            Eigen::VectorXd y = x.block(s, c, w, 1);
            y.array() -= y.mean();
            quad += y.dot(llt.solve(y));
            ++count;
          }
      }
      if (count == 0) continue;
      const double nobs = static_cast<double>(count) * (w - 1);
      const double s2 = std::max(quad / nobs, 1e-300);
      const double lml = -0.5 * (nobs * std::log(s2) + static_cast<double>(count) * logdet + nobs);
      if (lml > best.lml) best = VelocityHyper{len, r, lml};
    }
  if (!(best.len > 0)) throw Error("no trajectory is long enough for the velocity window");
  return best;
}

}  // namespace mf::apps
