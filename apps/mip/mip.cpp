// Mixture of interaction primitives. Formulas: docs/mip.md.
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "common/error.hpp"
#include "common/kmeans.hpp"
#include "common/random.hpp"

namespace mf::mip {
namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;

using Eigen::MatrixXd;
using Eigen::VectorXd;

[[noreturn]] void bad(const std::string& what) { throw apps::Error("mip: " + what); }

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

double log_sum_exp(const VectorXd& v) {
  const double m = v.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((v.array() - m).exp().sum());
}

// Cholesky with a jitter fallback (relative to the mean diagonal) for matrices that are SPD in
// exact arithmetic but lose it to rounding.
Eigen::LLT<MatrixXd> robust_llt(const MatrixXd& A, const char* what) {
  Eigen::LLT<MatrixXd> llt(A);
  if (llt.info() == Eigen::Success) return llt;
  const double scale = std::max(A.diagonal().cwiseAbs().mean(), std::numeric_limits<double>::min());
  for (double j = 1e-12; j <= 1e-6; j *= 100.0) {
    MatrixXd B = A;
    B.diagonal().array() += j * scale;
    llt.compute(B);
    if (llt.info() == Eigen::Success) return llt;
  }
  throw apps::Error(std::string("mip: Cholesky failed (") + what + ")");
}

double llt_logdet(const Eigen::LLT<MatrixXd>& llt) {
  return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
}

// Why these options cannot train a model ("" when they can).
std::string options_problem(const MipOptions& o) {
  if (o.n_basis < 1) return "n_basis must be >= 1";
  if (!(o.basis_width > 0.0) || !std::isfinite(o.basis_width)) return "basis_width must be > 0";
  if (!(o.ridge >= 0.0) || !std::isfinite(o.ridge)) return "ridge must be >= 0";
  if (o.n_components < 1) return "n_components must be >= 1";
  if (o.em_restarts < 1) return "em_restarts must be >= 1";
  if (o.em_max_iter < 1) return "em_max_iter must be >= 1";
  if (!(o.em_tol >= 0.0)) return "em_tol must be >= 0";
  if (!(o.gmm_reg > 0.0) || !std::isfinite(o.gmm_reg)) return "gmm_reg must be > 0";
  if (!(o.gmm_shrink >= 0.0 && o.gmm_shrink <= 1.0)) return "gmm_shrink must be in [0, 1]";
  if (!(o.obs_noise > 0.0) || !std::isfinite(o.obs_noise)) return "obs_noise must be > 0";
  if (!(o.robot_start_noise > 0.0) || !std::isfinite(o.robot_start_noise)) return "robot_start_noise must be > 0";
  if (o.n_speed_candidates < 1) return "n_speed_candidates must be >= 1";
  if (!(o.speed_range_widen >= 0.0) || !std::isfinite(o.speed_range_widen)) return "speed_range_widen must be >= 0";
  return {};
}

void validate_options(const MipOptions& o) {
  if (const std::string p = options_problem(o); !p.empty()) bad(p);
}

// Why train_from_weights would refuse N demos with weights W and these options ("" when it
// trains): what tune() checks before it fits a fold, so that a configuration a fold cannot train
// is skipped without an exception.
std::string fit_problem(std::size_t N, const MatrixXd& W, const MipOptions& o) {
  if (std::string p = options_problem(o); !p.empty()) return p;
  const auto K = static_cast<std::size_t>(o.n_components);
  if (N < 2 * K || N < 2) return "too few demos (" + std::to_string(N) + ") for " + std::to_string(K) + " components";
  if (!W.allFinite()) return "GMM: non-finite data";
  return {};
}

void validate_demo(const apps::Demo& d, std::size_t i) {
  const std::string who = "demo " + std::to_string(i) + (d.id.empty() ? "" : " ('" + d.id + "')");
  if (d.t.size() < 2) bad(who + " has fewer than 2 samples");
  if (d.h.size() != d.t.size()) bad(who + ": human samples and times differ in number");
  if (d.r.size() != d.t.size()) bad(who + ": robot samples missing or differ in number from times");
  for (std::size_t j = 0; j < d.t.size(); ++j) {
    if (!std::isfinite(d.t[j]) || !finite3(d.h[j]) || !finite3(d.r[j]))
      bad(who + ": non-finite value at sample " + std::to_string(j));
    if (j > 0 && !(d.t[j] > d.t[j - 1])) bad(who + ": times not strictly increasing at sample " + std::to_string(j));
  }
  if (!(d.duration() > 0.0)) bad(who + " has zero duration");
}

std::vector<double> demo_phase(const apps::Demo& d) {
  std::vector<double> z(d.t.size());
  const double T = d.duration();
  for (std::size_t j = 0; j < d.t.size(); ++j) z[j] = (d.t[j] - d.t.front()) / T;
  return z;
}

// Pooled per-axis variance of a set of 3-D samples, averaged over the axes.
double pooled_variance(const std::vector<apps::Demo>& demos, bool robot) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero(), s2 = Eigen::Vector3d::Zero();
  double n = 0.0;
  Eigen::Vector3d ref = robot ? demos.front().r.front() : demos.front().h.front();  // shift for accuracy
  for (const auto& d : demos)
    for (const auto& p : (robot ? d.r : d.h)) {
      const Eigen::Vector3d q = p - ref;
      s += q;
      s2 += q.cwiseProduct(q);
      n += 1.0;
    }
  const Eigen::Vector3d mean = s / n;
  const double v = (s2 / n - mean.cwiseProduct(mean)).mean();
  return (v > 0.0 && std::isfinite(v)) ? v : 1.0;
}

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

