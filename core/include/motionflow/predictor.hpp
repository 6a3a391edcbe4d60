// Predicting the partner's motion from the observed human: the conditional prior of the planner
// (docs/planning.md, "Partner prediction"). Allocation-free; the recognizer supplies the
// observation (its motion-flow distances d_k and the observed motion since the human's onset).
//
// The trainer stores every training demo over its motion, from the human onset o_i (first grid
// sample at or above the rest speed) to where both the human and the partner have come to rest
// (M_i later; a rest after that is not part of the motion), at T normalised phases: human path
// H_i (data frame), partner path R_i (robot frame). For the observed human, per cluster k with
// members i (n_k of them):
//
//   1. Observation: the onset o is observed (or, while the hand has not moved, predicted as the
//      members' mean onset later than now); y = P = min(T, observed grid samples) samples of the
//      motion since o, evenly spaced in time t_j over [0, tau] (tau = now - o).
//   2. Gaussian of the cluster at motion duration M: the members' human paths at the phases
//      min(1, t_j / M) have mean mu and deviations Z (n_k x 3P); covariance Z^T Z / n_k + s2 I,
//      s2 = ridge * the pooled within-cluster variance of the human paths (the same for every
//      cluster). Conditioning, in the members' dual form (n_k x n_k, one Cholesky factor):
//        c = (Z Z^T / n_k + s2 I)^-1 Z (y - mu) / sqrt(n_k),
//        R_k(phi) = sum_i gamma_i R_i(phi),  gamma_i = 1 / n_k + (c_i - mean c) / sqrt(n_k),
//      an affine combination of the members' partner paths (the gammas sum to one), and the log
//      marginal likelihood L_k of y.
//   3. Duration: M maximises L_k + a log-normal prior over kDurations log-spaced candidates in
//      [M_min / 2, 2 M_max] (at most the given duration minus o, when PredictRequest::duration_s
//      tells it); the prior median before two samples are observed. The prior: the members' log
//      M_i, or, with the duration D told, log (D - o) + the members' log (M_i / (D_i - o_i)) (the
//      share of a recording after its onset that is motion). M below tau is a motion already
//      over: its end is held.
//   4. Mixture: pi_k = softmax((-d_k^2 + shape L_k / P) / temp) (temp, shape trained; uniform
//      before the first windowed sample); clusters below 1e-6 of the largest pi are dropped. The
//      path is sum_k pi_k R_k at each output time, each cluster at its own phase min(1, (t - o) /
//      M_k) (phase 0 before the onset); the motion ends at sum_k pi_k (o + M_k).
// ridge, temp and shape are calibrated by the trainer, leave-one-out, on the path RMS.
//
// Output: T points over [0, end] (PredictSpan::kWhole; end = PredictRequest::duration_s when
// given, the paper's protocol) or over [now, end] (kRemaining, the controller's: the rest of the
// partner's motion; at least max(2 dt, M / 10), so a motion already over gives a short move to
// its final pose).
//
// Cost of predict() per cluster with members (all K in the worst case):
//   kDurations x [P n_k (n_k + 1) 3 / 2 + n_k^3 / 6] multiply-adds (the conditioning at each
//   duration candidate; once before two samples are observed) + T n_k 3 for the output;
//   measured in docs/planning.md.
// Memory: sizeof(Predictor<Cfg>), dominated by the packed n x n system (M (M + 1) / 2 scalars).
// Returns kOk, kNotReady (not bound), kModelNoPlanning, kInvalidArgument (another model's
// recognizer, a bad request, the only demo excluded), kEmptyObservation (no sample yet),
// kNonFiniteInput (a non-finite result, never expected); *out is always written (on an error:
// the status only).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "motionflow/config.hpp"
#include "motionflow/math.hpp"
#include "motionflow/model.hpp"
#include "motionflow/portable_math.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/status.hpp"

