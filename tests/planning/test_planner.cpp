// Planning on the controller: GRP sampling, priors, reward, obstacles, determinism, bad inputs.
// Uses the Baxter fixture model as the controller loads it (runs in cross builds too).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "common/obstacle_on_path.hpp"
#include "common/worst_case.hpp"
#include "planning_fixture.hpp"

using Cfg = mf::SbcDouble;
using T = double;
constexpr int NT = Cfg::kSteps, J = Cfg::kJoints, S = Cfg::kSamples;

namespace {
double path_rms(const T (*a)[3], const Eigen::MatrixXd& b) {
  double s = 0;
  for (int t = 0; t < NT; ++t) s += (Eigen::Vector3d(a[t][0], a[t][1], a[t][2]) - b.row(t).transpose()).squaredNorm();
  return std::sqrt(s / NT);
}
Eigen::MatrixXd weighted_demo_path(const mf::Model<Cfg>& m, const T* w) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(NT, 3);
  double ws = 0;
  for (int i = 0; i < m.num_demos; ++i) ws += w[i];
  for (int i = 0; i < m.num_demos; ++i)
    for (int t = 0; t < NT; ++t)
      for (int c = 0; c < 3; ++c) p(t, c) += w[i] / ws * m.demo_robot[i * mf::Model<Cfg>::kDemoRobotStride + 3 * t + c];
  return p;
}
// Every step of the plan is q (the plan holds q).
bool holds(const mf::Plan<Cfg>& p, const mf::Planner<Cfg>& pl, const T* q) {
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < pl.chain().joints(); ++j)
      if (p.q[t][j] != q[j]) return false;
  return true;
}
bool finite_and_within_limits(const mf::Plan<Cfg>& p, const mf::Planner<Cfg>& pl) {
  const auto& ch = pl.chain();
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < ch.joints(); ++j)
      if (!std::isfinite(p.q[t][j]) || p.q[t][j] < ch.lower(j) || p.q[t][j] > ch.upper(j)) return false;
  for (int t = 0; t < NT; ++t)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(p.ee[t][c])) return false;
  return true;
}
}  // namespace

TEST_CASE("GRP mean weights pass through the anchors and end with the run-up heading", "[grp]") {
  mf::test::PlanningFixture<> fx;
  const T* W = fx.model->grp_mean_w;
  const T eps = fx.model->grp_eps;
  // Scalar anchors: start 0, end 1, final velocity v (normalised time).
  for (double v : {-2.0, 0.0, 3.0}) {
    double mu[NT];
    for (int t = 0; t < NT; ++t) mu[t] = W[3 * t] * 0.0 + W[3 * t + 1] * (1.0 - eps * v) + W[3 * t + 2] * 1.0;
    CHECK(std::fabs(mu[0]) < 1e-3);
    CHECK(std::fabs(mu[NT - 1] - 1.0) < 1e-3);
    // Slope over the last step, per unit normalised time, follows v's sign and roughly its size.
    const double slope = (mu[NT - 1] - mu[NT - 2]) * (NT - 1);
    INFO("v " << v << " end slope " << slope);
    if (v != 0.0) CHECK(slope * v > 0);
  }
  // Adding a heading changes the approach direction monotonically.
  double end_slope[2];
  for (int k = 0; k < 2; ++k) {
    const double v = k ? 4.0 : -4.0;
    const int t = NT - 2;
    end_slope[k] = (W[3 * (t + 1)] * 0 + W[3 * (t + 1) + 1] * (1 - eps * v) + W[3 * (t + 1) + 2]) -
                   (W[3 * t] * 0 + W[3 * t + 1] * (1 - eps * v) + W[3 * t + 2]);
  }
  CHECK(end_slope[1] > end_slope[0]);
}