MatrixXd spd_inverse(const Eigen::LLT<MatrixXd>& llt, Eigen::Index n) {
  MatrixXd inv = llt.solve(MatrixXd::Identity(n, n));
  return 0.5 * (inv + inv.transpose());
}

// Model from precomputed weights (rows of W in the order of demos).
Model train_from_weights(const std::vector<apps::Demo>& demos, const MatrixXd& W, const MipOptions& opt) {
  validate_options(opt);
  const auto N = demos.size();
  const auto K = static_cast<std::size_t>(opt.n_components);
  if (N < 2 * K || N < 2)
    bad("too few demos (" + std::to_string(N) + ") for " + std::to_string(K) +
        " components: need at least " + std::to_string(std::max<std::size_t>(2 * K, 2)));
  Model m;
  m.opt = opt;
  m.n_basis = opt.n_basis;
  m.weights = W;
  m.var_h = pooled_variance(demos, false);
  m.var_r = pooled_variance(demos, true);

  // Durations, speed prior, duration grid.
  m.durations.resize(N);
  double smean = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    m.durations[i] = demos[i].duration();
    smean += 1.0 / m.durations[i];
  }
  smean /= static_cast<double>(N);
  double svar = 0.0;
  for (double T : m.durations) svar += (1.0 / T - smean) * (1.0 / T - smean);
  svar /= static_cast<double>(N - 1);
  m.speed_mean = smean;
  m.speed_std = std::max(std::sqrt(svar), 0.05 * smean);
  const double tmin = *std::min_element(m.durations.begin(), m.durations.end());
  const double tmax = *std::max_element(m.durations.begin(), m.durations.end());
  const double tmean = std::accumulate(m.durations.begin(), m.durations.end(), 0.0) / static_cast<double>(N);
  const double widen = opt.speed_range_widen * std::max(tmax - tmin, 0.1 * tmean);
  const double lo = std::max(tmin - widen, 0.5 * tmin);
  const double hi = tmax + widen;
  const int nc = opt.n_speed_candidates;
  m.candidate_durations.resize(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c)
    m.candidate_durations[static_cast<std::size_t>(c)] =
        nc == 1 ? tmean : lo + (hi - lo) * static_cast<double>(c) / static_cast<double>(nc - 1);

  // Ridge scale of the GMM: mean per-entry variance of the human weights on the human block, of
  // the robot weights on the robot block (scale-free and invariant to rotations of the frame).
  const Eigen::Index Dw = W.cols();
  const VectorXd mean = W.colwise().mean().transpose();
  const VectorXd colvar = (W.rowwise() - mean.transpose()).colwise().squaredNorm().transpose() / static_cast<double>(N);
  VectorXd v(Dw);
  for (Eigen::Index half = 0; half < 2; ++half) {
    double vm = colvar.segment(half * Dw / 2, Dw / 2).mean();
    if (!(vm > 0.0) || !std::isfinite(vm)) vm = 1.0;
    v.segment(half * Dw / 2, Dw / 2).setConstant(vm);
  }

  GmmOptions go;
  go.n_components = opt.n_components;
  go.restarts = opt.em_restarts;
  go.max_iter = opt.em_max_iter;
  go.tol = opt.em_tol;
  go.reg = opt.gmm_reg;
  go.shrink = opt.gmm_shrink;
  go.seed = opt.seed;
  m.gmm = fit_gmm(W, go, v);

  const Eigen::Index D = W.cols();
  const Eigen::Index DH = D / 2;
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::LLT<MatrixXd> llt = robust_llt(m.gmm.sigma[k], "component covariance");
    m.sigma_inv.push_back(spd_inverse(llt, D));
    m.logdet.push_back(llt_logdet(llt));
    const Eigen::LLT<MatrixXd> lh = robust_llt(m.gmm.sigma[k].topLeftCorner(DH, DH), "human block");
    m.sigma_hh_inv.push_back(spd_inverse(lh, DH));
    m.logdet_hh.push_back(llt_logdet(lh));
  }
  return m;
}