namespace mf {

enum class PredictSpan : std::uint8_t { kWhole = 0, kRemaining = 1 };

struct PredictRequest {
  double duration_s = 0;  ///< > 0: the whole motion lasts this long after the recognizer's origin; else estimated
  PredictSpan span = PredictSpan::kRemaining;
  int exclude_demo = -1;  ///< a training demo left out (the trainer's leave-one-out); -1: none
  double ridge = 0;       ///< > 0: overrides the model's trained ridge
  double temp = 0;        ///< > 0: overrides the model's trained responsibility temperature
  double shape = -1;      ///< >= 0: overrides the model's trained weight of the shape likelihood
  /// The partner's position at the recognizer's origin (robot frame; on the controller the arm's
  /// own hand when the motion started), conditioned on like the human's samples; optional.
  bool has_partner_start = false;
  double partner_start[3] = {0, 0, 0};
};

template <class Cfg>
struct Prediction {
  using T = typename Cfg::Scalar;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int K = Cfg::kClusters;
  Status status = Status::kNotReady;
  T path[NT][3] = {};       ///< partner path (robot frame) at times start_s + k span_s / (T - 1)
  T velocity_end[3] = {};  ///< d path / d (normalised time of the span) at its end (planner's run-up)
  double start_s = 0;      ///< time of path[0] after the recognizer's origin (s)
  double span_s = 0;       ///< time the path spans (s)
  double now_s = 0;        ///< newest grid sample after the origin (s)
  double onset_s = 0;      ///< human onset after the origin (observed, or predicted if !onset_observed)
  bool onset_observed = false;
  double motion_s = 0;     ///< predicted motion duration, onset to end (responsibility-weighted)
  double end_s = 0;        ///< predicted end after the origin
  double progress = 0;     ///< observed fraction of the motion, responsibility-weighted
  T responsibility[K] = {};
  double cluster_motion_s[K] = {};  ///< each cluster's motion duration M_k (0: a cluster without members)
  int conditioned = 0;     ///< observed samples every cluster conditioned on (P)
};

template <class Cfg>
class Predictor {
 public:
  using T = typename Cfg::Scalar;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int kDurations = 16;  ///< duration candidates per cluster

  /// Binds a model with planning sections (kModelNoPlanning otherwise). O(M).
  Status bind(const Model<Cfg>& m) noexcept {
    if (!m.valid) return Status::kInvalidArgument;
    if (!m.has_planning) return Status::kModelNoPlanning;
    m_ = &m;
    for (int k = 0; k < K; ++k) count_[k] = 0;
    for (int i = 0; i < m.num_demos; ++i) {
      const int k = static_cast<int>(m.demo_cluster[i]);
      members_[k][count_[k]++] = i;
    }
    pooled(-1, &pooled_var_, &pooled_start_var_);
    bound_var_ = pooled_var_;
    bound_start_var_ = pooled_start_var_;
    return Status::kOk;
  }