TEST_CASE("GRP samples pass through the anchors and their statistics match the analytic covariance", "[grp]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(0, 1.0);
  rq.prior = mf::PriorMean::kPaper;
  rq.reward_weight = 1;  // sample (a model may have trained the reward out: then a free plan is its prior mean)
  const auto& ch = fx.planner->chain();
  const T* L = fx.model->grp_cov_l;
  // Analytic covariance of the time factor: C = L L^T.
  Eigen::MatrixXd Lm = Eigen::MatrixXd::Zero(NT, NT);
  for (int i = 0; i < NT; ++i)
    for (int k = 0; k <= i; ++k) Lm(i, k) = L[mf::packed_index(i, k)];
  const Eigen::MatrixXd C = Lm * Lm.transpose();
  const int seeds = 12;
  std::vector<Eigen::MatrixXd> resid(static_cast<std::size_t>(J), Eigen::MatrixXd::Zero(0, NT));
  std::vector<std::vector<double>> rows[J];
  for (int sd = 0; sd < seeds; ++sd) {
    rq.seed = static_cast<std::uint64_t>(1000 + sd);
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    const auto* smp = fx.planner->samples();
    const auto* mean = fx.planner->prior_mean();
    for (int s = 0; s < S; ++s)
      for (int j = 0; j < ch.joints(); ++j) {
        std::vector<double> r(NT);
        for (int t = 0; t < NT; ++t) r[static_cast<std::size_t>(t)] = (smp[s][t][j] - mean[t][j]) / ch.gain(j);
        rows[j].push_back(r);
      }
  }
  int checked = 0;
  for (int j = 0; j < ch.joints(); ++j) {
    // Skip joints whose samples reach a limit (clamping changes their statistics).
    const auto* mean = fx.planner->prior_mean();
    bool far = true;
    for (int t = 0; t < NT; ++t)
      if (mean[t][j] - 5 * ch.gain(j) < ch.lower(j) || mean[t][j] + 5 * ch.gain(j) > ch.upper(j)) far = false;
    if (!far) continue;
    ++checked;
    const double n = static_cast<double>(rows[j].size());
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(NT, NT);
    for (const auto& r : rows[j])
      for (int a = 0; a < NT; ++a)
        for (int b = 0; b < NT; ++b) E(a, b) += r[static_cast<std::size_t>(a)] * r[static_cast<std::size_t>(b)] / n;
    const double scale = C.diagonal().maxCoeff();
    INFO("joint " << j << " max |E - C| " << (E - C).cwiseAbs().maxCoeff() << " scale " << scale);
    CHECK((E - C).cwiseAbs().maxCoeff() < 0.1 * scale);
    // Anchors: spread near zero at both ends, not in the middle.
    CHECK(std::sqrt(E(0, 0)) < 0.05);
    CHECK(std::sqrt(E(NT - 1, NT - 1)) < 0.05);
    CHECK(std::sqrt(E(NT / 2, NT / 2)) > 0.3);
  }
  CHECK(checked >= 3);
}

TEST_CASE("the paper prior's mean ends at the target, the demo prior follows the weighted demonstrations",
          "[prior]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  double demo_err = 0, paper_err = 0;
  int n = 0;
  for (std::size_t i = 0; i < fx.test.demos.size(); i += 4) {
    auto rq = fx.observe(i, 1.0);
    const Eigen::MatrixXd wp = weighted_demo_path(*fx.model, fx.weights);
    rq.prior = mf::PriorMean::kPaper;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    const Eigen::Vector3d end(plan->prior_ee[NT - 1][0], plan->prior_ee[NT - 1][1], plan->prior_ee[NT - 1][2]);
    const Eigen::Vector3d target(plan->target[0], plan->target[1], plan->target[2]);
    CHECK((end - target).norm() < 0.02);
    paper_err += path_rms(plan->prior_ee, wp);
    rq.prior = mf::PriorMean::kDemo;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    demo_err += path_rms(plan->prior_ee, wp);
    ++n;
  }
  demo_err /= n;
  paper_err /= n;
  INFO("mean RMS to the weighted demonstrated path: demo prior " << demo_err << " m, paper prior " << paper_err << " m");
  CHECK(demo_err < 0.04);
  CHECK(paper_err > 2 * demo_err);
}

TEST_CASE("the reward scores demonstrated robot positions above far ones and matches a dense evaluation",
          "[reward]") {
  mf::test::PlanningFixture<> fx;
  const auto& m = *fx.model;
  constexpr int K = Cfg::kClusters, F = Cfg::kFeatures;
  int higher = 0, total = 0;
  for (std::size_t i = 0; i < fx.test.demos.size(); i += 3) {
    fx.observe(i, 1.0);
    const auto& d = fx.test.demos[i];
    const std::size_t mid = d.r.size() / 2;
    const T on[3] = {d.r[mid].x(), d.r[mid].y(), d.r[mid].z()};
    const T off[3] = {d.r[mid].x() + 0.4, d.r[mid].y() - 0.4, d.r[mid].z() + 0.3};
    const T r_on = fx.planner->reward_at(fx.rec->descriptor(), on);
    const T r_off = fx.planner->reward_at(fx.rec->descriptor(), off);
    higher += r_on > r_off;
    ++total;
    // Dense reference: features scaled, product kernel, plain sums.
    Eigen::VectorXd f = Eigen::VectorXd::Zero(F);
    for (int k = 0; k < m.num_clusters; ++k) f(k) = fx.rec->descriptor()[k];
    for (int c = 0; c < 3; ++c) f(K + c) = on[c];
    for (int q = 0; q < F; ++q) {
      const double range = m.reward_max[q] - m.reward_min[q];
      f(q) = range > 0 ? (f(q) - m.reward_min[q]) / range : 0.0;
    }
    double ref = 0;
    for (int u = 0; u < m.num_inducing; ++u) {
      const T* xu = m.reward_u + u * F;
      double dp = 0, dx = 0;
      for (int q = 0; q < K; ++q) dp += (f(q) - xu[q]) * (f(q) - xu[q]);
      for (int q = K; q < F; ++q) dx += (f(q) - xu[q]) * (f(q) - xu[q]);
      ref += m.reward_alpha[u] * std::exp(-dp * m.reward_inv2l2_phi - dx * m.reward_inv2l2_x);
    }
    CHECK(r_on == Approx(ref).epsilon(1e-12));
  }
  CHECK(higher == total);
}

