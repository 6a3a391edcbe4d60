// Trainer side of planning (host: needs the URDF robots): the DMRL closed form against a dense
// reference, Cartesian and Manipulator-X models, and an unreachable target.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <map>
#include <memory>
#include <random>

#include "common/demos_csv.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "robots/robots.hpp"
#include "support/synthetic_model.hpp"
#include "train/trainer.hpp"

namespace {
const std::string kDir = std::string(MF_SOURCE_DIR) + "/fixtures/";

template <class Cfg>
struct Built {
  std::unique_ptr<mf::test::AlignedBytes> bytes;
  std::unique_ptr<mf::Model<Cfg>> model = std::make_unique<mf::Model<Cfg>>();
  explicit Built(const mf::apps::TrainedModel& m) {
    bytes = std::make_unique<mf::test::AlignedBytes>(
        mf::apps::serialize_model(m, mf::apps::Capacities::of<Cfg>("sbc"), sizeof(typename Cfg::Scalar)));
    REQUIRE(mf::load_model<Cfg>(bytes->data(), bytes->size, model.get()) == mf::Status::kOk);
  }
};

mf::apps::TrainResult train(const std::string& arm) {
  const auto set = mf::apps::read_demos_csv(kDir + "demos/train.csv");
  mf::apps::TrainOptions opt;
  opt.arm = arm;
  opt.robot = mf::apps::bundled_robot(arm);
  return mf::apps::train_model(set, opt, mf::apps::preset_capacities("sbc"));
}
}  // namespace

TEST_CASE("kernel DMRL: the closed form maximises the objective and matches a dense solve", "[reward]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int k = 4, nu = 40, nd = 300;
  Eigen::MatrixXd U(nu, k + 3), D(nd, k + 3);
  for (int i = 0; i < nu; ++i)
    for (int c = 0; c < k + 3; ++c) U(i, c) = u(rng);
  for (int i = 0; i < nd; ++i)
    for (int c = 0; c < k + 3; ++c) D(i, c) = u(rng) * u(rng);
  const double lp = 0.3, lx = 0.2, lambda = 1e-2, beta = 1e-3;
  const Eigen::VectorXd a = mf::apps::dmrl_fit(U, D, k, lp, lx, lambda, beta);
  // Dense reference written plainly.
  Eigen::MatrixXd K(nu, nu);
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(nu);
  auto kern = [&](const Eigen::RowVectorXd& x, const Eigen::RowVectorXd& y) {
    double dp = 0, dx = 0;
    for (int c = 0; c < k; ++c) dp += (x(c) - y(c)) * (x(c) - y(c));
    for (int c = k; c < k + 3; ++c) dx += (x(c) - y(c)) * (x(c) - y(c));
    return std::exp(-dp / (2 * lp * lp) - dx / (2 * lx * lx));
  };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nu; ++j) K(i, j) = kern(U.row(i), U.row(j));
    for (int d = 0; d < nd; ++d) mu(i) += kern(U.row(i), D.row(d)) / nd;
  }
  const Eigen::MatrixXd A = lambda * K + beta * Eigen::MatrixXd::Identity(nu, nu);
  const Eigen::VectorXd ref = A.fullPivLu().solve(K * mu);
  CHECK((a - ref).norm() <= 1e-8 * ref.norm());
  // Stationary point of V(a) = mu^T K a - lambda/2 a^T K a - beta/2 a^T a, and a maximum.
  auto V = [&](const Eigen::VectorXd& x) { return mu.dot(K * x) - 0.5 * lambda * x.dot(K * x) - 0.5 * beta * x.dot(x); };
  CHECK((K * mu - lambda * K * a - beta * a).norm() <= 1e-9 * (K * mu).norm());
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(nu, [&]() { return u(rng) - 0.5; });
    CHECK(V(a) >= V(a + 0.01 * d));
  }
}

TEST_CASE("a Cartesian model plans in task space with identity kinematics", "[planner][cartesian]") {
  const auto r = train("cartesian");
  Built<mf::SbcDouble> b(r.model);
  CHECK(b.model->num_joints == 3);
  auto rec = std::make_unique<mf::Recognizer<mf::SbcDouble>>();
  auto pl = std::make_unique<mf::Planner<mf::SbcDouble>>();
  auto plan = std::make_unique<mf::Plan<mf::SbcDouble>>();
  REQUIRE(rec->bind(*b.model) == mf::Status::kOk);
  REQUIRE(pl->bind(*b.model) == mf::Status::kOk);
  const auto test = mf::apps::read_demos_csv(kDir + "demos/test.csv");
  const auto& d = test.demos[5];
  for (std::size_t i = 0; i < d.t.size(); ++i) rec->push_vec(d.t[i], d.h[i]);
  double w[mf::SbcDouble::kDemos];
  REQUIRE(rec->demo_weights(w) == mf::Status::kOk);
  auto predictor = std::make_unique<mf::Predictor<mf::SbcDouble>>();
  auto prediction = std::make_unique<mf::Prediction<mf::SbcDouble>>();
  REQUIRE(predictor->bind(*b.model) == mf::Status::kOk);
  mf::PredictRequest pq;
  pq.duration_s = d.duration();
  pq.span = mf::PredictSpan::kWhole;
  REQUIRE(predictor->predict(*rec, pq, prediction.get()) == mf::Status::kOk);
  mf::PlanRequest<mf::SbcDouble> rq;
  rq.descriptor = rec->descriptor();
  rq.demo_weights = w;
  rq.prior_path = prediction->path;
  for (int c = 0; c < 3; ++c) rq.q_now[c] = d.r[0][c];
  REQUIRE(pl->plan(rq, plan.get()) == mf::Status::kOk);
  for (int t = 0; t < mf::SbcDouble::kSteps; ++t)
    for (int c = 0; c < 3; ++c) CHECK(plan->ee[t][c] == Approx(plan->q[t][c]).margin(1e-12));
  // Starts at the robot's start, ends near the demonstrated end.
  CHECK((Eigen::Vector3d(plan->ee[0][0], plan->ee[0][1], plan->ee[0][2]) - d.r[0]).norm() < 0.01);
  CHECK((Eigen::Vector3d(plan->ee[49][0], plan->ee[49][1], plan->ee[49][2]) - d.r.back()).norm() < 0.1);
}

