// Planning a cooperating arm motion on the controller (paper Sec. "Implementing Human Robot
// Cooperation Algorithm"; method.md): final pose, Gaussian random paths in joint space around a
// prior mean, kernel-DMRL trajectory reward, obstacle log-barrier, softmax-weighted result.
// Allocation-free; S samples, T steps and J joints are the Config's.
//
//   1. x_hat, xdot_hat: the end and end velocity of the request's predicted partner path
//      (kPredicted, the default: mf::Predictor, conditioned on the observed human), or the
//      final-pose weights' mean final position / velocity of the training demos' robot paths
//      (kDemo, kPaper; weights softmax of -d(xi_O; xi_H_i)^2 from the recognizer).
//   2. q_hat = IK(x_hat) warm-started from q_now; qdot_hat = J^+ xdot_hat.
//   3. Prior mean: kPredicted = the predicted path, kDemo = the weights' mean of the demonstrated
//      robot paths (the previous default), each in joint space by warm-started IK along the path
//      and pinned to the anchors (0, q_now), (1-eps, q_hat - eps qdot_hat), (1, q_hat) (GRP
//      conditioning of the residual); kPaper = the GRP mean through the three anchors only.
//   4. S samples q_s = mean + gain_j * Lcov z (z from mf::Rng), clamped to the joint limits.
//   5. Score_s = w_R R(xi_s | xi_O) - C_obs(xi_s); weights softmax(score / tau), tau chosen so the
//      effective sample size is ess_fraction * S (kEss, default) or tau = 1 (kFixed, the paper).
//      w_R is the model's trained reward weight (or the request's; the paper's is 1). With
//      w_R = 0 the plan is the prior mean itself, without sampling, unless it touches an
//      obstacle (then the rounds below, scored by the barrier alone).
//   6. Plan = sum_s w_s q_s (inside the limits: a convex combination); its FK paths.
//
// Cost of plan(): T IK solves (kPredicted, kDemo) + R rounds of S * T * (FK + 4 * obstacles
// distances + N_U exponentials) + S * J * T^2 / 2 multiply-adds, R = 1 without obstacles and at
// most PlanRequest::max_rounds (default 3, at most kMaxPlanRounds = 8) with them (a further round
// only while the plan touches one);
// R = 0 with w_R = 0 while the prior mean clears every obstacle. N_U counts the inducing points
// whose descriptor factor is not negligible (num_active(); all with PlanRequest::every_inducing).
// The worst case (every inducing point, max_rounds rounds, kObstacles obstacles) and its
// measured instruction bound: docs/architecture.md "Cost", `motionflow-bench --bound`.
// If the last round's weighted plan still touches an obstacle, the plan is that round's
// best-scoring sample that clears them all (Plan::chosen_sample); if no sample clears,
// kObstacleNotCleared and hold q_now: a plan never passes through an obstacle. Memory:
// sizeof(Planner<Cfg>), dominated by the S x T x J samples (samples() are the last sampled
// round's). Bad inputs give a status and a safe plan (hold q_now, or the rest posture if q_now is
// not finite): never a non-finite or out-of-limit output.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "motionflow/config.hpp"
#include "motionflow/kinematics.hpp"
#include "motionflow/math.hpp"
#include "motionflow/model.hpp"
#include "motionflow/portable_math.hpp"
#include "motionflow/rng.hpp"
#include "motionflow/status.hpp"

