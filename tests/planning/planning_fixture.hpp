// Test support: the Baxter fixture model loaded as the controller loads it, the test demos, and
// a recognizer/predictor/planner over them.
#pragma once

#include <memory>
#include <string>

#include "common/demos_csv.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

namespace mf::test {

template <class Cfg = SbcDouble>
struct PlanningFixture {
  using T = typename Cfg::Scalar;
  port::ModelFile file;
  std::unique_ptr<Model<Cfg>> model = std::make_unique<Model<Cfg>>();
  std::unique_ptr<Recognizer<Cfg>> rec = std::make_unique<Recognizer<Cfg>>();
  std::unique_ptr<Planner<Cfg>> planner = std::make_unique<Planner<Cfg>>();
  std::unique_ptr<Predictor<Cfg>> predictor = std::make_unique<Predictor<Cfg>>();
  std::unique_ptr<Prediction<Cfg>> prediction = std::make_unique<Prediction<Cfg>>();
  apps::DemoSet test;
  T weights[Cfg::kDemos] = {};

  explicit PlanningFixture(const std::string& model_name = "baxter-sbc-double.mfm") {
    std::string err;
    const std::string dir = std::string(MF_SOURCE_DIR) + "/fixtures/";
    if (!port::load_model_file<Cfg>(dir + "models/" + model_name, &file, model.get(), &err)) FAIL(err);
    REQUIRE(rec->bind(*model) == Status::kOk);
    REQUIRE(planner->bind(*model) == Status::kOk);
    REQUIRE(predictor->bind(*model) == Status::kOk);
    test = apps::read_demos_csv(dir + "demos/test.csv");
  }

  /// Observes the first `ratio` of demo i; fills weights and the partner prediction of the
  /// whole motion (told its duration, the paper's protocol); returns a request for the default
  /// (kPredicted) prior starting at the demo's robot start (IK from the rest posture).
  PlanRequest<Cfg> observe(std::size_t i, double ratio) {
    const apps::Demo& d = test.demos[i];
    rec->reset();
    const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(ratio * static_cast<double>(d.t.size()))));
    for (std::size_t k = 0; k < n; ++k) REQUIRE(rec->push_vec(d.t[k], d.h[k]) == Status::kOk);
    REQUIRE(rec->demo_weights(weights) == Status::kOk);
    PredictRequest pq;
    pq.duration_s = d.duration();
    pq.span = PredictSpan::kWhole;
    REQUIRE(predictor->predict(*rec, pq, prediction.get()) == Status::kOk);
    PlanRequest<Cfg> rq;
    rq.descriptor = rec->descriptor();
    rq.demo_weights = weights;
    rq.prior_path = prediction->path;
    rq.prior_velocity_end = prediction->velocity_end;
    const auto& ch = planner->chain();
    FramePose<T> fr[Cfg::kFrames];
    auto q = ch.rest_posture();
    const Eigen::Matrix<T, 3, 1> start(static_cast<T>(d.r[0].x()), static_cast<T>(d.r[0].y()), static_cast<T>(d.r[0].z()));
    ch.ik(start, ch.hand_frame(), q, 60, model->ik_damping, T(0.01), fr);
    for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = q[j];
    return rq;
  }
};

}  // namespace mf::test