void validate_observation(const Observation& obs) {
  if (obs.t.empty()) bad("empty observation");
  if (obs.h.size() != obs.t.size()) bad("observation: positions and times differ in number");
  for (std::size_t j = 0; j < obs.t.size(); ++j) {
    if (!std::isfinite(obs.t[j]) || !finite3(obs.h[j])) bad("observation: non-finite value at sample " + std::to_string(j));
    if (j > 0 && !(obs.t[j] > obs.t[j - 1])) bad("observation: times not strictly increasing at sample " + std::to_string(j));
  }
  if (!finite3(obs.robot_start)) bad("observation: non-finite robot start position");
}

// Observed human samples placed at one candidate duration.
struct Placed {
  MatrixXd phi;  // n x B
  MatrixXd G;    // B x B, phi^T phi
  MatrixXd PtY;  // B x 3, phi^T y
};

Placed place(const std::vector<double>& tau, const MatrixXd& Y, double T, int B, double width) {
  std::vector<double> z(tau.size());
  for (std::size_t j = 0; j < tau.size(); ++j) z[j] = tau[j] / T;
  Placed p;
  p.phi = basis_matrix(z, B, width);
  p.G = p.phi.transpose() * p.phi;
  p.PtY = p.phi.transpose() * Y;
  return p;
}

// log N(y_H; A mu_H, A Sigma_HH A^T + s2 I) by the information form (docs/mip.md).
double human_log_marginal(const Model& m, std::size_t k, const Placed& p, const MatrixXd& Y, double s2) {
  const Eigen::Index B = m.n_basis;
  const VectorXd& mu = m.gmm.mu[k];
  MatrixXd P = m.sigma_hh_inv[k];
  VectorXd g(3 * B);
  for (Eigen::Index d = 0; d < 3; ++d) {
    P.block(d * B, d * B, B, B) += p.G / s2;
    g.segment(d * B, B) = (p.PtY.col(d) - p.G * mu.segment(d * B, B)) / s2;
  }
  const Eigen::LLT<MatrixXd> llt = robust_llt(P, "human posterior precision");
  const VectorXd delta = llt.solve(g);
  double res = 0.0;
  for (Eigen::Index d = 0; d < 3; ++d)
    res += (Y.col(d) - p.phi * (mu.segment(d * B, B) + delta.segment(d * B, B))).squaredNorm();
  const double quad = res / s2 + delta.dot(m.sigma_hh_inv[k] * delta);
  const double mobs = 3.0 * static_cast<double>(Y.rows());
  return -0.5 * (mobs * (kLog2Pi + std::log(s2)) + llt_logdet(llt) + m.logdet_hh[k] + quad);
}