  Status predict(const Recognizer<Cfg>& rec, const PredictRequest& rq, Prediction<Cfg>* out) noexcept {
    if (out == nullptr) return Status::kInvalidArgument;
    Prediction<Cfg>& P = *out;
    if (m_ == nullptr) return finish(P, Status::kNotReady);
    const Model<Cfg>& m = *m_;
    if (rec.model() != m_ || rq.exclude_demo >= m.num_demos || !std::isfinite(rq.duration_s) ||
        !std::isfinite(rq.ridge) || !std::isfinite(rq.temp) || !std::isfinite(rq.shape) ||
        (rq.has_partner_start &&
         !(std::isfinite(rq.partner_start[0]) && std::isfinite(rq.partner_start[1]) && std::isfinite(rq.partner_start[2]))))
      return finish(P, Status::kInvalidArgument);
    if (rec.empty()) return finish(P, Status::kEmptyObservation);
    const double dt = m.dt;
    const auto& mo = rec.motion();
    const int nk = m.num_clusters;
    ridge_ = rq.ridge > 0 ? static_cast<T>(rq.ridge) : m.predict_ridge;
    if (rq.exclude_demo >= 0) {
      pooled(rq.exclude_demo, &pooled_var_, &pooled_start_var_);  // leave-one-out: without the demo
    } else {
      pooled_var_ = bound_var_;
      pooled_start_var_ = bound_start_var_;
    }
    have_start_ = rq.has_partner_start;
    for (int c = 0; c < 3; ++c) start_[c] = static_cast<T>(rq.partner_start[c]);
    const T temp = rq.temp > 0 ? static_cast<T>(rq.temp) : m.predict_temp;
    const double shape = rq.shape >= 0 ? rq.shape : static_cast<double>(m.predict_shape);
    P.now_s = static_cast<double>(rec.grid_samples() - 1) * dt;
    P.onset_observed = mo.started();
    const double tau = P.onset_observed ? static_cast<double>(mo.steps_since_onset()) * dt : 0.0;

    // Members left after the exclusion and their motion-flow logits; the onset: observed, or the
    // members' mean onset later than now (weighted by the motion-flow belief).
    T flow[K], logit[K];
    const T* d = rec.distances();
    bool any = false;
    for (int k = 0; k < K; ++k) {
      used_[k] = k < nk ? members(k, rq.exclude_demo) : 0;
      any = any || used_[k] > 0;
      flow[k] = used_[k] == 0 ? -std::numeric_limits<T>::infinity() : (rec.window_count() > 0 ? -d[k] * d[k] : T(0));
      logit[k] = flow[k] / temp;
    }
    if (!any) return finish(P, Status::kInvalidArgument);  // the only demo excluded
    softmax(logit, nk, P.responsibility);
    if (P.onset_observed) {
      P.onset_s = static_cast<double>(mo.onset_index()) * dt;
    } else {
      double ws = 0, os = 0;
      for (int k = 0; k < nk; ++k)
        for (int a = 0; a < used_[k]; ++a) {
          const double o = static_cast<double>(m.demo_timing[Model<Cfg>::kDemoTimingStride * list_[k][a]]);
          if (o > P.now_s) {
            ws += static_cast<double>(P.responsibility[k]) / used_[k];
            os += static_cast<double>(P.responsibility[k]) / used_[k] * o;
          }
        }
      P.onset_s = ws > 0 ? os / ws : P.now_s + dt;
    }
    if (rq.duration_s > 0 && P.onset_s > rq.duration_s - dt) P.onset_s = rq.duration_s - dt > 0 ? rq.duration_s - dt : 0.0;

    // The observed samples since the onset, evenly spaced in time (at most T).
    nobs_ = 0;
    if (P.onset_observed) {
      const int steps = static_cast<int>(mo.steps_since_onset());
      nobs_ = steps + 1 < NT ? steps + 1 : NT;
      for (int j = 0; j < nobs_; ++j) {
        obs_t_[j] = nobs_ > 1 ? tau * static_cast<double>(j) / static_cast<double>(nobs_ - 1) : 0.0;
        mo.at(obs_t_[j] / dt, obs_y_[j]);
      }
    }

    // 1-2 per cluster: the motion duration, then the conditioning on the observed samples and
    // their log marginal likelihood; 3. the responsibilities from both.
    for (int k = 0; k < nk; ++k) {
      if (used_[k] == 0) continue;
      // A known duration bounds the motion: it ends by then.
      const double cap = rq.duration_s > 0 ? (rq.duration_s - P.onset_s > dt ? rq.duration_s - P.onset_s : dt) : 1e300;
      double mk, lk;
      if (nobs_ >= 2) {
        mk = estimate_duration(k, cap, rq.duration_s > 0 ? cap : 0.0, &lk);  // with its conditioning
      } else {
        double ml, sl;
        duration_prior(k, rq.duration_s > 0 ? cap : 0.0, &ml, &sl);
        mk = portable_exp(ml);
        mk = mk < cap ? mk : cap;
        lk = condition(k, mk);
      }
      dur_[k] = mk;
      P.cluster_motion_s[k] = mk;
      if (nobs_ > 0 && shape > 0 && std::isfinite(lk)) logit[k] = (flow[k] + static_cast<T>(shape * lk / nobs_)) / temp;
    }
    softmax(logit, nk, P.responsibility);
    for (int k = nk; k < K; ++k) P.responsibility[k] = T(0);
    T pmax = T(0);
    for (int k = 0; k < nk; ++k) pmax = P.responsibility[k] > pmax ? P.responsibility[k] : pmax;
    T psum = T(0);
    for (int k = 0; k < nk; ++k) {
      if (P.responsibility[k] < T(1e-6) * pmax) used_[k] = 0;
      if (used_[k] > 0) psum += P.responsibility[k];
    }
    double msum = 0, prog = 0;
    for (int k = 0; k < nk; ++k) {
      if (used_[k] == 0) continue;
      const double pk = static_cast<double>(P.responsibility[k] / psum);
      msum += pk * dur_[k];
      prog += pk * (P.onset_observed ? (tau / dur_[k] < 1.0 ? tau / dur_[k] : 1.0) : 0.0);
    }
    P.conditioned = nobs_;
    P.motion_s = msum;
    P.progress = prog;
    P.end_s = rq.duration_s > 0 ? rq.duration_s : P.onset_s + msum;
    if (rq.span == PredictSpan::kWhole) {
      P.start_s = 0;
      P.span_s = P.end_s;
    } else {
      P.start_s = P.now_s;
      const double min_span = 2 * dt > 0.1 * msum ? 2 * dt : 0.1 * msum;
      P.span_s = P.end_s - P.now_s > min_span ? P.end_s - P.now_s : min_span;
    }
    if (!(P.span_s > 0)) P.span_s = dt;

    // Output: sum_k pi_k R_k(phase of the output time in cluster k).
    for (int t = 0; t < NT; ++t)
      for (int c = 0; c < 3; ++c) P.path[t][c] = T(0);
    for (int k = 0; k < nk; ++k) {
      if (used_[k] == 0) continue;
      const T pk = P.responsibility[k] / psum;
      for (int t = 0; t < NT; ++t) {
        const double time = P.start_s + P.span_s * static_cast<double>(t) / static_cast<double>(NT - 1);
        double phi = time <= P.onset_s ? 0.0 : (time - P.onset_s) / dur_[k];
        phi = phi > 1.0 ? 1.0 : phi;
        T r[3];
        robot_at(k, phi, r);
        for (int c = 0; c < 3; ++c) P.path[t][c] += pk * r[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      P.velocity_end[c] = (P.path[NT - 1][c] - P.path[NT - 2][c]) * static_cast<T>(NT - 1);
      for (int t = 0; t < NT; ++t)
        if (!std::isfinite(P.path[t][c])) return finish(P, Status::kNonFiniteInput);
    }
    return finish(P, Status::kOk);
  }

 private:
  static Status finish(Prediction<Cfg>& P, Status s) noexcept {
    P.status = s;
    return s;
  }

  // Pooled within-cluster variance (per coordinate) of the human paths over every phase, and of
  // the partners' starts (the first point of each demo's robot path), without demo `exclude`:
  // the noise scales, the same for every cluster (a cluster of one demo has no spread of its
  // own). O(M T).
  void pooled(int exclude, T* var, T* start_var) noexcept {
    double v = 0, vr = 0;
    int n = 0;
    for (int k = 0; k < m_->num_clusters; ++k) {
      used_[k] = members(k, exclude);
      if (used_[k] == 0) continue;
      n += used_[k];
      for (int j = 0; j < NT; ++j) {
        T mu[3], vk;
        moments(k, static_cast<double>(j) / (NT - 1), mu, &vk);
        v += static_cast<double>(vk) * used_[k];
      }
      T mu[3] = {T(0), T(0), T(0)};
      for (int a = 0; a < used_[k]; ++a)
        for (int c = 0; c < 3; ++c) mu[c] += start_of(list_[k][a])[c] / static_cast<T>(used_[k]);
      for (int a = 0; a < used_[k]; ++a)
        for (int c = 0; c < 3; ++c) vr += static_cast<double>(sqr(start_of(list_[k][a])[c] - mu[c])) / 3.0;
    }
    *var = n > 0 ? static_cast<T>(v / (static_cast<double>(NT) * n)) : T(0);
    *start_var = n > 0 ? static_cast<T>(vr / n) : T(0);
  }

  // Members of cluster k without `exclude` into list_[k]; returns their number.
  int members(int k, int exclude) noexcept {
    int n = 0;
    for (int a = 0; a < count_[k]; ++a)
      if (members_[k][a] != exclude) list_[k][n++] = members_[k][a];
    return n;
  }

  // Value of a stored path (3 per phase, NT phases) at phase phi in [0, 1] (linear).
  static void path_at(const T* path, double phi, T* x) noexcept {
    const double pos = phi * static_cast<double>(NT - 1);
    int lo = static_cast<int>(pos);
    if (lo > NT - 2) lo = NT - 2;
    if (lo < 0) lo = 0;
    const T f = static_cast<T>(pos - static_cast<double>(lo));
    const T* a = path + 3 * lo;
    for (int c = 0; c < 3; ++c) x[c] = a[c] + f * (a[3 + c] - a[c]);
  }
  const T* human(int i) const noexcept { return m_->demo_human_motion + 3 * NT * i; }
  const T* start_of(int i) const noexcept { return m_->demo_robot + Model<Cfg>::kDemoRobotStride * i; }
  const T* robot(int i) const noexcept { return m_->demo_robot_motion + 3 * NT * i; }

  // Log-normal prior of cluster k's motion duration: mean and sd of log M. Without the
  // recording's duration, the members' log M_i; with it (remaining = that duration minus the
  // onset), log remaining + the members' log (M_i / (D_i - o_i)): which share of what follows the
  // onset is motion. The sd is at least kMinLogSd.
  static constexpr double kMinLogSd = 0.05;
  void duration_prior(int k, double remaining, double* mean, double* sd) const noexcept {
    const int n = used_[k];
    double s = 0, s2 = 0;
    for (int a = 0; a < n; ++a) {
      const T* tm = m_->demo_timing + Model<Cfg>::kDemoTimingStride * list_[k][a];
      const double after = static_cast<double>(tm[2] - tm[0]);
      const double t1 = static_cast<double>(tm[1]);
      const double v = remaining > 0 ? portable_log(t1 / (after > t1 ? after : t1)) : portable_log(t1);
      s += v;
      s2 += v * v;
    }
    const double mu = s / n, var = s2 / n - mu * mu;
    *mean = mu + (remaining > 0 ? portable_log(remaining) : 0.0);
    *sd = n > 1 && var > kMinLogSd * kMinLogSd ? std::sqrt(var) : kMinLogSd;
  }

  // Members' mean and per-coordinate variance of the human path at phase phi.
  void moments(int k, double phi, T* mu, T* var) noexcept {
    const int n = used_[k];
    for (int c = 0; c < 3; ++c) mu[c] = T(0);
    for (int a = 0; a < n; ++a) {
      path_at(human(list_[k][a]), phi, z_[a]);
      for (int c = 0; c < 3; ++c) mu[c] += z_[a][c];
    }
    for (int c = 0; c < 3; ++c) mu[c] /= static_cast<T>(n);
    T v = T(0);
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < 3; ++c) {
        z_[a][c] -= mu[c];
        v += z_[a][c] * z_[a][c];
      }
    *var = v / static_cast<T>(3 * n);
  }

  // The best of kDurations candidates: log marginal likelihood of the observed samples under the
  // cluster's Gaussian at that duration (condition()) + a log-normal prior fitted to the members'
  // motion durations. Leaves coef_[k] and *score (its log marginal likelihood) of the best.
  double estimate_duration(int k, double cap, double remaining, double* score) noexcept {
    double lo = 1e300, hi = 0, ml, sl;
    const int n = used_[k];
    for (int a = 0; a < n; ++a) {
      const double mi = static_cast<double>(m_->demo_timing[Model<Cfg>::kDemoTimingStride * list_[k][a] + 1]);
      lo = mi < lo ? mi : lo;
      hi = mi > hi ? mi : hi;
    }
    duration_prior(k, remaining, &ml, &sl);
    const double dt = m_->dt;
    lo = 0.5 * lo > dt ? 0.5 * lo : dt;
    hi = 2 * hi < cap ? 2 * hi : cap;
    lo = lo < hi ? lo : hi;
    double best = hi, best_total = -std::numeric_limits<double>::infinity();
    *score = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; ++a) best_coef_[a] = T(0);
    for (int q = 0; q < kDurations; ++q) {
      const double mc = lo * portable_exp(portable_log(hi / lo) * q / (kDurations - 1));
      const double lk = condition(k, mc);
      const double total = lk - 0.5 * sqr((portable_log(mc) - ml) / sl);
      if (total > best_total) {
        best_total = total;
        best = mc;
        *score = lk;
        for (int a = 0; a < n; ++a) best_coef_[a] = coef_[k][a];
      }
    }
    for (int a = 0; a < n; ++a) coef_[k][a] = best_coef_[a];
    return best;
  }

