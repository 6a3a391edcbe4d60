// Mixture of interaction primitives: option and demo checks, training, the linear algebra the
// parts share (mip_internal.hpp names the files of the parts). Formulas: docs/mip.md.
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "common/error.hpp"
#include "mip/mip_internal.hpp"

namespace mf::mip::detail {

[[noreturn]] void bad(const std::string& what) { throw apps::Error("mip: " + what); }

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

MatrixXd spd_inverse(const Eigen::LLT<MatrixXd>& llt, Eigen::Index n) {
  MatrixXd inv = llt.solve(MatrixXd::Identity(n, n));
  return 0.5 * (inv + inv.transpose());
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

namespace {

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

}  // namespace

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

}  // namespace mf::mip::detail

namespace mf::mip {

using namespace detail;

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