Prediction predict_impl(const Model& m, const Observation& obs, const std::vector<double>& output_phase,
                        double known_duration, double obs_noise, double robot_noise) {
  validate_observation(obs);
  for (double z : output_phase)
    if (!std::isfinite(z)) bad("non-finite output phase");
  if (!std::isfinite(known_duration) || known_duration < 0.0) bad("known_duration must be >= 0 and finite");
  if (m.gmm.pi.empty()) bad("model is not trained");

  const int B = m.n_basis;
  const Eigen::Index Bi = B;
  const double width = m.opt.basis_width;
  const std::size_t n = obs.t.size();
  const std::size_t K = m.gmm.pi.size();
  std::vector<double> tau(n);
  MatrixXd Y(static_cast<Eigen::Index>(n), 3);
  for (std::size_t j = 0; j < n; ++j) {
    tau[j] = obs.t[j] - obs.t.front();
    Y.row(static_cast<Eigen::Index>(j)) = obs.h[j].transpose();
  }
  const double s2h = obs_noise * m.var_h;
  const double s2r = robot_noise * m.var_r;

  Prediction out;
  double T = known_duration;
  if (!(known_duration > 0.0)) {
    // Feasible candidates: the motion is at least as long as the observed span.
    const double span = tau.back();
    std::vector<double> cands;
    for (double c : m.candidate_durations)
      if (c >= span * (1.0 - 1e-12)) cands.push_back(c);
    if (span > 0.0 && span >= m.candidate_durations.front() && span <= m.candidate_durations.back()) cands.push_back(span);
    std::sort(cands.begin(), cands.end());
    cands.erase(std::unique(cands.begin(), cands.end()), cands.end());
    if (cands.empty()) cands.push_back(span);  // observed longer than every candidate: whole motion seen
    out.candidate_durations = cands;
    out.log_score.resize(cands.size());
    VectorXd comp(static_cast<Eigen::Index>(K));
    std::size_t best = 0;
    for (std::size_t c = 0; c < cands.size(); ++c) {
      const Placed p = place(tau, Y, cands[c], B, width);
      for (std::size_t k = 0; k < K; ++k)
        comp(static_cast<Eigen::Index>(k)) = std::log(m.gmm.pi[k]) + human_log_marginal(m, k, p, Y, s2h);
      double score = log_sum_exp(comp);
      if (m.opt.speed_prior) {
        const double zs = (1.0 / cands[c] - m.speed_mean) / m.speed_std;
        score += -0.5 * zs * zs;
      }
      out.log_score[c] = score;
      if (score > out.log_score[best]) best = c;
    }
    T = cands[best];
  }
  out.duration = T;
  out.speed = 1.0 / T;

  // Condition every component on the human samples and the robot start (information form).
  const Placed p = place(tau, Y, T, B, width);
  const bool use_r0 = m.opt.condition_on_robot_start;
  const VectorXd phi0 = basis_matrix({0.0}, B, width).row(0).transpose();
  const MatrixXd H0 = phi0 * phi0.transpose() / s2r;
  const Eigen::Index D = 6 * Bi;
  VectorXd logml(static_cast<Eigen::Index>(K));
  std::vector<VectorXd> wr(K);
  for (std::size_t k = 0; k < K; ++k) {
    const VectorXd& mu = m.gmm.mu[k];
    MatrixXd P = m.sigma_inv[k];
    VectorXd g = VectorXd::Zero(D);
    for (Eigen::Index d = 0; d < 3; ++d) {
      P.block(d * Bi, d * Bi, Bi, Bi) += p.G / s2h;
      g.segment(d * Bi, Bi) = (p.PtY.col(d) - p.G * mu.segment(d * Bi, Bi)) / s2h;
      if (use_r0) {
        const Eigen::Index o = (3 + d) * Bi;
        P.block(o, o, Bi, Bi) += H0;
        g.segment(o, Bi) = phi0 * ((obs.robot_start(d) - phi0.dot(mu.segment(o, Bi))) / s2r);
      }
    }
    const Eigen::LLT<MatrixXd> llt = robust_llt(P, "posterior precision");
    const VectorXd delta = llt.solve(g);
    const VectorXd post = mu + delta;
    double quad = delta.dot(m.sigma_inv[k] * delta);
    for (Eigen::Index d = 0; d < 3; ++d) {
      quad += (Y.col(d) - p.phi * post.segment(d * Bi, Bi)).squaredNorm() / s2h;
      if (use_r0) {
        const double e = obs.robot_start(d) - phi0.dot(post.segment((3 + d) * Bi, Bi));
        quad += e * e / s2r;
      }
    }
    const double nh = 3.0 * static_cast<double>(n);
    const double nr = use_r0 ? 3.0 : 0.0;
    const double logR = nh * std::log(s2h) + nr * std::log(s2r);
    logml(static_cast<Eigen::Index>(k)) =
        std::log(m.gmm.pi[k]) - 0.5 * ((nh + nr) * kLog2Pi + logR + llt_logdet(llt) + m.logdet[k] + quad);
    wr[k] = post.tail(3 * Bi);
  }
  const double lse = log_sum_exp(logml);
  out.responsibilities = (logml.array() - lse).exp().matrix();
  Eigen::Index mk = 0;
  out.responsibilities.maxCoeff(&mk);
  out.map_component = static_cast<int>(mk);
  if (m.opt.combine == Combine::kMapComponent) {
    out.robot_weights = wr[static_cast<std::size_t>(mk)];
  } else {
    out.robot_weights = VectorXd::Zero(3 * Bi);
    for (std::size_t k = 0; k < K; ++k) out.robot_weights += out.responsibilities(static_cast<Eigen::Index>(k)) * wr[k];
  }
  const MatrixXd phi_out = basis_matrix(output_phase, B, width);
  out.r.resize(output_phase.size());
  for (std::size_t j = 0; j < output_phase.size(); ++j)
    for (Eigen::Index d = 0; d < 3; ++d)
      out.r[j](d) = phi_out.row(static_cast<Eigen::Index>(j)).dot(out.robot_weights.segment(d * Bi, Bi));
  return out;
}

