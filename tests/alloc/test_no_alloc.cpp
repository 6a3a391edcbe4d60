// Zero heap allocations in the run-time path: recognizer push / descriptor / demo weights (and
// the planner's replan, see test_no_alloc_plan). Counted by the interposer and by Eigen.
#include "eigen_guard.hpp"

#include <catch2/catch.hpp>

#include <memory>

#include "motionflow/model.hpp"
#include "motionflow/recognizer.hpp"
#include "support/synthetic_model.hpp"

namespace {
void* volatile g_sink;  // keeps the compiler from eliding the control allocations
}

TEST_CASE("the allocation counters see allocations (positive control)", "[alloc]") {
  mf::test::alloc_guard_begin();
  int* p = new int(3);
  g_sink = p;
  delete static_cast<int*>(g_sink);
  g_sink = std::malloc(16);
  std::free(g_sink);
  {
    Eigen::MatrixXd dynamic(8, 8);  // Eigen heap allocation: its runtime check must fire
    dynamic.setZero();
    g_sink = dynamic.data();
  }
  const mf::test::AllocStats s = mf::test::alloc_guard_end();
  CHECK(s.allocations >= 3);
  CHECK(s.frees >= 2);
  CHECK(s.eigen_assert_failures >= 1);
}

TEMPLATE_TEST_CASE("recognizer push, descriptor and demo weights allocate nothing", "[alloc]", mf::SbcDouble,
                   mf::SbcFloat, mf::McuFloat) {
  using Cfg = TestType;
  using T = typename Cfg::Scalar;
  const auto syn = mf::test::make_synthetic_model(3, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps,
                                                  Cfg::kVelWindow);
  mf::test::AlignedBytes bytes(mf::apps::serialize_model(syn.model, mf::apps::Capacities::of<Cfg>("t"), sizeof(T)));
  auto model = std::make_unique<mf::Model<Cfg>>();
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  // Loading, binding and streaming: all inside the guard.
  const mf::test::Track tr = mf::test::family_track(1, 6.0, 30.0, 0.3, 0.0);
  T w[Cfg::kDemos];
  mf::test::alloc_guard_begin();
  const mf::Status ls = mf::load_model<Cfg>(bytes.data(), bytes.size, model.get());
  const mf::Status bs = rec->bind(*model);
  int bad = 0;
  double checksum = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    T x[3] = {static_cast<T>(tr.p[i][0]), static_cast<T>(tr.p[i][1]), static_cast<T>(tr.p[i][2])};
    if (rec->push(tr.t[i], x) != mf::Status::kOk) ++bad;
    checksum += static_cast<double>(rec->descriptor()[0] + rec->confidence());
    if (rec->demo_weights(w) != mf::Status::kOk) ++bad;
  }
  const mf::test::AllocStats s = mf::test::alloc_guard_end();
  REQUIRE(ls == mf::Status::kOk);
  REQUIRE(bs == mf::Status::kOk);
  CHECK(bad == 0);
  CHECK(rec->grid_samples() > 50);
  CHECK(checksum > 0);
  CHECK(s.allocations == 0);
  CHECK(s.frees == 0);
  CHECK(s.eigen_assert_failures == 0);
}

#include <fstream>
#include <iterator>

#include "common/obstacle_on_path.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"

TEST_CASE("a full replan (recognize, final pose, GRP sampling, reward, obstacles) allocates nothing", "[alloc]") {
  using Cfg = mf::SbcDouble;
  std::ifstream f(std::string(MF_SOURCE_DIR) + "/fixtures/models/baxter-sbc-double.mfm", std::ios::binary);
  REQUIRE(f);
  const std::vector<unsigned char> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  mf::test::AlignedBytes bytes(raw);
  auto model = std::make_unique<mf::Model<Cfg>>();
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  auto planner = std::make_unique<mf::Planner<Cfg>>();
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto predictor = std::make_unique<mf::Predictor<Cfg>>();
  auto prediction = std::make_unique<mf::Prediction<Cfg>>();
  const mf::test::Track tr = mf::test::family_track(0, 3.0, 10.0, 0.2, 0.0);
  double w[Cfg::kDemos];
  mf::Status st[8];
  mf::test::alloc_guard_begin();
  st[0] = mf::load_model<Cfg>(bytes.data(), bytes.size, model.get());
  st[1] = rec->bind(*model);
  st[2] = planner->bind(*model);
  for (std::size_t i = 0; i < tr.t.size(); ++i) rec->push_vec(tr.t[i] + 100.0, tr.p[i] + Eigen::Vector3d(1.0, -0.1, -0.1));
  st[3] = rec->demo_weights(w);
  st[6] = predictor->bind(*model);
  st[7] = predictor->predict(*rec, mf::PredictRequest{}, prediction.get());
  mf::PlanRequest<Cfg> rq;
  rq.descriptor = rec->descriptor();
  rq.demo_weights = w;
  rq.prior_path = prediction->path;
  rq.prior_velocity_end = prediction->velocity_end;
  const auto rest = planner->chain().rest_posture();
  for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
  st[4] = planner->plan(rq, plan.get());
  const double d_obs = mf::apps::obstacle_on_path(*plan, rq, 0.05);  // away from the pinned ends
  st[5] = planner->plan(rq, plan.get());
  const mf::test::AllocStats s = mf::test::alloc_guard_end();
  for (mf::Status x : st) CHECK(x == mf::Status::kOk);
  CHECK(d_obs > 0.05);  // the sphere lies on the path, away from its ends
  CHECK(plan->rounds >= 1);
  CHECK(s.allocations == 0);
  CHECK(s.frees == 0);
  CHECK(s.eigen_assert_failures == 0);
}