TEST_CASE("a sphere on the plan is avoided by all four arm points, a far one changes nothing", "[obstacle]") {
  mf::test::PlanningFixture<> fx;
  auto free_plan = std::make_unique<mf::Plan<Cfg>>();
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  int avoided = 0, total = 0;
  for (std::size_t i = 0; i < fx.test.demos.size(); i += 5) {
    auto rq = fx.observe(i, 1.0);
    REQUIRE(fx.planner->plan(rq, free_plan.get()) == mf::Status::kOk);
    // Sphere centred on the free plan's hand path at its middle.
    rq.num_obstacles = 1;
    for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = free_plan->ee[NT / 2][c];
    rq.obstacles[0].radius = 0.05;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    // Minimum distance of hand, wrist, elbow and shoulder paths to the centre.
    double dmin = 1e9;
    for (int a = 0; a < 4; ++a)
      for (int t = 0; t < NT; ++t) {
        const Eigen::Vector3d p(plan->points[a][t][0], plan->points[a][t][1], plan->points[a][t][2]);
        const Eigen::Vector3d c(rq.obstacles[0].center[0], rq.obstacles[0].center[1], rq.obstacles[0].center[2]);
        dmin = std::min(dmin, (p - c).norm());
      }
    INFO(fx.test.demos[i].id << ": min distance " << dmin << " radius 0.05, rounds " << plan->rounds);
    CHECK(plan->min_clearance == Approx(dmin - 0.05).margin(1e-9));
    avoided += dmin > 0.05;
    ++total;
    CHECK(finite_and_within_limits(*plan, *fx.planner));
    // A sphere far away: the plan is unchanged, to 5 mrad per joint and 5 mm on the hand path
    // (the barrier's value far away varies by ~1e-3 over the samples; tau follows the scores).
    for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = 10.0 + c;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    double dq = 0, dx = 0;
    for (int t = 0; t < NT; ++t) {
      for (int j = 0; j < J; ++j) dq = std::max(dq, std::fabs(plan->q[t][j] - free_plan->q[t][j]));
      dx = std::max(dx, (Eigen::Vector3d(plan->ee[t][0], plan->ee[t][1], plan->ee[t][2]) -
                         Eigen::Vector3d(free_plan->ee[t][0], free_plan->ee[t][1], free_plan->ee[t][2])).norm());
    }
    CHECK(dq < 5e-3);
    CHECK(dx < 5e-3);
  }
  INFO(avoided << " of " << total << " plans avoid the sphere");
  CHECK(avoided == total);
}