namespace mf {

/// Prior mean of the sampled paths: kPredicted (default) = the request's predicted partner path
/// (predictor.hpp, conditioned on the observed human); kDemo = the final-pose weights' mean of the
/// demonstrated robot paths (the previous default, kept as an ablation); kPaper = the GRP mean
/// through the three anchors only (the paper's).
enum class PriorMean : std::uint8_t { kDemo = 0, kPaper = 1, kPredicted = 2 };
enum class Temperature : std::uint8_t { kEss = 0, kFixed = 1 };

template <typename T>
struct Sphere {
  T center[3] = {T(0), T(0), T(0)};
  T radius = T(0);
};

template <class Cfg>
struct PlanRequest {
  using T = typename Cfg::Scalar;
  T q_now[Cfg::kJoints] = {};          ///< current joint configuration (robot's joints used)
  const T* descriptor = nullptr;       ///< descriptor p = phi(xi_O), num_clusters values (recognizer)
  const T* demo_weights = nullptr;     ///< final-pose weights, num_demos values (recognizer; kDemo, kPaper)
  const T (*prior_path)[3] = nullptr;  ///< kPredicted: T points, robot frame (Prediction::path)
  const T* prior_velocity_end = nullptr;  ///< kPredicted: its end velocity (Prediction::velocity_end); null: from the path
  Sphere<T> obstacles[Cfg::kObstacles > 0 ? Cfg::kObstacles : 1];
  int num_obstacles = 0;
  std::uint64_t seed = 1;
  PriorMean prior = PriorMean::kPredicted;
  Temperature temperature = Temperature::kEss;
  T tau = T(1);                        ///< used with Temperature::kFixed
  T reward_weight = T(-1);             ///< weight of R in the scores; < 0: the model's (trained); the paper's is 1
  int max_rounds = 3;                  ///< sampling rounds while the plan still touches an obstacle;
                                       ///< <= 0 means 1, above kMaxPlanRounds (8) kInvalidArgument
  bool every_inducing = false;         ///< evaluate every inducing point (the exact reward, no skipping of
                                       ///< negligible ones): the worst case of the cost, and the reference
};

/// The most sampling rounds a request may ask for (PlanRequest::max_rounds): the cost of a plan
/// grows linearly with them, and the worst-case bound (docs/architecture.md "Cost") needs a cap.
constexpr int kMaxPlanRounds = 8;

/// Step 1, also for callers that only report the goal (the node's intention): the final robot
/// position x and normalised-time velocity xdot of the training demos, weighted by w (the
/// recognizer's demo_weights). O(M). kInvalidArgument for a negative weight, kEmptyObservation
/// if they sum to zero, kNonFiniteInput for a non-finite result; x and xdot are written only on kOk.
template <class Cfg>
Status final_pose(const Model<Cfg>& m, const typename Cfg::Scalar* w, typename Cfg::Scalar* x,
                  typename Cfg::Scalar* xdot) noexcept {
  using T = typename Cfg::Scalar;
  T wsum = T(0);
  for (int i = 0; i < m.num_demos; ++i) {
    if (w[i] < T(0)) return Status::kInvalidArgument;
    wsum += w[i];
  }
  if (!(wsum > T(0))) return Status::kEmptyObservation;
  const int stride = Model<Cfg>::kDemoRobotStride;
  T xs[3] = {T(0), T(0), T(0)}, vs[3] = {T(0), T(0), T(0)};
  for (int i = 0; i < m.num_demos; ++i) {
    const T wi = w[i] / wsum;
    const T* d = m.demo_robot + i * stride;
    for (int c = 0; c < 3; ++c) {
      xs[c] += wi * d[3 * Cfg::kSteps + c];
      vs[c] += wi * d[3 * Cfg::kSteps + 3 + c];
    }
  }
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(xs[c]) || !std::isfinite(vs[c])) return Status::kNonFiniteInput;
  for (int c = 0; c < 3; ++c) {
    x[c] = xs[c];
    xdot[c] = vs[c];
  }
  return Status::kOk;
}

template <class Cfg>
struct Plan {
  using T = typename Cfg::Scalar;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int J = Cfg::kJoints;
  Status status = Status::kNotReady;
  int joints = 0;
  T q[NT][J] = {};          ///< planned joint trajectory over normalised time s_t = t / (T - 1)
  T ee[NT][3] = {};         ///< end-effector (hand frame) path of the plan
  T points[4][NT][3] = {};  ///< hand, wrist, elbow, shoulder paths of the plan
  T prior_ee[NT][3] = {};   ///< end-effector path of the prior mean (before sampling)
  T target[3] = {};        ///< x_hat
  T target_velocity[3] = {};
  T q_target[J] = {};      ///< q_hat
  T ik_error = T(0);       ///< |FK(q_hat) - x_hat|
  T entropy = T(0);        ///< entropy of the sample weights (nats)
  T ess = T(0);            ///< effective sample size of the sample weights
  T tau = T(0);            ///< temperature used
  T min_clearance = T(0);  ///< min over the four points and obstacles of (distance - radius), m
  T reward = T(0);         ///< R(plan | xi_O)
  int best_sample = -1;
  int chosen_sample = -1;  ///< >= 0: the weighted plan touched an obstacle, so the plan is this
                           ///< sample of the last round (the best-scoring one that clears them all)
  int rounds = 0;          ///< sampling rounds used
};

