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
// Cost of plan(): T IK solves (kPredicted, kDemo) + R rounds of S * T * (FK of the 4 arm points
// + 4 * obstacles distances + at most N_U exponentials) + S * J * T * r multiply-adds and S * J * r
// normals (r = grp_rank(); T (T + 1) / 2 and T with the full factor), R = 1 without obstacles and at
// most PlanRequest::max_rounds (default 3, at most kMaxPlanRounds = 8) with them (a further round
// only while the plan touches one; a round re-scored exactly after a failed bound check, below,
// counts twice);
// R = 0 with w_R = 0 while the prior mean clears every obstacle. N_U counts the inducing points
// kept by the bound below (num_active(); all with PlanRequest::every_inducing), each step's
// exponentials only for the terms inside the cutoff, none in rounds scored with w_R = 0 (the
// barrier alone). The steps of a path are evaluated kStepLanes (Cfg::kStepLanes: 4, the MCU
// preset 1) at a time (one vector of lanes: forward kinematics by Chain::points_lanes, the reward's exponentials by
// portable_exp_lanes); the IK solves use the folded chain's hand Jacobian (Chain::hand_jacobian)
// and a Cholesky factor. Measured instructions: docs/architecture.md "Vectorised kernels".
// The worst case (every inducing point, max_rounds rounds, kObstacles obstacles) and its
// measured instruction bound: docs/architecture.md "Cost", `motionflow-bench --bound`.
// If the last round's weighted plan still touches an obstacle, the plan is that round's
// best-scoring sample that clears them all (Plan::chosen_sample); if no sample clears,
// kObstacleNotCleared and hold q_now: a plan never passes through an obstacle. Memory:
// sizeof(Planner<Cfg>), dominated by the S x T x J samples (samples() are the last sampled
// round's). Bad inputs give a status and a safe plan (hold q_now, or the rest posture if q_now is
// not finite): never a non-finite or out-of-limit output.
//
// Skipped reward terms (the bound; eps = PlanRequest::reward_tolerance, default 1e-4). The reward
// of a path is R = (1/T) sum_t sum_u c_u e^(-gamma_x |x_t - u|^2), c_u = alpha_u k_p(p, p_u)
// constant within a plan, every exponential in (0, 1]. Per plan: the inducing points with the
// smallest |c_u| (below a threshold) are dropped, their sum within B/2, B = eps sum_u |c_u| /
// 1000; the kept ones, in Morton order, form n_b blocks of 4 (coefficients C_b in absolute
// sum), and a step skips a block whose bounding box is at gamma_x d^2 > L_b = ln(2 n_b C_b / B)
// from the box around the hand positions of its group of kStepLanes steps (so from its own
// hand): its terms sum to less than C_b e^-L_b = B / (2 n_b), the skipped blocks to
// less than B/2. So every score w_R R_s moves by delta_s in [-w_R D, w_R D] with D = dropped +
// B/2 (Plan::reward_skip = w_R D / tau). After a round's temperature tau is known
// (kEss: found on the computed scores), the planner checks w_R D <= eps tau; where it fails
// (tau below about sum|c| / 1000: nearly equal scores) that round is re-scored with every
// term (the same samples; Plan::reward_fallbacks; the plan's later rounds stay exact). Then the
// spread of the delta_s / tau is at most 2 eps, and for that round:
//   - each weight is within a factor e^(+-2 eps) of softmax(exact scores / tau), so the weights'
//     L1 distance is at most e^(2 eps) - 1 (2.0e-4 at the default), and each planned joint angle
//     q[t][j] = sum_s w_s q_s[t][j] is within (e^(2 eps) - 1) (max_s - min_s of q_s[t][j]) / 2
//     of the exact weights' plan at the same tau: at most 1.0e-4 of the samples' spread (below
//     1e-4 rad for a spread under 1 rad);
//   - kEss: the exact scores' effective sample size at that tau is within a factor e^(+-4 eps)
//     of the target (tau is an ESS temperature of the exact scores to that tolerance);
//   - Plan::reward (of the plan's path) is within D of its exact value.
// Later rounds (with obstacles) sample around the previous round's plan, so their samples move
// with it; the bound above holds for each round's weights given its samples. Measured on the
// bundled models (12 requests each, reward weight 1, the same samples: full_grp_factor): plans
// within 4e-9 rad of every_inducing's without obstacles, 1.4e-8 rad with a sphere (2 to 3
// rounds); reward_skip at most 1.8e-5 (tests/planning/test_planner.cpp checks the bound). The
// exponentials are portable_exp_kernel's (the bits of portable_exp above -708, 0 below, where
// portable_exp is under 3.4e-308), each step's summed in one accumulator in a fixed order (the
// evaluated blocks in order, each block's points in order; the steps side by side as lanes):
// the same bits on every target, vectorised or not (AVX2 double in one vector; SSE2, NEON:
// two; the Cortex-M7: scalar). every_inducing (or eps
// = 0) is the exact evaluation: every point, every term, D = 0, never a fallback.
//
// Low-rank sampling. At bind time the GRP covariance Sigma = L L^T (T x T, the model's factor)
// is diagonalised (cyclic Jacobi, deterministic) and the fewest leading eigenpairs kept whose
// residual Sigma - F F^T (positive semidefinite) has every diagonal entry at most
// kGrpRankTolerance = 1e-5 of Sigma's largest variance (so every entry of the residual is, and
// each step's sampled standard deviation is short of the GRP's by at most 0.32 % of the
// largest): grp_rank() columns (11 of 50 on the bundled models). A sample then draws
// grp_rank() normals a joint instead of T and costs T grp_rank() multiply-adds instead of
// T (T + 1) / 2. This changes the random stream (and the sampled plans and their goldens) from
// the full factor's; PlanRequest::full_grp_factor draws through L as before (the worst case of
// cost, apps/common/worst_case.hpp, sets it). every_inducing changes only the reward: the same
// samples, so a plan beside its exact reference differs by the reward bound alone.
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
  bool full_grp_factor = false;        ///< draw the samples through the full Cholesky factor of the GRP
                                       ///< covariance (T normals a joint), not the
                                       ///< low-rank factor (file comment "Low-rank sampling")
  T reward_tolerance = T(1e-4);        ///< eps of the reward's skipping bound (file comment "Skipped reward
                                       ///< terms"): in [0, 0.1], else kInvalidArgument; 0 = every_inducing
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
  T reward_skip = T(0);    ///< w_R D / tau of the last round (D: the skipped reward's bound, file comment);
                           ///< at most the request's reward_tolerance, 0 when nothing was skipped
  int reward_fallbacks = 0;  ///< rounds re-scored exactly because the bound did not hold for their tau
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
  /// Steps of a path evaluated side by side (forward kinematics and reward, one lane each):
  /// Cfg::kStepLanes (4; 1 for the MCU preset, whose FPU is scalar).
  static constexpr int kStepLanes = Cfg::kStepLanes;
  using ChainT = Chain<T, J, NF>;
  using JointVec = typename ChainT::JointVec;
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  /// Binds a model with planning sections (kModelNoPlanning otherwise).
  Status bind(const Model<Cfg>& m) noexcept {
    const Status s = chain_.bind(m);
    if (s != Status::kOk) return s;
    m_ = &m;
    low_rank_factor();
    return Status::kOk;
  }
  /// Columns of the low-rank GRP factor (file comment "Low-rank sampling"); NT with none.
  int grp_rank() const noexcept { return rank_; }
  /// Largest unexplained variance of the low-rank factor over the steps, relative to the
  /// covariance's largest variance (at most kGrpRankTolerance).
  T grp_rank_residual() const noexcept { return rank_residual_; }
  static constexpr T kGrpRankTolerance = T(1e-5);
  /// The low-rank factor F, stored by columns: grp_factor()[k][t] = F(t, k), columns 0 ..
  /// grp_rank() - 1 used (the rest 0); F F^T is the GRP covariance to within kGrpRankTolerance of
  /// its largest variance.
  const T (*grp_factor() const noexcept)[NT] { return factor_; }
  const ChainT& chain() const noexcept { return chain_; }

  /// Plans; always writes a safe *out (see file comment). Returns out->status.
  Status plan(const PlanRequest<Cfg>& rq, Plan<Cfg>* out) noexcept {
    if (out == nullptr) return Status::kInvalidArgument;
    Plan<Cfg>& P = *out;
    P.best_sample = P.chosen_sample = -1;
    P.rounds = P.reward_fallbacks = 0;
    P.reward_skip = T(0);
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
        !std::isfinite(rq.reward_weight) || rq.reward_weight > T(1) ||
        !(rq.reward_tolerance >= T(0) && rq.reward_tolerance <= T(0.1)))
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
      T pts[4][3];
      chain_.points(mean_[t].data(), pts);  // as evaluate() computes a plan's paths (same bits)
      for (int c = 0; c < 3; ++c) P.prior_ee[t][c] = pts[0][c];
    }

    // Reward: the descriptor part of the product kernel is constant during a plan.
    prepare_reward(rq);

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
      const Rng rng_at_round = rng;
      sample_round(rq, rng, gain_scale, P);
      if (skip_bound_ > T(0) && !(reward_weight_ * skip_bound_ <= rq.reward_tolerance * P.tau)) {
        // The skipped reward could move a score by more than eps tau: this round (the same
        // samples: the generator restarts where it was) and the later ones with every term.
        exact_reward();
        rng = rng_at_round;
        sample_round(rq, rng, gain_scale, P);
        ++P.reward_fallbacks;
      }
      P.reward_skip = reward_weight_ * skip_bound_ / P.tau;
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
    const bool full = rq.full_grp_factor || rank_ >= NT;
    int feasible_count = 0;
    for (int s = 0; s < S; ++s) {
      for (int j = 0; j < J; ++j) {
        if (j >= nj) {
          for (int t = 0; t < NT; ++t) samples_[s][t][j] = T(0);
          continue;
        }
        const T g = gain_scale * chain_.gain(j);
        if (full) {
          for (int t = 0; t < NT; ++t) z_[t] = static_cast<T>(rng.normal());
          for (int t = 0; t < NT; ++t) {
            const T* row = Lc + packed_index(t, 0);
            T lz = T(0);
            for (int k = 0; k <= t; ++k) lz += row[k] * z_[k];
            samples_[s][t][j] = clamp(mean_[t][j] + g * lz, chain_.lower(j), chain_.upper(j));
          }
        } else {
          for (int k = 0; k < rank_; ++k) z_[k] = static_cast<T>(rng.normal());
          // F z by columns of F (rows of factor_): a loop over the steps the vectoriser takes,
          // each step's sum in the order k = 0, 1, ... (as a row times z).
          alignas(32) T lz[NT] = {};
          for (int k = 0; k < rank_; ++k) {
            const T zk = z_[k];
            const T* col = factor_[k];
            for (int t = 0; t < NT; ++t) lz[t] += col[t] * zk;
          }
          for (int t = 0; t < NT; ++t) samples_[s][t][j] = clamp(mean_[t][j] + g * lz[t], chain_.lower(j), chain_.upper(j));
        }
      }
      T reward = T(0), dmin = T(0);
      evaluate(samples_[s], rq, reward_weight_ > T(0), &reward, &dmin, nullptr);  // w_R = 0: the barrier alone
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
    // Weighted plan: sum_s w_s q_s, each entry's terms in the order s = 0, 1, ... (one flat loop
    // over the NT x J entries a sample, which the vectoriser takes; unused joints stay 0).
    T* acc = &P.q[0][0];
    for (int i = 0; i < NT * J; ++i) acc[i] = T(0);
    for (int s = 0; s < S; ++s)
      if (w_[s] > T(0)) {
        const T ws = w_[s];
        const T* q = &samples_[s][0][0];
        for (int i = 0; i < NT * J; ++i) acc[i] += ws * q[i];
      }
    for (int t = 0; t < NT; ++t) {
      JointVec q;
      for (int j = 0; j < J; ++j) q[j] = P.q[t][j];
      chain_.clamp_to_limits(q);  // rounding only: a convex combination is inside the limits
      for (int j = 0; j < J; ++j) P.q[t][j] = q[j];
    }
    score_plan(rq, P, true);
  }

  /// P.reward and P.min_clearance of the joint path P.q; its FK paths into P when write_paths.
  void score_plan(const PlanRequest<Cfg>& rq, Plan<Cfg>& P, bool write_paths) noexcept {
    T reward = T(0), dmin = T(0);
    evaluate(P.q, rq, true, &reward, &dmin, write_paths ? &P : nullptr);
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
    T pts[4][3];
    chain_.points(q.data(), pts);
    for (int t = 0; t < NT; ++t) {
      for (int j = 0; j < J; ++j) P.q[t][j] = q[j];
      for (int c = 0; c < 3; ++c) P.ee[t][c] = P.prior_ee[t][c] = pts[0][c];
      for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 3; ++c) P.points[a][t][c] = pts[a][c];
    }
    for (int j = 0; j < J; ++j) P.q_target[j] = q[j];
  }

  static Status finish(Plan<Cfg>& P, Status s) noexcept {
    P.status = s;
    return s;
  }

  /// The low-rank factor (bind time, file comment "Low-rank sampling"): Sigma = L L^T from the
  /// packed factor, its eigenvectors by cyclic Jacobi rotations (IEEE +, -, *, /, sqrt only, a
  /// fixed sweep order: the same bits on every target), worked in the samples' storage (free
  /// at bind time); the fewest leading eigenpairs whose residual variance is at most
  /// kGrpRankTolerance of the largest variance at every step, as factor_[t][k] = v_k[t]
  /// sqrt(lambda_k). O(NT^3) a sweep, at most 40 sweeps.
  void low_rank_factor() noexcept {
    static_assert(S * NT * J >= 2 * NT * NT, "the samples' storage holds the Jacobi work matrices");
    T* A = &samples_[0][0][0];  // NT x NT, row-major
    T* V = A + NT * NT;
    const T* L = m_->grp_cov_l;
    T maxvar = T(0);
    for (int i = 0; i < NT; ++i)
      for (int j = 0; j < NT; ++j) {
        T v = T(0);
        const int n = i < j ? i : j;
        for (int k = 0; k <= n; ++k) v += L[packed_index(i, k)] * L[packed_index(j, k)];
        A[i * NT + j] = v;
        V[i * NT + j] = i == j ? T(1) : T(0);
        if (i == j && v > maxvar) maxvar = v;
      }
    for (int sweep = 0; sweep < 40; ++sweep) {
      T off = T(0), diag = T(0);
      for (int i = 0; i < NT; ++i) {
        diag += A[i * NT + i] * A[i * NT + i];
        for (int j = i + 1; j < NT; ++j) off += A[i * NT + j] * A[i * NT + j];
      }
      if (!(off > T(1e-30) * diag)) break;
      for (int p = 0; p < NT - 1; ++p)
        for (int q = p + 1; q < NT; ++q) {
          const T apq = A[p * NT + q];
          if (apq == T(0)) continue;
          const T theta = (A[q * NT + q] - A[p * NT + p]) / (T(2) * apq);
          const T t = (theta >= T(0) ? T(1) : T(-1)) / (std::fabs(theta) + std::sqrt(theta * theta + T(1)));
          const T c = T(1) / std::sqrt(t * t + T(1)), sn = t * c;
          for (int k = 0; k < NT; ++k) {  // columns p, q
            const T akp = A[k * NT + p], akq = A[k * NT + q];
            A[k * NT + p] = c * akp - sn * akq;
            A[k * NT + q] = sn * akp + c * akq;
          }
          for (int k = 0; k < NT; ++k) {  // rows p, q
            const T apk = A[p * NT + k], aqk = A[q * NT + k];
            A[p * NT + k] = c * apk - sn * aqk;
            A[q * NT + k] = sn * apk + c * aqk;
          }
          for (int k = 0; k < NT; ++k) {
            const T vkp = V[k * NT + p], vkq = V[k * NT + q];
            V[k * NT + p] = c * vkp - sn * vkq;
            V[k * NT + q] = sn * vkp + c * vkq;
          }
        }
    }
    // Eigenpairs by decreasing eigenvalue (selection; ties by index), then the rank.
    int order[NT];
    bool used[NT] = {};
    for (int k = 0; k < NT; ++k) {
      int best = -1;
      for (int i = 0; i < NT; ++i)
        if (!used[i] && (best < 0 || A[i * NT + i] > A[best * NT + best])) best = i;
      used[best] = true;
      order[k] = best;
    }
    rank_ = NT;
    rank_residual_ = T(0);
    for (int r = 1; r < NT; ++r) {
      T worst = T(0);
      for (int t = 0; t < NT; ++t) {
        T res = T(0);
        for (int k = r; k < NT; ++k) {
          const T lam = A[order[k] * NT + order[k]];
          res += (lam > T(0) ? lam : T(0)) * sqr(V[t * NT + order[k]]);
        }
        worst = res > worst ? res : worst;
      }
      if (worst <= kGrpRankTolerance * maxvar) {
        rank_ = r;
        rank_residual_ = maxvar > T(0) ? worst / maxvar : T(0);
        break;
      }
    }
    for (int t = 0; t < NT; ++t)
      for (int k = 0; k < NT; ++k) {
        const T lam = k < rank_ ? A[order[k] * NT + order[k]] : T(0);
        factor_[k][t] = k < rank_ && lam > T(0) ? V[t * NT + order[k]] * std::sqrt(lam) : T(0);
      }
    for (int i = 0; i < 2 * NT * NT; ++i) A[i] = T(0);
  }

  /// The reward's per-plan part (file comment "Skipped reward terms"): descriptor factor x
  /// coefficient of every inducing point, the points kept (those above a threshold below which
  /// the |c_u| sum to at most half the budget) gathered into splat_
  /// (positions times sqrt(gamma_x), padded with zeros to a multiple of kBlock), the distance
  /// cutoff and the bound D. every_inducing or eps = 0: every point, no cutoff, D = 0.
  void prepare_reward(const PlanRequest<Cfg>& rq) noexcept {
    const Model<Cfg>& m = *m_;
    const int nk = m.num_clusters;
    const int nu = m.num_inducing;
    T p_scaled[F];
    for (int k = 0; k < K; ++k) p_scaled[k] = k < nk ? scale_feature(rq.descriptor[k], k) : T(0);
    coef_sum_ = T(0);
    for (int u = 0; u < nu; ++u) {
      const T* xu = m.reward_u + u * F;
      T d2 = T(0);
      for (int k = 0; k < K; ++k) d2 += sqr(p_scaled[k] - xu[k]);
      coef_[u] = m.reward_alpha[u] * portable_exp(-d2 * m.reward_inv2l2_phi);
      coef_sum_ += std::fabs(coef_[u]);
    }
    sqrt_gx_ = std::sqrt(m.reward_inv2l2_x);
    if (rq.every_inducing || !(rq.reward_tolerance > T(0)) || !(coef_sum_ > T(0))) {
      exact_reward();
      return;
    }
    // Budget D_max = eps sum|c| / kTauRatio: half for the dropped points, half for the cutoff.
    const T budget = rq.reward_tolerance * coef_sum_ / kTauRatio;
    // Drop the points with |c_u| below a threshold h, the largest h (bisection, 60 steps on
    // [0, max |c_u|]) whose dropped |c_u| sum to at most budget / 2.
    T cmax = T(0);
    for (int u = 0; u < nu; ++u) cmax = std::fabs(coef_[u]) > cmax ? std::fabs(coef_[u]) : cmax;
    T h_lo = T(0), h_hi = cmax;
    for (int it = 0; it < 60; ++it) {
      const T mid = T(0.5) * (h_lo + h_hi);
      T sum = T(0);
      for (int u = 0; u < nu; ++u) sum += std::fabs(coef_[u]) < mid ? std::fabs(coef_[u]) : T(0);
      if (sum <= T(0.5) * budget) {
        h_lo = mid;
      } else {
        h_hi = mid;
      }
    }
    T dropped = T(0);
    for (int u = 0; u < nu; ++u) {
      dropped_[u] = std::fabs(coef_[u]) < h_lo;
      if (dropped_[u]) dropped += std::fabs(coef_[u]);
    }
    T kept_sum = T(0);
    for (int u = 0; u < nu; ++u)
      if (!dropped_[u]) kept_sum += std::fabs(coef_[u]);
    skip_bound_ = dropped + (kept_sum > T(0) ? T(0.5) * budget : T(0));
    gather_active(false);
    // Cutoffs: block b (coefficients summing to C_b in absolute value) is skipped at a step when
    // gamma_x d^2 > L_b = ln(2 n_b C_b / budget) for d its box's distance from the hand, so its
    // terms sum to less than C_b e^-L_b = budget / (2 n_b) and a step's skipped blocks to less
    // than budget / 2 (n_b blocks). A block of zero coefficients is always skipped (exactly 0).
    cut_ = kept_sum > T(0);
    const int nb = num_padded_ / kBlock;
    for (int b = 0; b < nb; ++b) {
      T cb = T(0);
      for (int l = 0; l < kBlock; ++l) cb += std::fabs(splat_[b * kBlock + l][3][0]);
      const T arg = T(2) * static_cast<T>(nb) * cb / budget;
      block_cut_[b] = cb > T(0) ? (arg > T(1) ? portable_log(arg) : T(0)) : T(-1);
    }
  }

  /// Every inducing point, no cutoff (the exact reward; also the fallback).
  void exact_reward() noexcept {
    for (int u = 0; u < m_->num_inducing; ++u) dropped_[u] = false;
    cut_ = false;
    skip_bound_ = T(0);
    gather_active(true);
  }

  /// The active points in Morton (Z-curve) order of their position (10 bits an axis of the
  /// [0, 1] features; insertion sort, ties by index: deterministic), so each block of kBlock
  /// consecutive points is spatially compact; each block's bounding box (scaled) for the cutoff.
  /// Padding: coefficient 0 at the last point's position (the box stays the same).
  void gather_active(bool all) noexcept {
    const Model<Cfg>& m = *m_;
    num_active_ = 0;
    for (int u = 0; u < m.num_inducing; ++u) {
      if (!all && dropped_[u]) continue;
      const T* xu = m.reward_u + u * F + K;
      std::uint32_t key = 0;
      for (int c = 0; c < 3; ++c) {
        const T v = xu[c] < T(0) ? T(0) : (xu[c] > T(1) ? T(1) : xu[c]);
        const auto qv = static_cast<std::uint32_t>(v * T(1023));  // v in [0, 1] (NaN: 0)
        for (int bit = 0; bit < 10; ++bit) key |= ((qv >> bit) & 1u) << (3 * bit + c);
      }
      // Insertion by key (stable: after equal keys).
      int a = num_active_;
      while (a > 0 && morton_[a - 1] > key) {
        morton_[a] = morton_[a - 1];
        order_[a] = order_[a - 1];
        --a;
      }
      morton_[a] = key;
      order_[a] = u;
      ++num_active_;
    }
    num_padded_ = (num_active_ + kBlock - 1) / kBlock * kBlock;
    for (int a = 0; a < num_padded_; ++a) {
      const int u = order_[a < num_active_ ? a : num_active_ - 1];
      const T* xu = m.reward_u + u * F + K;
      const T v[4] = {xu[0] * sqrt_gx_, xu[1] * sqrt_gx_, xu[2] * sqrt_gx_, a < num_active_ ? coef_[u] : T(0)};
      for (int i = 0; i < 4; ++i)
        for (int l = 0; l < kStepLanes; ++l) splat_[a][i][l] = v[i];
    }
    for (int b = 0; b < num_padded_ / kBlock; ++b) {
      for (int c = 0; c < 3; ++c) {
        T lo = splat_[b * kBlock][c][0], hi = lo;
        for (int l = 1; l < kBlock; ++l) {
          const T x = splat_[b * kBlock + l][c][0];
          lo = x < lo ? x : lo;
          hi = x > hi ? x : hi;
        }
        box_lo_[c][b] = lo;
        box_hi_[c][b] = hi;
      }
    }
  }

  /// For each of kStepLanes hand positions x[.][l] (scaled by sqrt(gamma_x), consecutive steps
  /// of one path): sum_a c_a e^(-|x - u_a|^2) over the active points (u scaled too), with cut_
  /// the blocks of kBlock points skipped whose bounding box is farther than sqrt(block_cut_[b])
  /// from the box around the kStepLanes positions (so from each of them: prepare_reward's bound
  /// holds for every step). One accumulator a step, taking the evaluated blocks' terms in order
  /// (block, then point): the steps are the lanes, so the same order and bits on every target,
  /// vectorised (AVX2 double: one vector; NEON and SSE2 float) or not.
  void reward_lanes(const T (*x)[kStepLanes], T* r) noexcept {
    constexpr int L = kStepLanes;
    const int nb = num_padded_ / kBlock;
    T lo[3], hi[3];
    for (int c = 0; c < 3; ++c) {
      lo[c] = hi[c] = x[c][0];
      for (int l = 1; l < L; ++l) {
        lo[c] = x[c][l] < lo[c] ? x[c][l] : lo[c];
        hi[c] = x[c][l] > hi[c] ? x[c][l] : hi[c];
      }
    }
    // The blocks to evaluate, in order: with cut_ those whose squared distance from that box
    // (kBoxLanes blocks at a time; padding blocks' values are never read) is within their cutoff.
    alignas(32) T d2b[NBB];
    int blocks[NBB];
    int ne = 0;
    if (cut_) {
      using VB = Lanes<T, kBoxLanes>;
      for (int b0 = 0; b0 < nb; b0 += kBoxLanes) {
        VB d2 = lanes_splat<VB>(T(0));
        for (int c = 0; c < 3; ++c) {
          const VB below = lanes_load<VB>(box_lo_[c] + b0) - hi[c], above = lo[c] - lanes_load<VB>(box_hi_[c] + b0);
          const VB zero = lanes_splat<VB>(T(0));
          const VB e = below > zero ? below : (above > zero ? above : zero);  // at most one is positive
          d2 += e * e;
        }
        lanes_store(d2b + b0, d2);
      }
      for (int b = 0; b < nb; ++b) {  // branch-free compaction
        blocks[ne] = b;
        ne += d2b[b] > block_cut_[b] ? 0 : 1;
      }
    } else {
      for (int b = 0; b < nb; ++b) blocks[ne++] = b;
    }
    using V = Lanes<T, L>;
    const V x0 = lanes_load<V>(x[0]), x1 = lanes_load<V>(x[1]), x2 = lanes_load<V>(x[2]);
    V acc = lanes_splat<V>(T(0));
    for (int i = 0; i < ne; ++i) {
      const int b = blocks[i];
      for (int k = 0; k < kBlock; ++k) {
        const T(*u)[L] = splat_[b * kBlock + k];  // x, y, z, c in every lane
        const V dx = x0 - lanes_load<V>(u[0]), dy = x1 - lanes_load<V>(u[1]), dz = x2 - lanes_load<V>(u[2]);
        acc += lanes_load<V>(u[3]) * portable_exp_lanes<T, L>((-(dx * dx) - dy * dy) - dz * dz);  // -(dx^2 + dy^2 + dz^2)
      }
    }
    lanes_store(r, acc);
  }

  // Reward (mean over steps; with_reward false: 0, not computed) and min clearance over the four
  // arm points of a joint path (0 without obstacles); optionally writes the paths into P. The
  // steps in groups of kStepLanes (the last group's missing steps repeat its last one, their
  // results unused): one points_lanes and one reward_lanes a group.
  void evaluate(const T (*path)[J], const PlanRequest<Cfg>& rq, bool with_reward, T* reward, T* dmin,
                Plan<Cfg>* P) noexcept {
    constexpr int L = kStepLanes;
    T rsum = T(0);
    T best = std::numeric_limits<T>::infinity();
    for (int t0 = 0; t0 < NT; t0 += L) {
      const int n = NT - t0 < L ? NT - t0 : L;
      alignas(32) T q[L][J];
      for (int l = 0; l < L; ++l)
        for (int j = 0; j < J; ++j) q[l][j] = path[t0 + (l < n ? l : n - 1)][j];
      alignas(32) T pts[4][3][L];
      chain_.template points_lanes<L>(q, pts);  // the folded chain: hand, wrist, elbow, shoulder only
      if (with_reward) {
        alignas(32) T xs[3][L], r[L];
        for (int c = 0; c < 3; ++c)
          for (int l = 0; l < L; ++l) xs[c][l] = scale_feature(pts[0][c][l], K + c) * sqrt_gx_;
        reward_lanes(xs, r);
        for (int l = 0; l < n; ++l) rsum += r[l];
      }
      for (int a = 0; a < 4; ++a)
        for (int o = 0; o < rq.num_obstacles; ++o) {
          const auto& ob = rq.obstacles[o];
          alignas(32) T d[L];
          for (int l = 0; l < L; ++l)
            d[l] = std::sqrt(sqr(pts[a][0][l] - ob.center[0]) + sqr(pts[a][1][l] - ob.center[1]) +
                             sqr(pts[a][2][l] - ob.center[2])) - ob.radius;
          for (int l = 0; l < n; ++l) best = d[l] < best ? d[l] : best;
        }
      if (P)
        for (int l = 0; l < n; ++l)
          for (int c = 0; c < 3; ++c) {
            for (int a = 0; a < 4; ++a) P->points[a][t0 + l][c] = pts[a][c][l];
            P->ee[t0 + l][c] = pts[0][c][l];
          }
    }
    *reward = rsum / static_cast<T>(NT);
    *dmin = rq.num_obstacles > 0 ? best : T(0);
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
  // Reward, per plan: descriptor factor x coefficient of each inducing point, which are dropped;
  // the active ones as a structure of arrays in Morton order (padded to kBlock), the blocks'
  // bounding boxes.
  static constexpr int kBlock = 4;  // inducing points a block (the cutoff's unit)
  static constexpr int NUP = (NU + kBlock - 1) / kBlock * kBlock;
  static constexpr T kTauRatio = T(1000);  // the budget assumes tau >= sum|c| / kTauRatio; else a fallback
  alignas(32) T factor_[NT][NT] = {};  // the low-rank GRP factor by columns (factor_[k][t] = F(t, k)), rank_ used
  int rank_ = NT;
  T rank_residual_ = T(0);
  T coef_[NU] = {};
  bool dropped_[NU] = {};
  // Per active point a (Morton order, padded to kBlock): its scaled position x, y, z and
  // coefficient c, each in every lane (reward_lanes' operands; lane 0 for the boxes and cutoffs).
  alignas(32) T splat_[NUP][4][kStepLanes] = {};
  static constexpr int kBoxLanes = 4;  // block boxes tested side by side
  static constexpr int NBB = (NUP / kBlock + kBoxLanes - 1) / kBoxLanes * kBoxLanes;
  alignas(32) T box_lo_[3][NBB] = {};  // per axis, per block (structure of arrays)
  alignas(32) T box_hi_[3][NBB] = {};
  std::uint32_t morton_[NU] = {};
  int order_[NU] = {};
  T coef_sum_ = T(0);
  T sqrt_gx_ = T(1);
  bool cut_ = false;     // skip blocks past their cutoff (false: the exact reward)
  T block_cut_[NBB] = {};
  T skip_bound_ = T(0);  // D: the bound on how far the skipped terms move a score's reward
  int num_active_ = 0;
  int num_padded_ = 0;
  T reward_weight_ = T(1);
};

}  // namespace mf