TEST_CASE("a plan never passes through an obstacle: fallback to the best clearing sample, else hold",
          "[obstacle]") {
  mf::test::PlanningFixture<> fx;
  auto free_plan = std::make_unique<mf::Plan<Cfg>>();
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  SECTION("a sphere around the start pose: nothing clears it, the plan holds the start pose") {
    auto rq = fx.observe(4, 1.0);
    REQUIRE(fx.planner->plan(rq, free_plan.get()) == mf::Status::kOk);
    rq.num_obstacles = 1;
    for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = free_plan->ee[0][c];
    rq.obstacles[0].radius = 0.1;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kObstacleNotCleared);
    CHECK(plan->status == mf::Status::kObstacleNotCleared);
    CHECK(plan->rounds == rq.max_rounds);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
    CHECK(plan->min_clearance < 0);
    CHECK(finite_and_within_limits(*plan, *fx.planner));
  }
  SECTION("one round only: every result clears the sphere or holds, and some weighted plans needed the fallback") {
    int fallbacks = 0, cleared = 0, held = 0;
    for (std::size_t i = 0; i < fx.test.demos.size(); i += 2)
      for (double radius : {0.05, 0.08, 0.12}) {
        auto rq = fx.observe(i, 1.0);
        REQUIRE(fx.planner->plan(rq, free_plan.get()) == mf::Status::kOk);
        rq.num_obstacles = 1;
        rq.max_rounds = 1;
        for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = free_plan->ee[NT / 2][c];
        rq.obstacles[0].radius = radius;
        const mf::Status st = fx.planner->plan(rq, plan.get());
        INFO(fx.test.demos[i].id << " radius " << radius << ": " << mf::status_name(st) << ", clearance "
                                 << plan->min_clearance << ", chosen sample " << plan->chosen_sample);
        CHECK(finite_and_within_limits(*plan, *fx.planner));
        if (st == mf::Status::kObstacleNotCleared) {
          CHECK(holds(*plan, *fx.planner, rq.q_now));
          ++held;
          continue;
        }
        REQUIRE(st == mf::Status::kOk);
        CHECK(plan->min_clearance > 0);
        ++cleared;
        if (plan->chosen_sample >= 0) {
          ++fallbacks;
          const auto* smp = fx.planner->samples()[plan->chosen_sample];
          CHECK(std::memcmp(plan->q, smp, sizeof plan->q) == 0);
        }
      }
    INFO(cleared << " cleared (" << fallbacks << " by the fallback), " << held << " held");
    CHECK(fallbacks > 0);
    CHECK(cleared > held);
  }
}

TEST_CASE("every_inducing evaluates every inducing point (the exact reward) and the worst-case request takes every round",
          "[planner][worst]") {
  mf::test::PlanningFixture<> fx;
  const auto& m = *fx.model;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  int fewer = 0;
  for (std::size_t i = 0; i < fx.test.demos.size(); i += 7) {
    auto rq = fx.observe(i, 0.6);
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    const int active = fx.planner->num_active();
    CHECK(active >= 1);
    CHECK(active <= m.num_inducing);
    fewer += active < m.num_inducing;
    rq.every_inducing = true;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    CHECK(fx.planner->num_active() == m.num_inducing);
    // The plan's reward is the mean over its hand path of the dense reward r(p, x).
    double ref = 0;
    for (int t = 0; t < NT; ++t) ref += fx.planner->reward_at(rq.descriptor, plan->ee[t]);
    CHECK(plan->reward == Approx(ref / NT).epsilon(1e-12));

    mf::apps::make_worst_case(rq);
    for (int rounds : {3, 5}) {
      rq.max_rounds = rounds;
      CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kObstacleNotCleared);
      CHECK(plan->rounds == rounds);
      CHECK(fx.planner->num_active() == m.num_inducing);
      CHECK(holds(*plan, *fx.planner, rq.q_now));
      CHECK(finite_and_within_limits(*plan, *fx.planner));
    }
  }
  CHECK(fewer > 0);  // the default skips negligible inducing points (so every_inducing is a different case)
}

TEST_CASE("the predicted path's end is the plan's target", "[planner]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  const auto rq = fx.observe(5, 0.8);
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  for (int c = 0; c < 3; ++c) {
    CHECK(plan->target[c] == rq.prior_path[NT - 1][c]);
    CHECK(plan->target_velocity[c] == rq.prior_velocity_end[c]);
  }
}

TEST_CASE("final_pose is the demo prior's target, bad weights give their status and leave the outputs", "[planner]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(5, 0.8);
  rq.prior = mf::PriorMean::kDemo;
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  T x[3] = {}, xd[3] = {};
  REQUIRE(mf::final_pose(*fx.model, rq.demo_weights, x, xd) == mf::Status::kOk);
  for (int c = 0; c < 3; ++c) {
    CHECK(x[c] == plan->target[c]);
    CHECK(xd[c] == plan->target_velocity[c]);
  }
  std::vector<T> w(rq.demo_weights, rq.demo_weights + fx.model->num_demos);
  const T x0[3] = {x[0], x[1], x[2]};
  w[2] = -0.1;
  CHECK(mf::final_pose(*fx.model, w.data(), x, xd) == mf::Status::kInvalidArgument);
  std::fill(w.begin(), w.end(), T(0));
  CHECK(mf::final_pose(*fx.model, w.data(), x, xd) == mf::Status::kEmptyObservation);
  for (int c = 0; c < 3; ++c) CHECK(x[c] == x0[c]);
}

