#include "train/trainer.hpp"
#include "common/text.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>

#include "motionflow/model_format.hpp"
#include "motionflow/similarity.hpp"
#include "train/clustering.hpp"
#include "train/planning_train.hpp"

namespace mf::apps {

namespace {

void say(const TrainOptions& o, const std::string& s) {
  if (o.log) o.log(s);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Log marginal likelihood of a GP (sf2 = 1) over the 3 output columns of Y.
double gp_lml(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, double len, double sw2) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  const double inv = 1.0 / (2 * len * len);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) K(i, j) = K(j, i) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() * inv);
  K.diagonal().array() += sw2;
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  double logdet = 0;
  for (Eigen::Index i = 0; i < n; ++i) logdet += 2 * std::log(llt.matrixL()(i, i));
  const Eigen::MatrixXd a = llt.solve(Y);
  const double quad = (Y.array() * a.array()).sum();
  return -0.5 * quad - 0.5 * static_cast<double>(Y.cols()) * logdet -
         0.5 * static_cast<double>(n * Y.cols()) * std::log(2 * M_PI);
}

struct Subset {
  Eigen::MatrixXd X, Y;
};

Subset take_rows(const Eigen::MatrixXd& x, const Eigen::MatrixXd& v, const std::vector<int>& idx) {
  Subset s{Eigen::MatrixXd(static_cast<Eigen::Index>(idx.size()), 3), Eigen::MatrixXd(static_cast<Eigen::Index>(idx.size()), 3)};
  for (std::size_t i = 0; i < idx.size(); ++i) {
    s.X.row(static_cast<Eigen::Index>(i)) = x.row(idx[i]);
    s.Y.row(static_cast<Eigen::Index>(i)) = v.row(idx[i]);
  }
  return s;
}

}  // namespace

