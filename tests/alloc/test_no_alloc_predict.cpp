// Zero heap allocations in the partner prediction: binding the predictor, the recognizer's
// motion track (onsets, pauses, compactions, the change-of-intention restart) and predict() for
// every kind of request, over the synthetic planning model in every preset and scalar type.
#include "eigen_guard.hpp"

#include <catch2/catch.hpp>

#include <memory>

#include "motionflow/model.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "support/synthetic_planning.hpp"

TEMPLATE_TEST_CASE("partner prediction allocates nothing", "[alloc][predictor]", mf::SbcDouble, mf::SbcFloat, mf::McuFloat) {
  using Cfg = TestType;
  using T = typename Cfg::Scalar;
  auto sp = mf::test::make_synthetic_planning(3, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps, Cfg::kFeatures,
                                              Cfg::kVelWindow);
  sp.syn.model.switch_window = 6;  // the restart runs too
  sp.syn.model.motion_pause = 4;
  mf::test::AlignedBytes bytes(mf::apps::serialize_model(sp.syn.model, mf::apps::Capacities::of<Cfg>("t"), sizeof(T)));
  auto model = std::make_unique<mf::Model<Cfg>>();
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  auto pred = std::make_unique<mf::Predictor<Cfg>>();
  auto out = std::make_unique<mf::Prediction<Cfg>>();
  // A stream of two demos of different families with a long rest between them (a pause).
  mf::test::Track tr = sp.streams[0];
  const mf::test::Track& second = sp.streams[7];
  for (int r = 0; r < 15; ++r) {
    tr.t.push_back(tr.t.back() + 0.1);
    tr.p.push_back(tr.p.back());
  }
  const double t0 = tr.t.back() + 0.1;
  for (std::size_t i = 0; i < second.t.size(); ++i) {
    tr.t.push_back(t0 + second.t[i]);
    tr.p.push_back(second.p[i]);
  }
  int bad = 0, predictions = 0;
  double checksum = 0;
  mf::test::alloc_guard_begin();
  const mf::Status ls = mf::load_model<Cfg>(bytes.data(), bytes.size, model.get());
  const mf::Status rs = rec->bind(*model);
  const mf::Status ps = pred->bind(*model);
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    if (rec->push_vec(tr.t[i], tr.p[i]) != mf::Status::kOk) ++bad;
    for (int v = 0; v < 4; ++v) {
      mf::PredictRequest rq;
      rq.duration_s = v == 0 ? tr.t.back() : 0.0;
      rq.span = v == 0 ? mf::PredictSpan::kWhole : mf::PredictSpan::kRemaining;
      rq.exclude_demo = v == 2 ? static_cast<int>(i % 9) : -1;
      rq.shape = v == 3 ? 1.0 : -1;
      if (pred->predict(*rec, rq, out.get()) != mf::Status::kOk) ++bad;
      ++predictions;
      checksum += static_cast<double>(out->path[Cfg::kSteps - 1][0]);
    }
  }
  const mf::test::AllocStats s = mf::test::alloc_guard_end();
  REQUIRE(ls == mf::Status::kOk);
  REQUIRE(rs == mf::Status::kOk);
  REQUIRE(ps == mf::Status::kOk);
  CHECK(bad == 0);
  CHECK(predictions > 200);
  CHECK(checksum != 0);
  CHECK(rec->motion().onsets() >= 2);  // the pause started a second motion
  CHECK(rec->switches() >= 1);         // and the change of intention restarted the track
  CHECK(s.allocations == 0);
  CHECK(s.frees == 0);
  CHECK(s.eigen_assert_failures == 0);
}