TEST_CASE("the same seed gives bit-identical plans, another seed another plan", "[planner]") {
  mf::test::PlanningFixture<> fx;
  auto a = std::make_unique<mf::Plan<Cfg>>();
  auto b = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(7, 0.6);
  rq.reward_weight = 1;  // sampled plans (with the reward trained out a free plan does not sample)
  rq.seed = 42;
  REQUIRE(fx.planner->plan(rq, a.get()) == mf::Status::kOk);
  REQUIRE(fx.planner->plan(rq, b.get()) == mf::Status::kOk);
  CHECK(std::memcmp(a->q, b->q, sizeof a->q) == 0);
  CHECK(std::memcmp(a->ee, b->ee, sizeof a->ee) == 0);
  rq.seed = 43;
  REQUIRE(fx.planner->plan(rq, b.get()) == mf::Status::kOk);
  CHECK(std::memcmp(a->q, b->q, sizeof a->q) != 0);
  CHECK(a->ess == Approx(0.1 * S).epsilon(0.05));  // tau chosen for the target effective sample size
}

TEST_CASE("bad inputs give a status and a safe plan: finite, within limits, holding", "[planner][bad-input]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  const auto& ch = fx.planner->chain();
  auto rq = fx.observe(3, 0.5);
  SECTION("non-finite start") {
    rq.q_now[2] = std::numeric_limits<T>::quiet_NaN();
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kNonFiniteInput);
    const auto rest = ch.rest_posture();
    CHECK(holds(*plan, *fx.planner, rest.data()));
  }
  SECTION("empty observation") {
    rq.prior_path = nullptr;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kEmptyObservation);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
    rq.prior = mf::PriorMean::kDemo;
    rq.demo_weights = nullptr;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kEmptyObservation);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
    T zeros[Cfg::kDemos] = {};
    rq.demo_weights = zeros;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kEmptyObservation);
  }
  SECTION("non-finite predicted path") {
    T path[NT][3];
    std::memcpy(path, rq.prior_path, sizeof path);
    path[NT / 2][1] = std::numeric_limits<T>::quiet_NaN();
    rq.prior_path = path;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kNonFiniteInput);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
  }
  SECTION("non-finite descriptor or obstacle") {
    T bad[Cfg::kClusters];
    std::memcpy(bad, rq.descriptor, sizeof bad);
    bad[1] = std::numeric_limits<T>::infinity();
    rq.descriptor = bad;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kNonFiniteInput);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
  }
  SECTION("more sampling rounds than kMaxPlanRounds") {
    rq.max_rounds = mf::kMaxPlanRounds + 1;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kInvalidArgument);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
    rq.max_rounds = mf::kMaxPlanRounds;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  }
  SECTION("garbage of every kind never gives garbage") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (int k = 0; k < 30; ++k) {
      auto r2 = rq;
      T w[Cfg::kDemos], p[Cfg::kClusters], path[NT][3];
      for (auto& x : w) x = k % 3 ? std::fabs(u(rng)) : u(rng);
      for (auto& x : p) x = u(rng);
      for (auto& row : path)
        for (auto& x : row) x = u(rng) / 100;
      r2.prior = k % 2 ? mf::PriorMean::kPredicted : mf::PriorMean::kDemo;
      r2.prior_path = path;
      for (auto& x : r2.q_now) x = u(rng);
      r2.demo_weights = w;
      r2.descriptor = p;
      r2.num_obstacles = k % 2;
      for (int c = 0; c < 3; ++c) r2.obstacles[0].center[c] = u(rng) / 1000;
      r2.obstacles[0].radius = std::fabs(u(rng)) / 1000;
      fx.planner->plan(r2, plan.get());
      CHECK(finite_and_within_limits(*plan, *fx.planner));
    }
  }
}

namespace {
// The skipping bound of planner.hpp ("Skipped reward terms") on one (t, j): the plan with skipped
// terms is within (e^(2 eps) - 1) (max - min over the samples) / 2 of the exact weights' plan at
// the same temperature. Returns the largest ratio |q - q_exact| / bound over the plan (<= 1:
// within the bound); the samples are the exact plan's (planner state after the exact plan).
double bound_ratio(const mf::Plan<Cfg>& approx, const mf::Plan<Cfg>& exact, const mf::Planner<Cfg>& pl, double eps) {
  const auto* smp = pl.samples();
  double worst = 0;
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < pl.chain().joints(); ++j) {
      double lo = smp[0][t][j], hi = lo;
      for (int s = 1; s < S; ++s) {
        lo = std::min(lo, smp[s][t][j]);
        hi = std::max(hi, smp[s][t][j]);
      }
      const double bound = std::expm1(2 * eps) * (hi - lo) / 2 + 1e-15;  // + rounding of the sums
      worst = std::max(worst, std::fabs(approx.q[t][j] - exact.q[t][j]) / bound);
    }
  return worst;
}
double max_diff(const mf::Plan<Cfg>& a, const mf::Plan<Cfg>& b) {
  double d = 0;
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < J; ++j) d = std::max(d, std::fabs(a.q[t][j] - b.q[t][j]));
  return d;
}
}  // namespace

