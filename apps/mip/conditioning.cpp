// Prediction from an observed human prefix: MAP duration over a grid, Gaussian conditioning of
// every component on the human samples and the robot start, the combined robot trajectory, and
// the evaluation RMS (docs/mip.md).
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/error.hpp"
#include "mip/mip_internal.hpp"

namespace mf::mip::detail {

namespace {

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

}  // namespace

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

}  // namespace mf::mip::detail

namespace mf::mip {

using namespace detail;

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

}  // namespace mf::mip