TEST_CASE("Manipulator-X: demonstrations are rescaled into its workspace and plans reach the targets",
          "[planner][manipulator-x]") {
  const auto r = train("manipulator-x");
  CHECK(r.model.data_to_robot_scale < 0.5);
  Built<mf::SbcDouble> b(r.model);
  auto pl = std::make_unique<mf::Planner<mf::SbcDouble>>();
  REQUIRE(pl->bind(*b.model) == mf::Status::kOk);
  // Every demo's final robot position is reachable (IK within 1% of the arm's size).
  const auto& ch = pl->chain();
  mf::FramePose<double> fr[mf::SbcDouble::kFrames];
  int ok = 0;
  for (int i = 0; i < b.model->num_demos; ++i) {
    const double* f = b.model->demo_robot + i * mf::Model<mf::SbcDouble>::kDemoRobotStride + 3 * mf::SbcDouble::kSteps;
    auto q = ch.rest_posture();
    const auto res = ch.ik(Eigen::Vector3d(f[0], f[1], f[2]), ch.hand_frame(), q, 60, b.model->ik_damping, 0.004, fr);
    ok += res.status == mf::Status::kOk;
  }
  CHECK(ok == b.model->num_demos);
}

TEST_CASE("an unreachable target gives kUnreachable and a plan that holds the current pose", "[planner][bad-input]") {
  auto r = train("baxter");
  for (auto& p : r.model.demo_final_pos) p = Eigen::Vector3d(5.0, 5.0, 5.0);
  Built<mf::SbcDouble> b(r.model);
  auto pl = std::make_unique<mf::Planner<mf::SbcDouble>>();
  auto plan = std::make_unique<mf::Plan<mf::SbcDouble>>();
  REQUIRE(pl->bind(*b.model) == mf::Status::kOk);
  std::vector<double> w(static_cast<std::size_t>(b.model->num_demos), 1.0);
  double phi[mf::SbcDouble::kClusters] = {0.25, 0.25, 0.25, 0.25};
  mf::PlanRequest<mf::SbcDouble> rq;
  rq.descriptor = phi;
  rq.demo_weights = w.data();
  rq.prior = mf::PriorMean::kDemo;  // the demos' final pose, moved out of reach above
  const auto rest = pl->chain().rest_posture();
  for (int j = 0; j < 7; ++j) rq.q_now[j] = rest[j];
  CHECK(pl->plan(rq, plan.get()) == mf::Status::kUnreachable);
  for (int t = 0; t < mf::SbcDouble::kSteps; ++t)
    for (int j = 0; j < 7; ++j) CHECK(plan->q[t][j] == rest[j]);
  CHECK(plan->ik_error > 1.0);
}

TEST_CASE("the trainer refuses a model rate outside the format's valid range before resampling", "[train][params]") {
  const auto set = mf::apps::read_demos_csv(kDir + "demos/train.csv");
  mf::apps::TrainOptions opt;
  opt.robot = mf::apps::bundled_robot("baxter");
  for (double rate : {1e-300, 0.5, 10000.5, 1e300, -10.0}) {
    opt.rate = rate;
    INFO("rate " << rate);
    try {
      mf::apps::train_model(set, opt, mf::apps::preset_capacities("sbc"));
      FAIL("trained at an out-of-range rate");
    } catch (const mf::apps::DataError& e) {
      const std::string msg = e.what();
      CHECK(msg.find("--rate") != std::string::npos);
      CHECK(msg.find("[1, 10000] Hz") != std::string::npos);
    }
  }
}

TEST_CASE("the fuzzing preset: the trainer makes a model of a few KiB that loads for FuzzFloat", "[train][fuzz]") {
  // The first 2 demos of two modes (the preset holds 4 demos, 2 clusters), as the fuzz stage does.
  const auto all = mf::apps::read_demos_csv(kDir + "demos/train.csv");
  mf::apps::DemoSet set = all;
  set.demos.clear();
  std::map<std::string, int> seen;
  for (const auto& d : all.demos)
    if ((d.label == "center_handover" || d.label == "right_swipe") && ++seen[d.label] <= 2) set.demos.push_back(d);
  REQUIRE(set.demos.size() == 4);
  mf::apps::TrainOptions opt;
  opt.clusters = 2;
  opt.robot = mf::apps::bundled_robot("baxter");
  const auto caps = mf::apps::preset_capacities("fuzz");
  const auto r = mf::apps::train_model(set, opt, caps);
  const auto bytes = mf::apps::serialize_model(r.model, caps, 4);
  CHECK(bytes.size() < 8192);
  mf::test::AlignedBytes a(bytes);
  auto m = std::make_unique<mf::Model<mf::FuzzFloat>>();
  REQUIRE(mf::load_model<mf::FuzzFloat>(a.data(), a.size, m.get()) == mf::Status::kOk);
  CHECK(m->has_planning);
  CHECK(m->num_clusters == 2);
}