template <class Cfg>
class Planner {
 public:
  using T = typename Cfg::Scalar;
  static constexpr int S = Cfg::kSamples;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int J = Cfg::kJoints;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int F = Cfg::kFeatures;
  static constexpr int NU = Cfg::kInducing;
  static constexpr int NF = Cfg::kFrames;
  using ChainT = Chain<T, J, NF>;
  using JointVec = typename ChainT::JointVec;
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  /// Binds a model with planning sections (kModelNoPlanning otherwise).
  Status bind(const Model<Cfg>& m) noexcept {
    const Status s = chain_.bind(m);
    if (s != Status::kOk) return s;
    m_ = &m;
    return Status::kOk;
  }
  const ChainT& chain() const noexcept { return chain_; }

  /// Plans; always writes a safe *out (see file comment). Returns out->status.
  Status plan(const PlanRequest<Cfg>& rq, Plan<Cfg>* out) noexcept {
    if (out == nullptr) return Status::kInvalidArgument;
    Plan<Cfg>& P = *out;
    P.best_sample = P.chosen_sample = -1;
    P.rounds = 0;
    P.entropy = P.ess = P.tau = P.reward = P.ik_error = T(0);
    if (m_ == nullptr) {
      P.status = Status::kNotReady;
      return P.status;
    }
    const Model<Cfg>& m = *m_;
    const int nj = chain_.joints();
    P.joints = nj;
    // Start pose: q_now if finite (clamped), else the rest posture.
    JointVec q_now = chain_.rest_posture();
    bool q_ok = true;
    for (int j = 0; j < nj; ++j)
      if (!std::isfinite(rq.q_now[j])) q_ok = false;
    if (q_ok)
      for (int j = 0; j < nj; ++j) q_now[j] = rq.q_now[j];
    chain_.clamp_to_limits(q_now);
    hold(q_now, P);
    if (!q_ok) return finish(P, Status::kNonFiniteInput);
    const bool predicted = rq.prior == PriorMean::kPredicted;
    if (rq.descriptor == nullptr || (predicted ? rq.prior_path == nullptr : rq.demo_weights == nullptr))
      return finish(P, Status::kEmptyObservation);
    if (!all_finite(rq.descriptor, m.num_clusters) ||
        (predicted ? !all_finite(&rq.prior_path[0][0], 3 * NT) ||
                         (rq.prior_velocity_end != nullptr && !all_finite(rq.prior_velocity_end, 3))
                   : !all_finite(rq.demo_weights, m.num_demos)))
      return finish(P, Status::kNonFiniteInput);
    if (rq.num_obstacles < 0 || rq.num_obstacles > Cfg::kObstacles || rq.max_rounds > kMaxPlanRounds)
      return finish(P, Status::kInvalidArgument);
    for (int o = 0; o < rq.num_obstacles; ++o)
      if (!all_finite(rq.obstacles[o].center, 3) || !std::isfinite(rq.obstacles[o].radius) || rq.obstacles[o].radius < T(0))
        return finish(P, Status::kNonFiniteInput);
    if ((rq.temperature == Temperature::kFixed && !(rq.tau > T(0) && std::isfinite(rq.tau))) ||
        !std::isfinite(rq.reward_weight) || rq.reward_weight > T(1))
      return finish(P, Status::kInvalidArgument);
    reward_weight_ = rq.reward_weight >= T(0) ? rq.reward_weight : m.reward_weight;
    // 1. Final pose and heading (normalised-time velocity): the predicted path's end, or the
    // demos' weighted final pose.
    Vec3 x_hat, xd_hat;
    if (predicted) {
      for (int c = 0; c < 3; ++c) {
        x_hat[c] = rq.prior_path[NT - 1][c];
        xd_hat[c] = rq.prior_velocity_end ? rq.prior_velocity_end[c]
                                          : (rq.prior_path[NT - 1][c] - rq.prior_path[NT - 2][c]) * static_cast<T>(NT - 1);
      }
    } else if (const Status fs = final_pose(m, rq.demo_weights, x_hat.data(), xd_hat.data()); fs != Status::kOk) {
      return finish(P, fs);
    }
    for (int c = 0; c < 3; ++c) {
      P.target[c] = x_hat[c];
      P.target_velocity[c] = xd_hat[c];
    }
    // 2. IK of the target, warm-started from q_now.
    const int hand = chain_.hand_frame();
    const T tol = ik_tolerance();
    JointVec q_hat = q_now;
    const auto ikr = chain_.ik(x_hat, hand, q_hat, m.ik_iterations, m.ik_damping, tol, frames_);
    P.ik_error = std::isfinite(ikr.error) ? ikr.error : std::numeric_limits<T>::max();
    for (int j = 0; j < J; ++j) P.q_target[j] = q_hat[j];
    if (ikr.status != Status::kOk) return finish(P, Status::kUnreachable);
    const JointVec qd_hat = chain_.velocity_ik(q_hat, hand, xd_hat, m.ik_damping, frames_);
    const T eps = m.grp_eps;
    JointVec anchor[3];
    anchor[0] = q_now;
    anchor[1] = q_hat - eps * qd_hat;
    anchor[2] = q_hat;
    chain_.clamp_to_limits(anchor[1]);

    // 3. Prior mean in joint space.
    const T* Wm = m.grp_mean_w;  // NT x 3
    if (rq.prior == PriorMean::kPaper) {
      for (int t = 0; t < NT; ++t) mean_[t] = Wm[3 * t] * anchor[0] + Wm[3 * t + 1] * anchor[1] + Wm[3 * t + 2] * anchor[2];
    } else {
      // The path to follow: predicted, or the demos' weighted mean path (non-negative weights
      // with a positive sum, checked by final_pose).
      Vec3 path[NT];
      if (predicted) {
        for (int t = 0; t < NT; ++t)
          for (int c = 0; c < 3; ++c) path[t][c] = rq.prior_path[t][c];
      } else {
        T wsum = T(0);
        for (int i = 0; i < m.num_demos; ++i) wsum += rq.demo_weights[i];
        for (int t = 0; t < NT; ++t) {
          path[t] = Vec3::Zero();
          for (int i = 0; i < m.num_demos; ++i) {
            const T w = rq.demo_weights[i] / wsum;
            const T* d = m.demo_robot + i * Model<Cfg>::kDemoRobotStride + 3 * t;
            for (int c = 0; c < 3; ++c) path[t][c] += w * d[c];
          }
        }
      }
      JointVec q = q_now;
      const int warm_iters = m.ik_iterations / 4 > 2 ? m.ik_iterations / 4 : 2;
      for (int t = 0; t < NT; ++t) {
        const Vec3 x = path[t];
        chain_.ik(x, hand, q, t == 0 ? m.ik_iterations : warm_iters, m.ik_damping, tol, frames_);
        mean_[t] = q;
      }
      // Values of the demo path at the anchor times 0, 1 - eps, 1 (linear between steps).
      const T pos = (T(1) - eps) * static_cast<T>(NT - 1);
      int lo = static_cast<int>(pos);
      if (lo > NT - 2) lo = NT - 2;
      const T f = pos - static_cast<T>(lo);
      const JointVec at_run_up = (T(1) - f) * mean_[lo] + f * mean_[lo + 1];
      const JointVec r0 = anchor[0] - mean_[0], r1 = anchor[1] - at_run_up, r2 = anchor[2] - mean_[NT - 1];
      for (int t = 0; t < NT; ++t) mean_[t] += Wm[3 * t] * r0 + Wm[3 * t + 1] * r1 + Wm[3 * t + 2] * r2;
    }
    for (int t = 0; t < NT; ++t) {
      chain_.clamp_to_limits(mean_[t]);
      chain_.forward(mean_[t], frames_);
      for (int c = 0; c < 3; ++c) P.prior_ee[t][c] = frames_[hand].p[c];
    }

    // Reward: the descriptor part of the product kernel is constant during a plan.
    const int nk = m.num_clusters;
    const int nu = m.num_inducing;
    T p_scaled[F];
    for (int k = 0; k < K; ++k) p_scaled[k] = k < nk ? scale_feature(rq.descriptor[k], k) : T(0);
    T coef_sum = T(0);
    for (int u = 0; u < nu; ++u) {
      const T* xu = m.reward_u + u * F;
      T d2 = T(0);
      for (int k = 0; k < K; ++k) d2 += sqr(p_scaled[k] - xu[k]);
      coef_[u] = m.reward_alpha[u] * portable_exp(-d2 * m.reward_inv2l2_phi);
      coef_sum += std::fabs(coef_[u]);
    }
    // Inducing points whose descriptor factor is negligible (other intentions) are skipped:
    // the reward changes by at most 1e-12 of its scale; the worst case still visits all of them.
    num_active_ = 0;
    for (int u = 0; u < nu; ++u)
      if (rq.every_inducing || std::fabs(coef_[u]) > T(1e-12) * coef_sum) active_[num_active_++] = u;

    // Without a reward to weigh, the plan is the prior mean itself unless it touches an
    // obstacle (then the sampling rounds below, scored by the barrier, find a clearing plan).
    if (!(reward_weight_ > T(0))) {
      for (int t = 0; t < NT; ++t)
        for (int j = 0; j < J; ++j) P.q[t][j] = mean_[t][j];
      P.ess = static_cast<T>(S);
      P.entropy = portable_log(static_cast<T>(S));
      P.rounds = 0;
      score_plan(rq, P, true);
      if (rq.num_obstacles == 0 || P.min_clearance > T(0)) return finish(P, Status::kOk);
    }

    // 4-6. Sample, score, weight. With obstacles, a plan that still touches one is refined: the
    // next round samples around it with twice the spread (at most rq.max_rounds rounds).
    Rng rng(rq.seed);
    T gain_scale = T(1);
    const int rounds = rq.num_obstacles > 0 ? (rq.max_rounds > 0 ? rq.max_rounds : 1) : 1;
    for (int round = 0; round < rounds; ++round) {
      sample_round(rq, rng, gain_scale, P);
      P.rounds = round + 1;
      if (rq.num_obstacles == 0 || P.min_clearance > T(0)) break;
      if (round + 1 == rounds) break;  // the last round's samples stay for the fallback below
      for (int t = 0; t < NT; ++t)
        for (int j = 0; j < J; ++j) mean_[t][j] = P.q[t][j];
      gain_scale *= T(2);
    }
    if (rq.num_obstacles > 0 && !(P.min_clearance > T(0))) {
      // The weighted plan still touches an obstacle: take the best-scoring sample of the last
      // round that clears every obstacle; if none does, hold (never a plan through an obstacle).
      int pick = -1;
      for (int s = 0; s < S; ++s)
        if (clear_[s] > T(0) && (pick < 0 || score_[s] > score_[pick])) pick = s;
      if (pick < 0) {
        hold(q_now, P);
        score_plan(rq, P, false);  // clearance of the held pose (negative if the arm is inside one)
        return finish(P, Status::kObstacleNotCleared);
      }
      for (int t = 0; t < NT; ++t)
        for (int j = 0; j < J; ++j) P.q[t][j] = samples_[pick][t][j];
      score_plan(rq, P, true);
      P.chosen_sample = pick;
    }
    for (int t = 0; t < NT; ++t)
      for (int j = 0; j < J; ++j)
        if (!std::isfinite(P.q[t][j])) {
          hold(q_now, P);
          return finish(P, Status::kNonFiniteInput);
        }
    return finish(P, Status::kOk);
  }