double rms_impl(const Model& m, const apps::Demo& d, double ratio, int n_points, double obs_noise, double robot_noise) {
  if (n_points < 2) bad("n_points must be >= 2");
  const Observation obs = observe_prefix(d, ratio);
  std::vector<double> z(static_cast<std::size_t>(n_points));
  for (int k = 0; k < n_points; ++k) z[static_cast<std::size_t>(k)] = static_cast<double>(k) / (n_points - 1);
  const Prediction pr = predict_impl(m, obs, z, 0.0, obs_noise, robot_noise);
  // Target: the demo's robot trajectory at the same normalised times (linear interpolation in t).
  const double T = d.duration();
  double se = 0.0;
  std::size_t seg = 0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    const double t = d.t.front() + z[k] * T;
    while (seg + 2 < d.t.size() && d.t[seg + 1] < t) ++seg;
    const double a = std::clamp((t - d.t[seg]) / (d.t[seg + 1] - d.t[seg]), 0.0, 1.0);
    const Eigen::Vector3d target = (1.0 - a) * d.r[seg] + a * d.r[seg + 1];
    se += (target - pr.r[k]).squaredNorm();
  }
  return std::sqrt(se / static_cast<double>(z.size()));
}

}  // namespace

// ---------------------------------------------------------------------------------------------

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

MatrixXd basis_matrix(const std::vector<double>& phase, int n_basis, double width) {
  if (n_basis < 1) bad("n_basis must be >= 1");
  if (!(width > 0.0)) bad("basis width must be > 0");
  const Eigen::Index B = n_basis;
  const double spacing = B > 1 ? 1.0 / static_cast<double>(B - 1) : 1.0;
  const double h = width * spacing;
  MatrixXd phi(static_cast<Eigen::Index>(phase.size()), B);
  for (std::size_t j = 0; j < phase.size(); ++j) {
    const double z = std::clamp(phase[j], 0.0, 1.0);
    Eigen::RowVectorXd l(B);
    for (Eigen::Index b = 0; b < B; ++b) {
      const double c = B > 1 ? static_cast<double>(b) * spacing : 0.5;
      const double u = (z - c) / h;
      l(b) = -0.5 * u * u;
    }
    l = (l.array() - l.maxCoeff()).exp().matrix();
    phi.row(static_cast<Eigen::Index>(j)) = l / l.sum();
  }
  return phi;
}