  // Conditioning coefficients coef_[k][0..n) on the observed samples at phases t_j / mk; returns
  // their log marginal likelihood under the cluster's Gaussian (0 without observed samples).
  double condition(int k, double mk) noexcept {
    const int n = used_[k];
    for (int a = 0; a < n; ++a) coef_[k][a] = T(0);
    if (nobs_ == 0 && !have_start_) return 0.0;
    for (int i = 0; i < packed_size(n); ++i) gram_[i] = T(0);
    for (int a = 0; a < n; ++a) rhs_[a] = T(0);
    T e2 = T(0);
    for (int j = 0; j < nobs_; ++j) {
      const double phi = obs_t_[j] / mk < 1.0 ? obs_t_[j] / mk : 1.0;
      T mu[3], v, y[3];
      moments(k, phi, mu, &v);
      for (int c = 0; c < 3; ++c) {
        y[c] = obs_y_[j][c] - mu[c];
        e2 += y[c] * y[c];
      }
      for (int a = 0; a < n; ++a) {
        T* row = gram_ + packed_index(a, 0);
        for (int b = 0; b <= a; ++b) row[b] += z_[a][0] * z_[b][0] + z_[a][1] * z_[b][1] + z_[a][2] * z_[b][2];
        rhs_[a] += z_[a][0] * y[0] + z_[a][1] * y[1] + z_[a][2] * y[2];
      }
    }
    const T s2 = ridge_ * pooled_var_ + T(1e-12);
    // The partner's start: three more observed values, whitened to the human's noise (its own
    // noise is ridge * the pooled within-cluster variance of the partners' starts).
    double log_scale = 0;
    if (have_start_) {
      const T s2r = ridge_ * pooled_start_var_ + T(1e-12) * (T(1) + s2);
      const T scale = std::sqrt(s2 / s2r);
      log_scale = 3.0 * portable_log(static_cast<double>(scale));
      T mu[3] = {T(0), T(0), T(0)}, y[3];
      for (int a = 0; a < n; ++a)
        for (int c = 0; c < 3; ++c) mu[c] += start_of(list_[k][a])[c] / static_cast<T>(n);
      for (int a = 0; a < n; ++a)
        for (int c = 0; c < 3; ++c) z_[a][c] = (start_of(list_[k][a])[c] - mu[c]) * scale;
      for (int c = 0; c < 3; ++c) {
        y[c] = (start_[c] - mu[c]) * scale;
        e2 += y[c] * y[c];
      }
      for (int a = 0; a < n; ++a) {
        T* row = gram_ + packed_index(a, 0);
        for (int b = 0; b <= a; ++b) row[b] += z_[a][0] * z_[b][0] + z_[a][1] * z_[b][1] + z_[a][2] * z_[b][2];
        rhs_[a] += z_[a][0] * y[0] + z_[a][1] * y[1] + z_[a][2] * y[2];
      }
    }
    const T inv_n = T(1) / static_cast<T>(n);
    const int dims = 3 * nobs_ + (have_start_ ? 3 : 0);
    for (int i = 0; i < packed_size(n); ++i) gram_[i] *= inv_n;
    for (int a = 0; a < n; ++a) gram_[packed_index(a, a)] += s2;
    const T isn = T(1) / std::sqrt(static_cast<T>(n));
    for (int a = 0; a < n; ++a) {
      rhs_[a] *= isn;
      b_[a] = rhs_[a];
    }
    if (!cholesky_packed(gram_, n)) return -std::numeric_limits<double>::infinity();  // not with s2 > 0
    cholesky_solve_packed(gram_, n, rhs_);
    T bkb = T(0), cbar = T(0);
    double logdet = static_cast<double>(dims - n) * portable_log(static_cast<double>(s2));
    for (int a = 0; a < n; ++a) {
      bkb += b_[a] * rhs_[a];
      cbar += rhs_[a];
      logdet += 2.0 * portable_log(static_cast<double>(gram_[packed_index(a, a)]));
    }
    cbar *= inv_n;
    for (int a = 0; a < n; ++a) coef_[k][a] = (rhs_[a] - cbar) * isn;
    const double quad = e2 > bkb ? static_cast<double>((e2 - bkb) / s2) : 0.0;  // >= 0 but for rounding
    return -0.5 * (quad + logdet + dims * 1.8378770664093453) + log_scale;  // log(2 pi); the start's whitening
  }

