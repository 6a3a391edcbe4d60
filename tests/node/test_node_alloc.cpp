// No heap allocation in the node's steady-state loop: per processed sample (recognition,
// intention), per plan (planner, plan message) and per status, with the fake transport. The
// counting interposer (tests/alloc/alloc_counter.cpp) sees every thread, so the worker-thread
// variant counts the planner's thread too.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <thread>

#include "alloc/alloc_counter.hpp"
#include "fake_node_env.hpp"
#include "motionflow/controller/node.hpp"
#include "node_fixture.hpp"

using namespace mf::controller;
using namespace mf::controller::test;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kMs = 1'000'000;

void run_case(bool async) {
  const Fixture& fx = fixture();
  Options o;
  o.plan_async = async;
  o.replan_period_s = 0.5;  // many plans
  FakeClock clock;
  FakeTransport tr(clock);
  auto node = std::make_unique<Node<mf::SbcDouble>>(o, tr, clock);
  REQUIRE(node->bind(fx.model) == mf::Status::kOk);
  // Warm-up demo (first plan, first status, every code path once), then three more demos.
  std::int64_t t = 2 * kS;
  const char* ids[4] = {"center_handover_16", "right_handover_16", "right_swipe_16", "left_swipe_16"};
  std::int64_t warm_end = 0;
  for (int i = 0; i < 4; ++i) {
    t = tr.add_demo(demo(ids[i]), t) + 1500 * kMs;
    if (i == 0) warm_end = t;
  }
  // Bad samples in the measured part too.
  HandSample& bad = tr.add_point(t - 100 * kMs, 0.5, 0.1, 0.1);
  bad.wire_ok = false;
  auto step_until = [&](std::int64_t end) {
    while (clock.peek() < end) {
      node->step();
      if (async)
        while (node->plan_computing()) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  };
  step_until(warm_end);
  const std::size_t ints0 = tr.intentions.size(), plans0 = tr.plans.size(), st0 = tr.statuses.size();
  const std::uint64_t acc0 = node->counters().accepted;
  REQUIRE(plans0 >= 1);

  mf::test::alloc_guard_begin();
  step_until(t + 200 * kMs);
  const mf::test::AllocStats s = mf::test::alloc_guard_end();

  const std::uint64_t processed = node->counters().accepted - acc0;
  INFO("samples " << processed << ", plans " << tr.plans.size() - plans0 << ", statuses "
                  << tr.statuses.size() - st0 << ", allocations " << s.allocations << ", frees " << s.frees);
  CHECK(processed > 80);
  CHECK(tr.intentions.size() - ints0 == processed);
  CHECK(tr.plans.size() - plans0 >= 6);
  CHECK(tr.statuses.size() - st0 >= 6);
  CHECK(node->counters().rejected_total() == 1);
  CHECK(s.allocations == 0);
  CHECK(s.frees == 0);
  node->stop();
}
}  // namespace

TEST_CASE("node steady state allocates nothing per sample, plan or status (inline planning)", "[node][alloc]") {
  run_case(false);
}

TEST_CASE("node steady state allocates nothing per sample, plan or status (worker thread)", "[node][alloc]") {
  run_case(true);
}