MatrixXd fit_promp(const std::vector<double>& phase, const std::vector<Eigen::Vector3d>& y, int n_basis,
                   double width, double ridge) {
  if (phase.size() != y.size() || phase.empty()) bad("fit_promp: phases and positions must be non-empty and equal in number");
  if (!(ridge >= 0.0)) bad("fit_promp: ridge must be >= 0");
  const MatrixXd phi = basis_matrix(phase, n_basis, width);
  const auto n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index B = n_basis;
  MatrixXd Y(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) Y.row(j) = y[static_cast<std::size_t>(j)].transpose();
  const Eigen::RowVector3d mean = Y.colwise().mean();
  const MatrixXd Yc = Y.rowwise() - mean;
  MatrixXd A = phi.transpose() * phi;
  const double lambda = std::max(ridge, 1e-10) * A.trace() / static_cast<double>(B);
  A.diagonal().array() += lambda;
  const Eigen::LLT<MatrixXd> llt = robust_llt(A, "ProMP fit");
  MatrixXd W = llt.solve(phi.transpose() * Yc);
  W.rowwise() += mean;  // the normalised basis sums to one: adding c to every weight adds c
  return W;
}

VectorXd demo_weights(const apps::Demo& d, int n_basis, double width, double ridge) {
  validate_demo(d, 0);
  const std::vector<double> z = demo_phase(d);
  const MatrixXd wh = fit_promp(z, d.h, n_basis, width, ridge);
  const MatrixXd wr = fit_promp(z, d.r, n_basis, width, ridge);
  const Eigen::Index B = n_basis;
  VectorXd w(6 * B);
  for (Eigen::Index k = 0; k < 3; ++k) {
    w.segment(k * B, B) = wh.col(k);
    w.segment((3 + k) * B, B) = wr.col(k);
  }
  return w;
}

Model train(const std::vector<apps::Demo>& demos, const MipOptions& opt) {
  validate_options(opt);
  if (demos.empty()) bad("no demos");
  for (std::size_t i = 0; i < demos.size(); ++i) validate_demo(demos[i], i);
  const auto N = static_cast<Eigen::Index>(demos.size());
  const auto K = static_cast<Eigen::Index>(opt.n_components);
  if (N < 2 * K || N < 2)
    bad("too few demos (" + std::to_string(N) + ") for " + std::to_string(K) + " components: need at least " +
        std::to_string(std::max<Eigen::Index>(2 * K, 2)));
  MatrixXd W(N, 6 * static_cast<Eigen::Index>(opt.n_basis));
  for (Eigen::Index i = 0; i < N; ++i)
    W.row(i) = demo_weights(demos[static_cast<std::size_t>(i)], opt.n_basis, opt.basis_width, opt.ridge).transpose();
  return train_from_weights(demos, W, opt);
}

Prediction predict(const Model& model, const Observation& obs, const std::vector<double>& output_phase,
                   double known_duration) {
  return predict_impl(model, obs, output_phase, known_duration, model.opt.obs_noise, model.opt.robot_start_noise);
}

Prediction predict_at_times(const Model& model, const Observation& obs, const std::vector<double>& output_times,
                            double output_duration, double known_duration) {
  if (!(output_duration > 0.0) || !std::isfinite(output_duration)) bad("output duration must be > 0");
  std::vector<double> z(output_times.size());
  for (std::size_t j = 0; j < z.size(); ++j) z[j] = output_times[j] / output_duration;
  return predict(model, obs, z, known_duration);
}

Observation observe_prefix(const apps::Demo& d, double ratio) {
  if (!(ratio > 0.0 && ratio <= 1.0)) bad("observation ratio must be in (0, 1]");
  if (d.t.empty() || d.h.size() != d.t.size()) bad("observe_prefix: demo has no human samples");
  if (d.r.empty()) bad("observe_prefix: demo has no robot samples (robot start position)");
  const double T = d.duration();
  Observation o;
  o.robot_start = d.r.front();
  for (std::size_t j = 0; j < d.t.size(); ++j) {
    if (j > 0 && d.t[j] - d.t.front() > ratio * T + 1e-9 * T) break;
    o.t.push_back(d.t[j]);
    o.h.push_back(d.h[j]);
  }
  return o;
}

double rms_vs_demo(const Model& model, const apps::Demo& d, double ratio, int n_points) {
  validate_demo(d, 0);
  return rms_impl(model, d, ratio, n_points, model.opt.obs_noise, model.opt.robot_start_noise);
}

// ---------------------------------------------------------------------------------------------
// Tuning.