TEST_CASE("skipped reward terms: plans within the stated bound of every_inducing's (both arms, obstacles)",
          "[planner][reward-bound]") {
  for (const char* model : {"baxter-sbc-double.mfm", "manipulator-x-sbc-double.mfm"}) {
    mf::test::PlanningFixture<> fx(model);
    auto plan = std::make_unique<mf::Plan<Cfg>>();
    auto exact = std::make_unique<mf::Plan<Cfg>>();
    int requests = 0, skipped = 0;
    double worst_fixed = 0, worst_ess = 0, worst_obstacle = 0;
    for (std::size_t i = 0; i < fx.test.demos.size(); i += 4) {  // demos of every cluster
      auto rq = fx.observe(i, 0.6);
      rq.reward_weight = 1;  // the paper's: sampled plans scored by the reward
      rq.seed = 11 + i;
      rq.full_grp_factor = true;  // the same samples for both (the comparison is of the reward only)
      for (int obstacle = 0; obstacle < 2; ++obstacle) {
        if (obstacle) mf::apps::obstacle_on_path(*plan, rq, T(0.05));
        auto ex = rq;
        ex.every_inducing = true;
        REQUIRE(fx.planner->plan(ex, exact.get()) == mf::Status::kOk);
        CHECK(exact->reward_skip == 0);
        REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
        INFO(model << " demo " << i << " obstacle " << obstacle);
        CHECK(plan->reward_skip <= rq.reward_tolerance);
        CHECK(plan->rounds == exact->rounds);
        skipped += max_diff(*plan, *exact) > 0;  // terms were skipped: the plan is not the exact one
        ++requests;
        if (obstacle) {
          // Several rounds: later rounds sample around the previous plan; measured, not bounded.
          worst_obstacle = std::max(worst_obstacle, max_diff(*plan, *exact));
          CHECK(max_diff(*plan, *exact) < 1e-6);
          continue;
        }
        // kEss: the temperature is found on the computed scores (tau of both within 1e-6).
        CHECK(plan->tau == Approx(exact->tau).epsilon(1e-6));
        worst_ess = std::max(worst_ess, bound_ratio(*plan, *exact, *fx.planner, rq.reward_tolerance));
        // The bound itself, at the same temperature (kFixed tau = the exact plan's).
        auto fq = rq, fe = ex;
        fq.temperature = fe.temperature = mf::Temperature::kFixed;
        fq.tau = fe.tau = exact->tau;
        REQUIRE(fx.planner->plan(fq, plan.get()) == mf::Status::kOk);
        REQUIRE(fx.planner->plan(fe, exact.get()) == mf::Status::kOk);
        worst_fixed = std::max(worst_fixed, bound_ratio(*plan, *exact, *fx.planner, rq.reward_tolerance));
      }
    }
    INFO(model << ": worst |dq| / bound: kFixed " << worst_fixed << ", kEss " << worst_ess << "; obstacle |dq| "
               << worst_obstacle);
    CHECK(worst_fixed <= 1);
    CHECK(worst_ess <= 1);
    CHECK(skipped >= requests / 2);  // the default really skips (else the comparison is empty)
    CHECK(worst_fixed > 0);
  }
}

TEST_CASE("skipped reward terms: a loose tolerance moves the plan beyond a tight one's bound, within its own",
          "[planner][reward-bound]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto exact = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(0, 0.6);
  rq.reward_weight = 1;
  rq.full_grp_factor = true;
  rq.temperature = mf::Temperature::kFixed;
  auto ex = rq;
  ex.every_inducing = true;
  REQUIRE(fx.planner->plan(ex, exact.get()) == mf::Status::kOk);
  rq.tau = ex.tau = exact->tau;
  REQUIRE(fx.planner->plan(ex, exact.get()) == mf::Status::kOk);
  rq.reward_tolerance = T(0.1);  // the loosest allowed: many more terms skipped
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  const int loose_active = fx.planner->num_active();
  CHECK(plan->reward_fallbacks == 0);
  CHECK(bound_ratio(*plan, *exact, *fx.planner, 0.1) <= 1);  // its own bound holds
  // ... but the plan moved: a bound of eps = 1e-7 would be violated (so the check can fail).
  CHECK(bound_ratio(*plan, *exact, *fx.planner, 1e-7) > 1);
  rq.reward_tolerance = T(1e-4);
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  CHECK(fx.planner->num_active() > loose_active);
}