std::vector<int> farthest_point_subsample(const Eigen::MatrixXd& X, int m) {
  const int n = static_cast<int>(X.rows());
  std::vector<int> out;
  if (n <= m) {
    for (int i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  const Eigen::RowVectorXd c = X.colwise().mean();
  int start = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double d = (X.row(i) - c).squaredNorm();
    if (d < bd) {
      bd = d;
      start = i;
    }
  }
  std::vector<double> dist(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  int cur = start;
  for (int k = 0; k < m; ++k) {
    out.push_back(cur);
    int next = -1;
    double far = -1;
    for (int i = 0; i < n; ++i) {
      const double d = (X.row(i) - X.row(cur)).squaredNorm();
      double& di = dist[static_cast<std::size_t>(i)];
      if (d < di) di = d;
      if (di > far) {
        far = di;
        next = i;
      }
    }
    cur = next;
  }
  std::sort(out.begin(), out.end());
  return out;
}

PackedGp::PackedGp(const GpData& g, double len, double sf2) {
  const int n = g.n();
  block.resize(mf::gp_block_size(n, 3));
  mf::gp_write_block<double, 3>(
      n, n, [&](int i, int c) { return g.X(i, c); }, [&](int i, int c) { return g.alpha(i, c); },
      [&](int i, int j) { return g.L(i, j); }, block.data());
  view = mf::gp_bind_block<double, 3>(block.data(), n, n, 1.0 / (2 * len * len), sf2);
}

double similarity(const PackedGp& g, const Eigen::MatrixXd& x, const Eigen::MatrixXd& v, double eps) {
  const Eigen::Index n = x.rows();
  std::vector<double> xs(static_cast<std::size_t>(3 * n)), vs(static_cast<std::size_t>(3 * n)),
      scratch(static_cast<std::size_t>(mf::gp_scratch_size(std::max(1, g.view.n))));
  for (Eigen::Index t = 0; t < n; ++t)
    for (int c = 0; c < 3; ++c) {
      xs[static_cast<std::size_t>(3 * t + c)] = x(t, c);
      vs[static_cast<std::size_t>(3 * t + c)] = v(t, c);
    }
  return mf::flow_similarity(g.view, xs.data(), vs.data(), static_cast<int>(n), eps, scratch.data());
}

GpData fit_cluster_gp(const std::vector<PreparedDemo>& demos, const std::vector<int>& assignment, int k, int exclude,
                      int capacity, double lengthscale, double noise_var) {
  std::vector<int> members;
  Eigen::Index rows = 0;
  for (std::size_t i = 0; i < demos.size(); ++i)
    if (assignment[i] == k && static_cast<int>(i) != exclude) {
      members.push_back(static_cast<int>(i));
      rows += demos[i].hx.rows();
    }
  Eigen::MatrixXd X(rows, 3), V(rows, 3);
  Eigen::Index r = 0;
  for (int i : members) {
    const auto& d = demos[static_cast<std::size_t>(i)];
    X.middleRows(r, d.hx.rows()) = d.hx;
    V.middleRows(r, d.hv.rows()) = d.hv;
    r += d.hx.rows();
  }
  const Subset s = take_rows(X, V, farthest_point_subsample(X, capacity));
  return fit_gp(s.X, s.Y, lengthscale, 1.0, noise_var);
}

std::vector<int> moving_rows(const Eigen::MatrixXd& v, double gate) {
  std::vector<int> r;
  for (Eigen::Index t = 0; t < v.rows(); ++t)
    if (gate <= 0 || v.row(t).squaredNorm() >= gate * gate) r.push_back(static_cast<int>(t));
  return r;
}

Eigen::MatrixXd normalised_path(const Eigen::MatrixXd& grid, int steps) {
  Eigen::MatrixXd out(steps, grid.cols());
  const double last = static_cast<double>(grid.rows() - 1);
  for (int s = 0; s < steps; ++s) {
    const double pos = last * s / (steps - 1.0);
    const auto lo = static_cast<Eigen::Index>(std::floor(pos));
    const Eigen::Index hi = std::min<Eigen::Index>(lo + 1, grid.rows() - 1);
    const double f = pos - static_cast<double>(lo);
    out.row(s) = (1 - f) * grid.row(lo) + f * grid.row(hi);
  }
  return out;
}

std::vector<PreparedDemo> prepare_demos(const DemoSet& set, double rate, int min_samples) {
  const format::ParamRange& rr = format::kParamRanges[format::kRate];
  if (!(rate >= rr.lo && rate <= rr.hi))
    throw DataError("model rate " + fmt("%g", rate) + " Hz is outside its valid range [" + fmt("%g", rr.lo) + ", " +
                    fmt("%g", rr.hi) + "] Hz (--rate; docs/model-format.md)");
  const double dt = 1.0 / rate;
  std::vector<PreparedDemo> out;
  for (const Demo& d : set.demos) {
    PreparedDemo p;
    p.id = d.id;
    p.label = d.label;
    p.t0 = d.t.front();
    p.duration = d.duration();
    check_resample_span(set.path, d, d.t.front(), d.t.back(), dt);
    p.hx = resample(d.t, d.h, dt);
    if (!d.r.empty()) p.rx = resample(d.t, d.r, dt);
    if (p.hx.rows() < min_samples)
      throw DataError(set.path + ": demo '" + d.id + "' is too short: " + fmt("%.3g", p.duration) + " s gives " +
                      std::to_string(p.hx.rows()) + " samples at " + fmt("%g", rate) + " Hz, expected at least " +
                      std::to_string(min_samples));
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

// ---- train_model's steps, in order (docs/training.md) -------------------------------------------

// What the preset holds and the data must give: throws naming the limit.
void check_capacities(const DemoSet& set, const TrainOptions& opt, const Capacities& caps) {
  const int K = opt.clusters;
  const int n = static_cast<int>(set.demos.size());
  if (K < 1) throw DataError("--clusters must be at least 1");
  if (K > caps.clusters())
    throw ModelError("preset '" + caps.name + "' holds at most " + std::to_string(caps.clusters()) + " clusters, " +
                     std::to_string(K) + " requested");
  if (n < K) throw DataError(set.path + ": " + std::to_string(n) + " demos are too few for " + std::to_string(K) + " clusters");
  if (n > caps.demos())
    throw ModelError("preset '" + caps.name + "' holds at most " + std::to_string(caps.demos()) + " training demos, " +
                     set.path + " has " + std::to_string(n) + " (motionflow split --max-train " +
                     std::to_string(caps.demos()) + " keeps that many, label proportions kept)");
  if (opt.planning && !set.has_robot) throw DataError(set.path + ": no robot columns rx,ry,rz (needed for planning)");
  // The model stores each cluster's (majority) label NUL-terminated in kLabelBytes bytes.
  constexpr std::size_t kMaxLabel = format::kLabelBytes - 1;
  for (const Demo& d : set.demos)
    if (d.label.size() > kMaxLabel)
      throw DataError(set.path + ": demo '" + d.id + "' has label '" + d.label + "' of " + std::to_string(d.label.size()) +
                      " bytes; a model stores labels of at most " + std::to_string(kMaxLabel) + " bytes");
}

// Velocity estimator: GP-derivative FIR over W samples, hyperparameters by marginal likelihood;
// then every demo's human and robot grid velocities.
VelocityHyper fit_velocities(TrainResult& res, double dt, int W) {
  TrainedModel& m = res.model;
  std::vector<Eigen::MatrixXd> tracks;
  for (const auto& d : res.demos) tracks.push_back(d.hx);
  const VelocityHyper vh = fit_velocity_hyper(tracks, dt, W);
  m.vel_fir = velocity_fir(dt, vh.len, vh.ratio, W);
  m.vel_lengthscale = vh.len;
  m.vel_noise_var = vh.ratio;
  res.report.vel_lengthscale = vh.len;
  res.report.vel_ratio = vh.ratio;
  for (auto& d : res.demos) {
    d.hv = fir_velocities(d.hx, m.vel_fir);
    if (d.rx.rows()) d.rv = fir_velocities(d.rx, m.vel_fir);
  }
  return vh;
}

struct DataScales {
  double data_scale = 0;  // RMS distance of the grid hand positions from their centroid
  double p90 = 0;         // 90th percentile of the grid hand speeds
};

// The data's size and speed; the similarity's eps and the rest gate from the speed.
DataScales data_scales(TrainResult& res, const DemoSet& set, const TrainOptions& opt) {
  TrainedModel& m = res.model;
  std::vector<double> speeds;
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  int total = 0;
  for (const auto& d : res.demos) {
    for (Eigen::Index t = 0; t < d.hv.rows(); ++t) speeds.push_back(d.hv.row(t).norm());
    centroid += d.hx.colwise().sum();
    total += static_cast<int>(d.hx.rows());
  }
  res.report.grid_samples = total;
  centroid /= total;
  double spread = 0;
  for (const auto& d : res.demos)
    for (Eigen::Index t = 0; t < d.hx.rows(); ++t) spread += (d.hx.row(t) - centroid).squaredNorm();
  DataScales ds;
  ds.data_scale = std::sqrt(spread / total);
  ds.p90 = percentile(speeds, 0.9);
  if (!(ds.data_scale > 0) || !(ds.p90 > 0)) throw DataError(set.path + ": the human hand does not move in any demo");
  m.dcos_eps = 0.25 * ds.p90;
  m.rest_gate = opt.rest_gate ? m.dcos_eps : 0.0;
  res.report.data_scale = ds.data_scale;
  res.report.p90_speed = ds.p90;
  return ds;
}

struct GpHyper {
  double len = 0, noise = 0.01;  // lengthscale, noise variance (signal variance 1)
};

// GP hyperparameters shared by every model (so variances are comparable across models):
// maximise the pooled marginal likelihood of the per-demo models, outputs in units of p90.
// lengthscale > 0 fixes the lengthscale (the noise is still chosen).
GpHyper choose_gp_hyper(const std::vector<Subset>& dsub, const DataScales& ds, double lengthscale) {
  const double p90 = ds.p90;
  GpHyper h;
  h.len = lengthscale;
  if (h.len <= 0) {
    static const double lfac[] = {0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.5};
    static const double noises[] = {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3};
    double best = -std::numeric_limits<double>::infinity();
    for (double lf : lfac)
      for (double nv : noises) {
        double lml = 0;
        for (const auto& s : dsub) lml += gp_lml(s.X, s.Y / p90, lf * ds.data_scale, nv);
        if (lml > best) {
          best = lml;
          h.len = lf * ds.data_scale;
          h.noise = nv;
        }
      }
  } else {
    double best = -std::numeric_limits<double>::infinity();
    for (double nv : {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3}) {
      double lml = 0;
      for (const auto& s : dsub) lml += gp_lml(s.X, s.Y / p90, h.len, nv);
      if (lml > best) {
        best = lml;
        h.noise = nv;
      }
    }
  }
  return h;
}

// Per-demo GP models (also used by the final-pose estimate), packed for the core's functions.
std::vector<std::unique_ptr<PackedGp>> fit_demo_gps(TrainedModel& m, const std::vector<Subset>& dsub, const GpHyper& gp) {
  m.gp_lengthscale = m.demo_gp_lengthscale = gp.len;
  m.gp_signal_var = m.demo_gp_signal_var = 1.0;
  m.gp_noise_var = m.demo_gp_noise_var = gp.noise;
  std::vector<std::unique_ptr<PackedGp>> packed;
  for (const auto& s : dsub) {
    m.demos.push_back(fit_gp(s.X, s.Y, gp.len, 1.0, gp.noise));
    packed.push_back(std::make_unique<PackedGp>(m.demos.back(), gp.len, 1.0));
  }
  return packed;
}

// Pairwise motion-flow similarity (with the rest gate, of the moving samples only, as the
// recognizer windows them) and spectral clustering of its symmetric part.
void cluster_demos(TrainResult& res, const TrainOptions& opt, const std::vector<std::unique_ptr<PackedGp>>& packed) {
  TrainedModel& m = res.model;
  const int n = static_cast<int>(res.demos.size());
  say(opt, "pairwise motion-flow similarity of " + std::to_string(n) + " demos");
  res.similarity.resize(n, n);
  for (int i = 0; i < n; ++i) {
    const auto& d = res.demos[static_cast<std::size_t>(i)];
    std::vector<int> rows = moving_rows(d.hv, m.rest_gate);
    if (rows.empty()) rows = moving_rows(d.hv, 0.0);
    const Subset s = take_rows(d.hx, d.hv, rows);
    for (int j = 0; j < n; ++j)
      res.similarity(i, j) = similarity(*packed[static_cast<std::size_t>(j)], s.X, s.Y, m.dcos_eps);
  }
  const Eigen::MatrixXd A = 0.5 * (res.similarity + res.similarity.transpose());
  const SpectralResult sc = spectral_cluster(A, opt.clusters, opt.seed, 20);
  res.assignment = sc.assignment;
  res.report.sigma = sc.sigma;
  m.demo_cluster = sc.assignment;
}

// Cluster GPs from the pooled samples of their demos (capacity points each); the clusters'
// sizes, majority labels and purity, and the ARI against the labels.
void fit_cluster_models(TrainResult& res, const DemoSet& set, int K, int capacity, const GpHyper& gp) {
  TrainedModel& m = res.model;
  TrainReport& rep = res.report;
  const auto& demos = res.demos;
  const int n = static_cast<int>(demos.size());
  std::vector<std::string> labels;
  for (const auto& d : demos) labels.push_back(d.label);
  int pure = 0;
  for (int k = 0; k < K; ++k) {
    std::map<std::string, int> votes;
    ClusterSummary cs;
    for (int i = 0; i < n; ++i) {
      if (res.assignment[static_cast<std::size_t>(i)] != k) continue;
      ++votes[demos[static_cast<std::size_t>(i)].label];
      ++cs.size;
    }
    m.clusters.push_back(fit_cluster_gp(demos, res.assignment, k, -1, capacity, gp.len, gp.noise));
    cs.gp_points = m.clusters.back().n();
    int best = -1;
    for (const auto& v : votes)
      if (v.second > best) {
        best = v.second;
        cs.label = v.first;
      }
    cs.purity = cs.size ? static_cast<double>(best) / cs.size : 0;
    pure += best;
    m.cluster_labels.push_back(set.has_labels ? cs.label : "");
    rep.clusters.push_back(cs);
  }
  if (set.has_labels) {
    rep.ari = adjusted_rand_index(res.assignment, label_ids(labels));
    rep.purity = static_cast<double>(pure) / n;
  }
}

// A recognition window of `samples` grid samples, within the preset's [W, window()].
int clamp_window(const Capacities& caps, double samples) {
  return std::min(caps.window(), std::max(caps.vel_window(), static_cast<int>(std::lround(samples))));
}

// terms[i][j][t]: the per-sample similarity terms of demo i against demo j's GP.
std::vector<std::vector<std::vector<double>>> similarity_terms(const TrainResult& res,
                                                               const std::vector<std::unique_ptr<PackedGp>>& packed,
                                                               int demo_points) {
  const auto& demos = res.demos;
  const int n = static_cast<int>(demos.size());
  std::vector<std::vector<std::vector<double>>> terms(static_cast<std::size_t>(n));
  std::vector<double> scratch(static_cast<std::size_t>(mf::gp_scratch_size(demo_points)));
  for (int i = 0; i < n; ++i) {
    const auto& d = demos[static_cast<std::size_t>(i)];
    terms[static_cast<std::size_t>(i)].resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      auto& tv = terms[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      for (Eigen::Index t = 0; t < d.hx.rows(); ++t) {
        const double x[3] = {d.hx(t, 0), d.hx(t, 1), d.hx(t, 2)}, v[3] = {d.hv(t, 0), d.hv(t, 1), d.hv(t, 2)};
        tv.push_back(mf::flow_term(packed[static_cast<std::size_t>(j)]->view, x, v, res.model.dcos_eps, scratch.data()));
      }
    }
  }
  return terms;
}

// The recognizer's gate: per demo, which grid samples enter the window.
std::vector<std::vector<char>> window_entries(const std::vector<PreparedDemo>& demos, double rest_gate) {
  std::vector<std::vector<char>> enters(demos.size());
  for (std::size_t i = 0; i < demos.size(); ++i) {
    enters[i].assign(static_cast<std::size_t>(demos[i].hv.rows()), 0);
    for (int t : moving_rows(demos[i].hv, rest_gate)) enters[i][static_cast<std::size_t>(t)] = 1;
  }
  return enters;
}

// Sum over demos i and observation ratios 0.2 .. 1.0 of the RMS between demo i's robot path and
// the mean of the other demos' paths weighted by exp(-d_ij^2 / tau), d_ij over the last L
// samples of i that entered the window (the default demo prior's own error).
double loo_prior_error(const std::vector<std::vector<std::vector<double>>>& terms, const std::vector<std::vector<char>>& enters,
                       const std::vector<Eigen::MatrixXd>& paths, int L, double tau) {
  static const double ratios[] = {0.2, 0.4, 0.6, 0.8, 1.0};
  const int n = static_cast<int>(terms.size());
  const Eigen::Index S = paths.front().rows();
  double err = 0;
  for (int i = 0; i < n; ++i) {
    const auto& ti = terms[static_cast<std::size_t>(i)];
    const int nt = static_cast<int>(ti[0].size());
    for (double r : ratios) {
      const int upto = std::max(1, static_cast<int>(std::ceil(r * nt)));
      // The last L samples that entered the window among the first `upto`.
      std::vector<int> win;
      for (int t = upto - 1; t >= 0 && static_cast<int>(win.size()) < L; --t)
        if (enters[static_cast<std::size_t>(i)][static_cast<std::size_t>(t)]) win.push_back(t);
      std::vector<double> logit(static_cast<std::size_t>(n));
      double mx = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < n; ++j) {
        double s = 0;
        for (int t : win) s += ti[static_cast<std::size_t>(j)][static_cast<std::size_t>(t)];
        const double dj = win.empty() ? 0.0 : s / static_cast<double>(win.size());  // empty: uniform
        logit[static_cast<std::size_t>(j)] = j == i ? -std::numeric_limits<double>::infinity() : -dj * dj / tau;
        mx = std::max(mx, logit[static_cast<std::size_t>(j)]);
      }
      Eigen::MatrixXd pred = Eigen::MatrixXd::Zero(S, 3);
      double ws = 0;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double w = std::exp(logit[static_cast<std::size_t>(j)] - mx);
        pred += w * paths[static_cast<std::size_t>(j)];
        ws += w;
      }
      pred /= ws;
      err += std::sqrt((pred - paths[static_cast<std::size_t>(i)]).rowwise().squaredNorm().mean());
    }
  }
  return err;
}

// Recognition window and final-pose weight temperature, jointly by leave-one-out over the
// training demos (loo_prior_error). Windows: 1/4, 1/2, 3/4, 1 of the mean demo length (within
// [W, L]); a finite window also lets a newer intention displace an older one. --window fixes it.
void choose_window_and_temperature(TrainResult& res, const DemoSet& set, const TrainOptions& opt, const Capacities& caps,
                                   const std::vector<std::unique_ptr<PackedGp>>& packed) {
  TrainedModel& m = res.model;
  const auto& demos = res.demos;
  const int n = static_cast<int>(demos.size());
  double mean_len = 0;
  for (const auto& d : demos) mean_len += static_cast<double>(d.hx.rows());
  mean_len /= n;
  m.window = clamp_window(caps, opt.window_s > 0 ? opt.window_s * opt.rate : mean_len);
  m.demo_weight_temp = 1.0;
  if (!set.has_robot || n < 2) return;
  std::vector<Eigen::MatrixXd> paths;
  for (const auto& d : demos) paths.push_back(normalised_path(d.rx, caps.steps()));
  const auto terms = similarity_terms(res, packed, caps.demo_points());
  std::vector<int> windows;
  if (opt.window_s > 0) {
    windows.push_back(m.window);
  } else {
    for (double f : {0.25, 0.5, 0.75, 1.0}) {
      const int w = clamp_window(caps, f * mean_len);
      if (windows.empty() || windows.back() != w) windows.push_back(w);
    }
  }
  const std::vector<std::vector<char>> enters = window_entries(demos, m.rest_gate);
  double best_err = std::numeric_limits<double>::infinity();
  for (int L : windows)
    for (int e = -12; e <= 4; ++e) {
      const double tau = std::pow(10.0, e / 4.0);
      const double err = loo_prior_error(terms, enters, paths, L, tau);
      if (err < best_err - 1e-12) {
        best_err = err;
        m.demo_weight_temp = tau;
        m.window = L;
      }
    }
  res.report.demo_weight_temp = m.demo_weight_temp;
  say(opt, "final-pose weight temperature " + fmt("%.3g", m.demo_weight_temp) + " (the paper's is 1), recognition window " +
               std::to_string(m.window) + " samples = " + fmt("%.3g", m.window / opt.rate) +
               " s, by leave-one-out over the training demos");
}

// Robot data for the final-pose estimate and the demo prior: with planning, the whole planning
// model (train_planning); without, the robot paths in the data frame.
void fit_robot_data(TrainResult& res, const TrainOptions& opt, const Capacities& caps) {
  TrainedModel& m = res.model;
  double dur = 0;
  for (const auto& d : res.demos) dur += d.duration;
  m.mean_duration = dur / static_cast<int>(res.demos.size());
  if (opt.planning) {
    train_planning(res, opt, caps);
    return;
  }
  for (const auto& d : res.demos) {
    const Eigen::MatrixXd path = d.rx.rows() ? normalised_path(d.rx, caps.steps()) : Eigen::MatrixXd::Zero(caps.steps(), 3);
    m.demo_robot_path.push_back(path);
    m.demo_final_pos.push_back(path.row(caps.steps() - 1).transpose());
    m.demo_final_vel.push_back(d.rv.rows() ? Eigen::Vector3d(d.rv.row(d.rv.rows() - 1).transpose() * d.duration)
                                           : Eigen::Vector3d::Zero());
  }
}

}  // namespace

TrainResult train_model(const DemoSet& set, const TrainOptions& opt, const Capacities& caps) {
  const auto t_start = std::chrono::steady_clock::now();
  check_capacities(set, opt, caps);
  TrainResult res;
  TrainedModel& m = res.model;
  const int n = static_cast<int>(set.demos.size());
  const int W = caps.vel_window();
  m.rate = opt.rate;
  say(opt, "reading " + std::to_string(n) + " demos from " + set.path + ", resampling to " + fmt("%g", opt.rate) + " Hz");
  res.demos = prepare_demos(set, opt.rate, W);
  res.report.demos = n;
  const VelocityHyper vh = fit_velocities(res, 1.0 / opt.rate, W);
  const DataScales ds = data_scales(res, set, opt);
  // Per-demo GP data (farthest-point subsample to the preset's capacity).
  std::vector<Subset> dsub;
  for (const auto& d : res.demos) dsub.push_back(take_rows(d.hx, d.hv, farthest_point_subsample(d.hx, caps.demo_points())));
  const GpHyper gp = choose_gp_hyper(dsub, ds, opt.lengthscale);
  res.report.gp_lengthscale = gp.len;
  res.report.gp_noise_var = gp.noise;
  say(opt, "velocity estimator: GP derivative over " + std::to_string(W) + " samples, lengthscale " +
               fmt("%.3g", vh.len) + " s, noise ratio " + fmt("%.3g", vh.ratio));
  say(opt, "flow GP: lengthscale " + fmt("%.4g", gp.len) + " (" + fmt("%.3g", gp.len / ds.data_scale) + " x data scale " +
               fmt("%.3g", ds.data_scale) + "), noise " + fmt("%.3g", gp.noise) + ", dcos eps " + fmt("%.3g", m.dcos_eps));
  const std::vector<std::unique_ptr<PackedGp>> packed = fit_demo_gps(m, dsub, gp);
  cluster_demos(res, opt, packed);
  fit_cluster_models(res, set, opt.clusters, caps.cluster_points(), gp);
  choose_window_and_temperature(res, set, opt, caps, packed);
  fit_robot_data(res, opt, caps);
  res.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace mf::apps