namespace {

template <class T>
T nearest_in(const std::vector<T>& grid, T v, bool logscale) {
  T best = grid.front();
  double bd = std::numeric_limits<double>::infinity();
  for (T g : grid) {
    const double a = static_cast<double>(g), b = static_cast<double>(v);
    const double dd = (logscale && a > 0.0 && b > 0.0) ? std::abs(std::log(a / b)) : std::abs(a - b);
    if (dd < bd) {
      bd = dd;
      best = g;
    }
  }
  return best;
}

struct Config {
  int nb;
  double ridge, noise, reg;
  int K;
  bool operator<(const Config& o) const {
    return std::tie(nb, ridge, noise, reg, K) < std::tie(o.nb, o.ridge, o.noise, o.reg, o.K);
  }
};

}  // namespace

TuneResult tune(const std::vector<apps::Demo>& demos, const MipOptions& base, const TuneGrid& grid) {
  const auto t_start = std::chrono::steady_clock::now();
  validate_options(base);
  if (demos.size() < 3) bad("tune: need at least 3 demos");
  for (std::size_t i = 0; i < demos.size(); ++i) validate_demo(demos[i], i);
  if (grid.n_basis.empty() || grid.ridge.empty() || grid.obs_noise.empty() || grid.gmm_reg.empty())
    bad("tune: every grid must have at least one value");
  if (grid.ratios.empty()) bad("tune: no observation ratios");
  for (double r : grid.ratios)
    if (!(r > 0.0 && r <= 1.0)) bad("tune: ratios must be in (0, 1]");
  for (int b : grid.n_basis)
    if (b < 1) bad("tune: n_basis values must be >= 1");
  for (double v : grid.ridge)
    if (!(v >= 0.0)) bad("tune: ridge values must be >= 0");
  for (double v : grid.obs_noise)
    if (!(v > 0.0)) bad("tune: obs_noise values must be > 0");
  for (double v : grid.gmm_reg)
    if (!(v > 0.0)) bad("tune: gmm_reg values must be > 0");
  for (int k : grid.n_components)
    if (k < 1) bad("tune: n_components values must be >= 1");
  if (grid.n_points < 2) bad("tune: n_points must be >= 2");

  const std::size_t N = demos.size();
  const std::size_t F = (grid.folds <= 1 || static_cast<std::size_t>(grid.folds) >= N) ? N : static_cast<std::size_t>(grid.folds);
  std::vector<std::size_t> perm(N);
  std::iota(perm.begin(), perm.end(), 0);
  apps::SplitMix64 rng(grid.fold_seed);
  for (std::size_t i = N - 1; i > 0; --i) std::swap(perm[i], perm[rng.index(i + 1)]);
  std::vector<std::size_t> fold_of(N);
  for (std::size_t i = 0; i < N; ++i) fold_of[perm[i]] = i % F;

  const std::vector<int> Ks = grid.n_components.empty() ? std::vector<int>{base.n_components} : grid.n_components;

  std::map<std::pair<int, double>, MatrixXd> wcache;  // (B, ridge) -> N x 6B weights
  std::map<std::tuple<int, double, double, int, std::size_t>, std::shared_ptr<Model>> mcache;
  std::map<Config, double> scores;
  TuneResult res;

  auto options_of = [&](const Config& c) {
    MipOptions o = base;
    o.n_basis = c.nb;
    o.ridge = c.ridge;
    o.obs_noise = c.noise;
    o.gmm_reg = c.reg;
    o.n_components = c.K;
    return o;
  };

  auto evaluate = [&](const Config& c) -> double {
    auto it = scores.find(c);
    if (it != scores.end()) return it->second;
    const MipOptions o = options_of(c);
    auto wk = std::make_pair(c.nb, c.ridge);
    if (!wcache.count(wk)) {
      MatrixXd W(static_cast<Eigen::Index>(N), 6 * static_cast<Eigen::Index>(c.nb));
      for (std::size_t i = 0; i < N; ++i)
        W.row(static_cast<Eigen::Index>(i)) = demo_weights(demos[i], c.nb, o.basis_width, c.ridge).transpose();
      wcache.emplace(wk, std::move(W));
    }
    const MatrixXd& Wall = wcache.at(wk);
    double sum = 0.0;
    std::size_t count = 0;
    bool failed = false;
    for (std::size_t f = 0; f < F && !failed; ++f) {
      auto mk = std::make_tuple(c.nb, c.ridge, c.reg, c.K, f);
      if (!mcache.count(mk)) {
        std::vector<apps::Demo> tr;
        std::vector<Eigen::Index> rows;
        for (std::size_t i = 0; i < N; ++i)
          if (fold_of[i] != f) {
            tr.push_back(demos[i]);
            rows.push_back(static_cast<Eigen::Index>(i));
          }
        MatrixXd W(static_cast<Eigen::Index>(rows.size()), Wall.cols());
        for (std::size_t r = 0; r < rows.size(); ++r) W.row(static_cast<Eigen::Index>(r)) = Wall.row(rows[r]);
        std::shared_ptr<Model> m;  // null: the fold cannot train this configuration (e.g. too few demos for K)
        if (fit_problem(tr.size(), W, o).empty()) m = std::make_shared<Model>(train_from_weights(tr, W, o));
        mcache.emplace(mk, m);
      }
      const std::shared_ptr<Model>& m = mcache.at(mk);
      if (!m) {
        failed = true;
        break;
      }
      for (std::size_t i = 0; i < N; ++i) {
        if (fold_of[i] != f) continue;
        for (double r : grid.ratios) {
          sum += rms_impl(*m, demos[i], r, grid.n_points, c.noise, base.robot_start_noise);
          ++count;
        }
      }
    }
    const double v = failed ? std::numeric_limits<double>::infinity() : sum / static_cast<double>(count);
    scores.emplace(c, v);
    res.evaluated.push_back({c.nb, c.ridge, c.noise, c.reg, c.K, v});
    return v;
  };

  Config cur{nearest_in(grid.n_basis, base.n_basis, true), nearest_in(grid.ridge, base.ridge, true),
             nearest_in(grid.obs_noise, base.obs_noise, true), nearest_in(grid.gmm_reg, base.gmm_reg, true),
             nearest_in(Ks, base.n_components, false)};
  double cur_v = std::numeric_limits<double>::infinity();

  if (grid.full_search) {
    for (int nb : grid.n_basis)
      for (double ri : grid.ridge)
        for (double no : grid.obs_noise)
          for (double rg : grid.gmm_reg)
            for (int K : Ks) {
              const Config c{nb, ri, no, rg, K};
              const double v = evaluate(c);
              if (v < cur_v) {
                cur_v = v;
                cur = c;
              }
            }
  } else {
    cur_v = evaluate(cur);
    const int passes = std::max(1, grid.coordinate_passes);
    for (int pass = 0; pass < passes; ++pass) {
      bool changed = false;
      auto sweep = [&](auto values, auto setter) {
        Config best = cur;
        double best_v = cur_v;
        for (auto v : values) {
          Config c = cur;
          setter(c, v);
          const double s = evaluate(c);
          if (s < best_v) {
            best_v = s;
            best = c;
          }
        }
        if (best < cur || cur < best) changed = true;
        cur = best;
        cur_v = best_v;
      };
      sweep(grid.gmm_reg, [](Config& c, double v) { c.reg = v; });
      sweep(grid.obs_noise, [](Config& c, double v) { c.noise = v; });
      sweep(grid.n_basis, [](Config& c, int v) { c.nb = v; });
      sweep(grid.ridge, [](Config& c, double v) { c.ridge = v; });
      if (Ks.size() > 1) sweep(Ks, [](Config& c, int v) { c.K = v; });
      if (!changed) break;
    }
  }
  if (!std::isfinite(cur_v)) throw apps::Error("mip: tune: no configuration could be trained on every fold");
  res.best = options_of(cur);
  res.best_rms = cur_v;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

std::string describe(const MipOptions& o) {
  std::ostringstream s;
  s << "B=" << o.n_basis << " width=" << o.basis_width << " ridge=" << o.ridge << " K=" << o.n_components
    << " reg=" << o.gmm_reg << " shrink=" << o.gmm_shrink << " obs_noise=" << o.obs_noise
    << " robot_start_noise=" << o.robot_start_noise << " speeds=" << o.n_speed_candidates
    << " combine=" << (o.combine == Combine::kWeightedMean ? "weighted-mean" : "map-component")
    << " robot_start=" << (o.condition_on_robot_start ? "on" : "off");
  return s.str();
}

}  // namespace mf::mip
