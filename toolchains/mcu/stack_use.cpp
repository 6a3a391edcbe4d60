// Stack use of the core's calls on the Cortex-M7, measured by painting (stack_paint.h), with the
// controller's workload of the demo image: the MCU model linked into flash (mcu_data.hpp),
// preset mf::McuFloat, the first test demo of each label streamed sample by sample, one
// prediction and one plan after each demo. Prints the peak bytes of mf::load_model,
// Recognizer::push, Predictor::predict and Planner::plan and checks that each fits the stack the
// linker script gives this image (its default, as the demo image has it), from where it is
// called. A first case checks the measurement itself: a call that writes a 4-KiB local array is
// measured as at least 4 KiB.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>

#include "mcu_data.hpp"
#include "mcu_workspace.hpp"
#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "stack_paint.h"

namespace {

using namespace mf_mcu;  // Cfg, T and the static run-time objects (mcu_workspace.hpp)

__attribute__((noinline)) void use_4k(void* arg) {
  volatile unsigned char buf[4096];
  for (unsigned i = 0; i < sizeof buf; ++i) buf[i] = static_cast<unsigned char>(i);
  *static_cast<unsigned*>(arg) = buf[100];
}

struct LoadCall {
  mf::Status status = mf::Status::kNotReady;
};
void call_load(void* a) {
  mf::LoadDiagnostics diag;
  static_cast<LoadCall*>(a)->status = mf::load_model<Cfg>(kModelBytes, kModelSize, &g_model, &diag);
}

struct PushCall {
  double t = 0;
  T x[3] = {};
  mf::Status status = mf::Status::kNotReady;
};
void call_push(void* a) {
  auto* c = static_cast<PushCall*>(a);
  c->status = g_rec.push(c->t, c->x);
}

struct PredictCall {
  mf::Status status = mf::Status::kNotReady;
};
void call_predict(void* a) {
  static_cast<PredictCall*>(a)->status = g_predictor.predict(g_rec, mf::PredictRequest{}, &g_prediction);
}

struct PlanCall {
  mf::PlanRequest<Cfg> rq;
  mf::Status status = mf::Status::kNotReady;
};
void call_plan(void* a) {
  auto* c = static_cast<PlanCall*>(a);
  c->status = g_planner.plan(c->rq, &g_plan);
}

}  // namespace

TEST_CASE("stack painting measures what a call writes", "[stack]") {
  unsigned sink = 0;
  const std::size_t used = mf_stack_measure(&use_4k, &sink);
  INFO("a 4-KiB local array measured as " << used << " bytes");
  CHECK(used >= 4096);
  CHECK(used < 4096 + 256);
  CHECK(sink == 100);
}

TEST_CASE("stack use of load_model, Recognizer::push, Predictor::predict, Planner::plan (McuFloat)", "[stack]") {
  const std::size_t stack = mf_stack_size();
  const std::size_t free_here = mf_stack_free();
  std::printf("  stack: %u bytes (linker script), %u free below the caller\n", static_cast<unsigned>(stack),
              static_cast<unsigned>(free_here));

  LoadCall lc;
  const std::size_t load = mf_stack_measure(&call_load, &lc);
  REQUIRE(lc.status == mf::Status::kOk);
  REQUIRE(g_rec.bind(g_model) == mf::Status::kOk);
  REQUIRE(g_planner.bind(g_model) == mf::Status::kOk);
  REQUIRE(g_predictor.bind(g_model) == mf::Status::kOk);

  std::size_t push = 0, predict = 0, plan = 0;
  int pushes = 0, plans = 0;
  const int n_demos = static_cast<int>(sizeof(kDemos) / sizeof(kDemos[0]));
  for (int d = 0; d < n_demos; ++d) {
    g_rec.reset();
    for (int i = 0; i < kDemos[d].count; ++i) {
      const McuSample& s = kSamples[kDemos[d].first + i];
      PushCall pc;
      pc.t = s.t;
      pc.x[0] = s.x;
      pc.x[1] = s.y;
      pc.x[2] = s.z;
      const std::size_t u = mf_stack_measure(&call_push, &pc);
      REQUIRE(pc.status == mf::Status::kOk);
      push = u > push ? u : push;
      ++pushes;
    }
    PredictCall qc;
    const std::size_t uq = mf_stack_measure(&call_predict, &qc);
    REQUIRE(qc.status == mf::Status::kOk);
    predict = uq > predict ? uq : predict;

    static T w[Cfg::kDemos];
    REQUIRE(g_rec.demo_weights(w) == mf::Status::kOk);
    static PlanCall c;
    c.rq = mf::PlanRequest<Cfg>{};
    c.rq.descriptor = g_rec.descriptor();
    c.rq.demo_weights = w;
    c.rq.prior_path = g_prediction.path;
    c.rq.prior_velocity_end = g_prediction.velocity_end;
    const auto rest = g_planner.chain().rest_posture();
    for (int j = 0; j < Cfg::kJoints; ++j) c.rq.q_now[j] = rest[j];
    const std::size_t up = mf_stack_measure(&call_plan, &c);
    REQUIRE(c.status == mf::Status::kOk);
    plan = up > plan ? up : plan;
    ++plans;
  }
  std::printf("  stack: load_model %u B, Recognizer::push %u B (peak of %d), Predictor::predict %u B (peak of %d), "
              "Planner::plan %u B (peak of %d)\n",
              static_cast<unsigned>(load), static_cast<unsigned>(push), pushes, static_cast<unsigned>(predict), plans,
              static_cast<unsigned>(plan), plans);
  // Each fits what is left of the stack where it was called (a result equal to free_here would
  // mean every painted word was overwritten: an overflow).
  CHECK(load < free_here);
  CHECK(push < free_here);
  CHECK(predict < free_here);
  CHECK(plan < free_here);
  CHECK(pushes > 10);
  // Each writes some stack (the measurement sees the call).
  CHECK(load > 0);
  CHECK(push > 0);
  CHECK(plan > 0);
}
