// The Gaussian mixture over the joint ProMP weights: EM from k-means++ seeds, restarts,
// covariances regularised relative to the data variance (docs/mip.md).
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "common/error.hpp"
#include "common/kmeans.hpp"
#include "common/random.hpp"
#include "mip/mip_internal.hpp"

namespace mf::mip {

using namespace detail;

namespace {

// Internal per-component log densities of the rows of X: N x K.
MatrixXd component_log_density(const MatrixXd& X, const Gmm& g) {
  const auto N = X.rows();
  const auto D = X.cols();
  const auto K = static_cast<Eigen::Index>(g.pi.size());
  MatrixXd lp(N, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const Eigen::LLT<MatrixXd> llt = robust_llt(g.sigma[ku], "GMM covariance");
    const double ld = llt_logdet(llt);
    MatrixXd Z = (X.rowwise() - g.mu[ku].transpose()).transpose();  // D x N
    llt.matrixL().solveInPlace(Z);
    const VectorXd maha = Z.colwise().squaredNorm().transpose();
    const double lpi = g.pi[ku] > 0.0 ? std::log(g.pi[ku]) : -std::numeric_limits<double>::infinity();
    lp.col(k) = (-0.5 * (static_cast<double>(D) * kLog2Pi + ld) + lpi) - 0.5 * maha.array();
  }
  return lp;
}

// E-step: responsibilities and per-point log-likelihood; returns the total log-likelihood.
double e_step(const MatrixXd& X, const Gmm& g, MatrixXd& resp, VectorXd& point_ll) {
  const MatrixXd lp = component_log_density(X, g);
  resp.resize(lp.rows(), lp.cols());
  point_ll.resize(lp.rows());
  for (Eigen::Index i = 0; i < lp.rows(); ++i) {
    const VectorXd row = lp.row(i).transpose();
    const double l = log_sum_exp(row);
    point_ll(i) = l;
    resp.row(i) = (row.array() - l).exp().matrix().transpose();
  }
  return point_ll.sum();
}

void m_step(const MatrixXd& X, const MatrixXd& resp, const VectorXd& point_ll, const GmmOptions& opt,
            const VectorXd& reg_scale, Gmm& g) {
  const auto N = X.rows();
  const auto D = X.cols();
  const auto K = resp.cols();
  const double Nd = static_cast<double>(N);
  g.pi.assign(static_cast<std::size_t>(K), 0.0);
  g.mu.resize(static_cast<std::size_t>(K));
  g.sigma.resize(static_cast<std::size_t>(K));
  std::vector<bool> taken(static_cast<std::size_t>(N), false);
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const double Nk = resp.col(k).sum();
    if (!(Nk > 1e-10 * Nd)) {
      // Dead component: re-seed at the worst-explained point not used by another re-seed.
      Eigen::Index worst = -1;
      for (Eigen::Index i = 0; i < N; ++i)
        if (!taken[static_cast<std::size_t>(i)] && (worst < 0 || point_ll(i) < point_ll(worst))) worst = i;
      if (worst < 0) worst = 0;
      taken[static_cast<std::size_t>(worst)] = true;
      g.pi[ku] = 1.0 / Nd;
      g.mu[ku] = X.row(worst).transpose();
      g.sigma[ku] = reg_scale.asDiagonal();
      continue;
    }
    g.pi[ku] = Nk / Nd;
    const VectorXd mu = X.transpose() * resp.col(k) / Nk;
    const MatrixXd Xc = X.rowwise() - mu.transpose();
    const MatrixXd Xw = Xc.array().colwise() * resp.col(k).array().sqrt();
    MatrixXd S = MatrixXd::Zero(D, D);
    S.selfadjointView<Eigen::Lower>().rankUpdate(Xw.transpose(), 1.0 / Nk);
    S = S.selfadjointView<Eigen::Lower>();
    if (opt.shrink > 0.0) {
      const VectorXd dg = S.diagonal();
      S *= (1.0 - opt.shrink);
      S.diagonal() = dg;
    }
    S.diagonal() += opt.reg * reg_scale;
    g.mu[ku] = mu;
    g.sigma[ku] = std::move(S);
  }
  const double total = std::accumulate(g.pi.begin(), g.pi.end(), 0.0);
  for (auto& p : g.pi) p /= total;
}

}  // namespace

Gmm fit_gmm(const MatrixXd& X, const GmmOptions& opt, const VectorXd& reg_scale_in) {
  const auto N = X.rows();
  const auto D = X.cols();
  if (opt.n_components < 1) bad("GMM: n_components must be >= 1");
  if (opt.restarts < 1 || opt.max_iter < 1) bad("GMM: restarts and max_iter must be >= 1");
  if (!(opt.reg > 0.0) || !std::isfinite(opt.reg)) bad("GMM: reg must be > 0");
  if (!(opt.shrink >= 0.0 && opt.shrink <= 1.0)) bad("GMM: shrink must be in [0, 1]");
  const Eigen::Index K = opt.n_components;
  if (N < 2 * K || N < 2)
    bad("GMM: too few samples (" + std::to_string(N) + ") for " + std::to_string(K) + " components (need >= " +
        std::to_string(std::max<Eigen::Index>(2 * K, 2)) + ")");
  if (D < 1) bad("GMM: data has no columns");
  if (!X.allFinite()) bad("GMM: non-finite data");
  VectorXd reg_scale = reg_scale_in;
  if (reg_scale.size() == 0) {
    const VectorXd mean = X.colwise().mean().transpose();
    double vm = ((X.rowwise() - mean.transpose()).colwise().squaredNorm() / static_cast<double>(N)).mean();
    if (!(vm > 0.0) || !std::isfinite(vm)) vm = 1.0;
    reg_scale = VectorXd::Constant(D, vm);
  }
  if (reg_scale.size() != D || !reg_scale.allFinite() || !(reg_scale.minCoeff() > 0.0))
    bad("GMM: reg_scale must have one positive entry per column");

  Gmm best;
  bool have = false;
  for (int rs = 0; rs < opt.restarts; ++rs) {
    apps::SplitMix64 rng(opt.seed + 0x632be59bd9b4e019ULL * static_cast<std::uint64_t>(rs + 1));
    const std::vector<int> assign = apps::kmeans(X, static_cast<int>(K), rng, apps::KMeansOptions{1, 100}).assignment;
    MatrixXd resp = MatrixXd::Zero(N, K);
    for (Eigen::Index i = 0; i < N; ++i) resp(i, assign[static_cast<std::size_t>(i)]) = 1.0;
    VectorXd point_ll = VectorXd::Zero(N);
    Gmm g;
    m_step(X, resp, point_ll, opt, reg_scale, g);
    double ll = -std::numeric_limits<double>::infinity();
    int it = 0;
    for (; it < opt.max_iter; ++it) {
      const double nll = e_step(X, g, resp, point_ll);
      if (!std::isfinite(nll)) throw apps::Error("mip: GMM log-likelihood is not finite");
      const bool done = std::isfinite(ll) && std::abs(nll - ll) <= opt.tol * (1.0 + std::abs(nll));
      ll = nll;
      if (done) break;
      m_step(X, resp, point_ll, opt, reg_scale, g);
    }
    g.resp = resp;
    g.log_likelihood = ll;
    g.iterations = it;
    g.restart = rs;
    if (!have || g.log_likelihood > best.log_likelihood) {
      best = std::move(g);
      have = true;
    }
  }
  return best;
}

}  // namespace mf::mip