  /// Reward r(p, x) of one end-effector position for a descriptor (for tests and tools).
  T reward_at(const T* descriptor, const T* x) const noexcept {
    const Model<Cfg>& m = *m_;
    T feat[F];
    for (int k = 0; k < K; ++k) feat[k] = k < m.num_clusters ? scale_feature(descriptor[k], k) : T(0);
    for (int c = 0; c < 3; ++c) feat[K + c] = scale_feature(x[c], K + c);
    T r = T(0);
    for (int u = 0; u < m.num_inducing; ++u) {
      const T* xu = m.reward_u + u * F;
      T dp = T(0), dx = T(0);
      for (int k = 0; k < K; ++k) dp += sqr(feat[k] - xu[k]);
      for (int c = 0; c < 3; ++c) dx += sqr(feat[K + c] - xu[K + c]);
      r += m.reward_alpha[u] * portable_exp(-dp * m.reward_inv2l2_phi - dx * m.reward_inv2l2_x);
    }
    return r;
  }

  /// The paper's log-barrier C(d_min) (d in metres, constants in mm); kInfeasible inside.
  T barrier(T dmin_m) const noexcept {
    const Model<Cfg>& m = *m_;
    const T arg = m.obs_gamma * (dmin_m * T(1000) - m.obs_alpha) + m.obs_epsilon;
    if (!(arg > T(0))) return kInfeasible;
    return -portable_log(arg) + m.obs_beta;
  }