TEST_CASE("skipped reward terms: where eps tau is below the bound the round is re-scored exactly",
          "[planner][reward-bound]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto exact = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(3, 0.6);
  rq.reward_weight = 1;
  rq.full_grp_factor = true;
  rq.temperature = mf::Temperature::kFixed;
  rq.tau = T(1e-7);  // far below sum|c| / 1000: the check fails
  auto ex = rq;
  ex.every_inducing = true;
  REQUIRE(fx.planner->plan(ex, exact.get()) == mf::Status::kOk);
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  CHECK(plan->reward_fallbacks == 1);
  CHECK(plan->reward_skip == 0);
  CHECK(fx.planner->num_active() == fx.model->num_inducing);
  CHECK(std::memcmp(plan->q, exact->q, sizeof plan->q) == 0);  // the exact plan, bit for bit
  // eps = 0 is the exact evaluation; outside [0, 0.1] is refused.
  rq.tau = T(1);
  rq.reward_tolerance = T(0);
  REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  CHECK(fx.planner->num_active() == fx.model->num_inducing);
  for (T bad : {T(-1e-3), T(0.2), std::numeric_limits<T>::quiet_NaN()}) {
    rq.reward_tolerance = bad;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kInvalidArgument);
    CHECK(holds(*plan, *fx.planner, rq.q_now));
  }
}

namespace {
// Largest |points(q) - forward(q)| over the four arm points and `n` random configurations
// within the limits (uniform in each joint's range); also the largest |hand_jacobian -
// position_jacobian of the hand| (the folded chain's Jacobian) and how many of points_lanes<4>'s
// values differ in any bit from points() of the same configuration (the lanes' contract).
template <class ChainT>
double fold_error(const ChainT& ch, int n, unsigned seed, double* jacobian_error = nullptr, int* lanes_differ = nullptr) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  mf::FramePose<T> fr[Cfg::kFrames];
  double worst = 0, jworst = 0;
  int differ = 0;
  constexpr int J = Cfg::kJoints;
  T qs[4][J] = {};
  for (int k = 0; k < n; ++k) {
    typename ChainT::JointVec q = ChainT::JointVec::Zero();
    for (int j = 0; j < ch.joints(); ++j) q[j] = ch.lower(j) + (ch.upper(j) - ch.lower(j)) * u(rng);
    ch.forward(q, fr);
    T pts[4][3];
    ch.points(q.data(), pts);
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(pts[a][c] - fr[ch.point_frame(a)].p[c]));
    typename ChainT::Jacobian Jf, Jh;
    typename ChainT::Vec3 hand;
    ch.position_jacobian(fr, ch.hand_frame(), Jf);
    ch.hand_jacobian(q, hand, Jh);
    jworst = std::max(jworst, (Jf - Jh).cwiseAbs().maxCoeff());
    jworst = std::max(jworst, (hand - fr[ch.hand_frame()].p).cwiseAbs().maxCoeff());
    for (int j = 0; j < J; ++j) qs[k % 4][j] = q[j];
    if (k % 4 == 3) {
      T lanes[4][3][4];
      ch.template points_lanes<4>(qs, lanes);
      for (int l = 0; l < 4; ++l) {
        T one[4][3];
        ch.points(qs[l], one);
        for (int a = 0; a < 4; ++a)
          for (int c = 0; c < 3; ++c) differ += std::memcmp(&one[a][c], &lanes[a][c][l], sizeof(T)) != 0;
      }
    }
  }
  if (jacobian_error) *jacobian_error = jworst;
  if (lanes_differ) *lanes_differ = differ;
  return worst;
}
}  // namespace