  // Cluster k's conditional partner position at phase phi.
  void robot_at(int k, double phi, T* r) const noexcept {
    const int n = used_[k];
    for (int c = 0; c < 3; ++c) r[c] = T(0);
    const T inv_n = T(1) / static_cast<T>(n);
    for (int a = 0; a < n; ++a) {
      T x[3];
      path_at(robot(list_[k][a]), phi, x);
      const T g = inv_n + coef_[k][a];
      for (int c = 0; c < 3; ++c) r[c] += g * x[c];
    }
  }

  const Model<Cfg>* m_ = nullptr;
  int members_[K][M] = {};
  int count_[K] = {};
  int list_[K][M] = {};
  int used_[K] = {};
  T coef_[K][M] = {};
  double dur_[K] = {};
  T gram_[M * (M + 1) / 2] = {};
  T rhs_[M] = {};
  T b_[M] = {};
  T best_coef_[M] = {};
  T z_[M][3] = {};
  double obs_t_[NT] = {};
  T obs_y_[NT][3] = {};
  int nobs_ = 0;
  T ridge_ = T(1);
  T pooled_var_ = T(0), pooled_start_var_ = T(0);  // of this call
  T bound_var_ = T(0), bound_start_var_ = T(0);    // over every demo (bind)
  bool have_start_ = false;
  T start_[3] = {};
};

}  // namespace mf