  /// The last round's samples (S x T x J) and weights; the prior mean of the last plan (T joint
  /// vectors; with several rounds, the mean of the last round).
  const T (*samples() const noexcept)[NT][J] { return samples_; }
  const JointVec* prior_mean() const noexcept { return mean_; }
  const T* weights() const noexcept { return w_; }
  /// Inducing points the last plan evaluated per step (all with PlanRequest::every_inducing).
  int num_active() const noexcept { return num_active_; }
  static constexpr T kInfeasible = T(1e6);

 private:
  /// One round of steps 4-6 around mean_ with the chain's gains times gain_scale.
  void sample_round(const PlanRequest<Cfg>& rq, Rng& rng, T gain_scale, Plan<Cfg>& P) noexcept {
    const Model<Cfg>& m = *m_;
    const int nj = chain_.joints();
    const T* Lc = m.grp_cov_l;
    int feasible_count = 0;
    for (int s = 0; s < S; ++s) {
      for (int j = 0; j < J; ++j) {
        if (j >= nj) {
          for (int t = 0; t < NT; ++t) samples_[s][t][j] = T(0);
          continue;
        }
        for (int t = 0; t < NT; ++t) z_[t] = static_cast<T>(rng.normal());
        const T g = gain_scale * chain_.gain(j);
        for (int t = 0; t < NT; ++t) {
          const T* row = Lc + packed_index(t, 0);
          T lz = T(0);
          for (int k = 0; k <= t; ++k) lz += row[k] * z_[k];
          samples_[s][t][j] = clamp(mean_[t][j] + g * lz, chain_.lower(j), chain_.upper(j));
        }
      }
      T reward = T(0), dmin = T(0);
      evaluate(samples_[s], rq, &reward, &dmin, nullptr);
      const T cost = rq.num_obstacles > 0 ? barrier(dmin) : T(0);
      feasible_[s] = cost < kInfeasible;
      score_[s] = feasible_[s] ? reward_weight_ * reward - cost : dmin;  // infeasible: keep the depth for a fallback
      clear_[s] = rq.num_obstacles > 0 ? dmin : T(1);
      if (feasible_[s]) ++feasible_count;
    }
    if (feasible_count == 0) {
      // Every sample enters the barrier's pole: weight them by how far they stay out instead.
      for (int s = 0; s < S; ++s) feasible_[s] = true;
    }
    P.best_sample = -1;
    T best = T(0);
    for (int s = 0; s < S; ++s)
      if (feasible_[s] && (P.best_sample < 0 || score_[s] > best)) {
        best = score_[s];
        P.best_sample = s;
      }
    // Weights: softmax(score / tau).
    P.tau = rq.temperature == Temperature::kFixed ? rq.tau : ess_temperature(m.ess_fraction * static_cast<T>(S));
    softmax_scores(P.tau);
    T ent = T(0), w2 = T(0);
    for (int s = 0; s < S; ++s) {
      if (w_[s] > T(0)) ent -= w_[s] * portable_log(w_[s]);
      w2 += w_[s] * w_[s];
    }
    P.entropy = ent;
    P.ess = w2 > T(0) ? T(1) / w2 : T(0);
    // Weighted plan.
    for (int t = 0; t < NT; ++t) {
      JointVec q = JointVec::Zero();
      for (int s = 0; s < S; ++s)
        if (w_[s] > T(0))
          for (int j = 0; j < nj; ++j) q[j] += w_[s] * samples_[s][t][j];
      chain_.clamp_to_limits(q);  // rounding only: a convex combination is inside the limits
      for (int j = 0; j < J; ++j) P.q[t][j] = q[j];
    }
    score_plan(rq, P, true);
  }