TEST_CASE("the folded chain's arm points equal the unfolded forward kinematics within 1e-12 m", "[kinematics][fold]") {
  for (const char* model : {"baxter-sbc-double.mfm", "manipulator-x-sbc-double.mfm"}) {
    mf::test::PlanningFixture<> fx(model);
    double jerr = -1;
    int differ = -1;
    const double err = fold_error(fx.planner->chain(), 2000, 5, &jerr, &differ);
    INFO(model << ": worst |points - forward| " << err << " m, |hand_jacobian - position_jacobian| " << jerr);
    CHECK(err < 1e-12);
    CHECK(err >= 0);
    CHECK(jerr < 1e-12);
    CHECK(jerr >= 0);
    CHECK(differ == 0);
  }
  // A chain with every case: fixed frames first and between joints (rotated), revolute joints
  // about z, -z and an oblique axis, a prismatic joint, points on the base, on a fixed frame and
  // on a joint frame.
  constexpr int nf = 7;
  const std::uint32_t types[nf] = {0, 1, 0, 1, 2, 1, 0};
  T data[nf * mf::format::kChainStride] = {};
  const double axes[nf][3] = {{0, 0, 1},    {0, 0, 1},          {0, 0, 1}, {0, 0, -1},
                              {0.6, 0, 0.8}, {0.48, -0.6, 0.64}, {0, 0, 1}};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int f = 0; f < nf; ++f) {
    T* c = data + f * mf::format::kChainStride;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(u(rng) * 3, axis).toRotationMatrix();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c[mf::format::kChainR + 3 * r + k] = R(r, k);
    for (int k = 0; k < 3; ++k) {
      c[mf::format::kChainP + k] = 0.3 * u(rng);
      c[mf::format::kChainAxis + k] = axes[f][k];
    }
    c[mf::format::kChainLower] = types[f] == 2 ? -0.2 : -3;
    c[mf::format::kChainUpper] = types[f] == 2 ? 0.3 : 3;
  }
  const int points[4] = {6, 4, 2, 0};
  mf::Chain<T, Cfg::kJoints, Cfg::kFrames> ch;
  REQUIRE(ch.bind(types, data, nf, points) == mf::Status::kOk);
  REQUIRE(ch.joints() == 4);
  double jerr = -1;
  int differ = -1;
  const double err = fold_error(ch, 2000, 7, &jerr, &differ);
  INFO("synthetic chain: worst |points - forward| " << err << " m, |hand_jacobian - position_jacobian| " << jerr);
  CHECK(err < 1e-12);
  CHECK(jerr < 1e-12);
  CHECK(jerr >= 0);
  CHECK(differ == 0);
}

TEST_CASE("the low-rank GRP factor reproduces the covariance within its tolerance with the fewest columns",
          "[grp][low-rank]") {
  for (const char* model : {"baxter-sbc-double.mfm", "manipulator-x-sbc-double.mfm"}) {
    mf::test::PlanningFixture<> fx(model);
    const auto& pl = *fx.planner;
    const T* L = fx.model->grp_cov_l;
    Eigen::MatrixXd Lm = Eigen::MatrixXd::Zero(NT, NT);
    for (int i = 0; i < NT; ++i)
      for (int k = 0; k <= i; ++k) Lm(i, k) = L[mf::packed_index(i, k)];
    const Eigen::MatrixXd C = Lm * Lm.transpose();
    const double maxvar = C.diagonal().maxCoeff();
    const int r = pl.grp_rank();
    INFO(model << ": rank " << r << ", residual " << pl.grp_rank_residual());
    CHECK(r >= 1);
    CHECK(r < NT / 2);  // a real saving on the bundled models
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(NT, NT);
    for (int t = 0; t < NT; ++t)
      for (int k = 0; k < NT; ++k) F(t, k) = pl.grp_factor()[k][t];
    CHECK(F.rightCols(NT - r).cwiseAbs().maxCoeff() == 0);  // unused columns
    const double tol = mf::Planner<Cfg>::kGrpRankTolerance * maxvar;
    const Eigen::MatrixXd R = C - F * F.transpose();
    CHECK(R.diagonal().maxCoeff() <= tol * (1 + 1e-9) + 1e-14);
    CHECK(R.cwiseAbs().maxCoeff() <= tol * (1 + 1e-9) + 1e-14);
    CHECK(R.diagonal().minCoeff() >= -1e-12);  // the residual is positive semidefinite (diagonal)
    CHECK(pl.grp_rank_residual() <= mf::Planner<Cfg>::kGrpRankTolerance);
    // The fewest columns: one fewer leaves more than the tolerance unexplained.
    const Eigen::MatrixXd F1 = F.leftCols(r - 1);
    CHECK((C - F1 * F1.transpose()).diagonal().maxCoeff() > tol);
    // full_grp_factor draws through L (the previous stream): another plan than the default.
    auto plan = std::make_unique<mf::Plan<Cfg>>();
    auto full = std::make_unique<mf::Plan<Cfg>>();
    auto rq = fx.observe(0, 0.6);
    rq.reward_weight = 1;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    rq.full_grp_factor = true;
    REQUIRE(fx.planner->plan(rq, full.get()) == mf::Status::kOk);
    CHECK(max_diff(*plan, *full) > 1e-6);
  }
}