  /// P.reward and P.min_clearance of the joint path P.q; its FK paths into P when write_paths.
  void score_plan(const PlanRequest<Cfg>& rq, Plan<Cfg>& P, bool write_paths) noexcept {
    T reward = T(0), dmin = T(0);
    evaluate(P.q, rq, &reward, &dmin, write_paths ? &P : nullptr);
    P.reward = reward;
    P.min_clearance = rq.num_obstacles > 0 ? dmin : T(0);
  }

  T ik_tolerance() const noexcept { return T(0.02) * chain_.reach_scale() + T(1e-3); }

  T scale_feature(T v, int f) const noexcept {
    const T lo = m_->reward_min[f], hi = m_->reward_max[f];
    const T range = hi - lo;
    return range > T(0) ? (v - lo) / range : T(0);
  }

  void hold(const JointVec& q, Plan<Cfg>& P) noexcept {
    chain_.forward(q, frames_);
    for (int t = 0; t < NT; ++t) {
      for (int j = 0; j < J; ++j) P.q[t][j] = q[j];
      for (int c = 0; c < 3; ++c) P.ee[t][c] = P.prior_ee[t][c] = frames_[chain_.hand_frame()].p[c];
      for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 3; ++c) P.points[a][t][c] = frames_[chain_.point_frame(a)].p[c];
    }
    for (int j = 0; j < J; ++j) P.q_target[j] = q[j];
  }

  static Status finish(Plan<Cfg>& P, Status s) noexcept {
    P.status = s;
    return s;
  }

  // Reward (mean over steps) and min clearance over the four arm points of a joint path;
  // optionally writes the paths into P.
  void evaluate(const T (*path)[J], const PlanRequest<Cfg>& rq, T* reward, T* dmin, Plan<Cfg>* P) noexcept {
    const Model<Cfg>& m = *m_;
    T rsum = T(0);
    T best = T(0);
    bool first = true;
    for (int t = 0; t < NT; ++t) {
      JointVec q;
      for (int j = 0; j < J; ++j) q[j] = path[t][j];
      chain_.forward(q, frames_);
      const auto& pe = frames_[chain_.hand_frame()].p;
      T xs[3];
      for (int c = 0; c < 3; ++c) xs[c] = scale_feature(pe[c], K + c);
      T r = T(0);
      for (int a = 0; a < num_active_; ++a) {
        const int u = active_[a];
        const T* xu = m.reward_u + u * F + K;
        const T d2 = sqr(xs[0] - xu[0]) + sqr(xs[1] - xu[1]) + sqr(xs[2] - xu[2]);
        r += coef_[u] * portable_exp(-d2 * m.reward_inv2l2_x);
      }
      rsum += r;
      for (int a = 0; a < 4; ++a) {
        const auto& p = frames_[chain_.point_frame(a)].p;
        if (P)
          for (int c = 0; c < 3; ++c) P->points[a][t][c] = p[c];
        for (int o = 0; o < rq.num_obstacles; ++o) {
          const auto& ob = rq.obstacles[o];
          const T d = std::sqrt(sqr(p[0] - ob.center[0]) + sqr(p[1] - ob.center[1]) + sqr(p[2] - ob.center[2])) - ob.radius;
          if (first || d < best) {
            best = d;
            first = false;
          }
        }
      }
      if (P)
        for (int c = 0; c < 3; ++c) P->ee[t][c] = pe[c];
    }
    *reward = rsum / static_cast<T>(NT);
    *dmin = best;
  }

  void softmax_scores(T tau) noexcept {
    for (int s = 0; s < S; ++s) logit_[s] = feasible_[s] ? score_[s] / tau : -std::numeric_limits<T>::infinity();
    softmax(logit_, S, w_);
  }

  T ess_of(T tau) noexcept {
    softmax_scores(tau);
    T w2 = T(0);
    for (int s = 0; s < S; ++s) w2 += w_[s] * w_[s];
    return w2 > T(0) ? T(1) / w2 : T(0);
  }

  /// Bisection on log tau (60 steps) for ESS(tau) = target; ESS grows with tau.
  T ess_temperature(T target) noexcept {
    T lo_s = T(0), hi_s = T(0);
    bool first = true;
    for (int s = 0; s < S; ++s) {
      if (!feasible_[s]) continue;
      if (first || score_[s] < lo_s) lo_s = score_[s];
      if (first || score_[s] > hi_s) hi_s = score_[s];
      first = false;
    }
    const T range = hi_s - lo_s;
    if (first || !(range > T(0))) return T(1);
    T lo = portable_log(range) - T(12), hi = portable_log(range) + T(12);
    for (int it = 0; it < 60; ++it) {
      const T mid = T(0.5) * (lo + hi);
      if (ess_of(portable_exp(mid)) < target) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return portable_exp(hi);
  }

  const Model<Cfg>* m_ = nullptr;
  ChainT chain_{};
  FramePose<T> frames_[NF];
  JointVec mean_[NT];
  T samples_[S][NT][J] = {};
  T score_[S] = {};
  T clear_[S] = {};  // min clearance of each sample (m), with obstacles
  bool feasible_[S] = {};
  T logit_[S] = {};
  T w_[S] = {};
  T z_[NT] = {};
  T coef_[NU] = {};
  int active_[NU] = {};
  int num_active_ = 0;
  T reward_weight_ = T(1);
};

}  // namespace mf
