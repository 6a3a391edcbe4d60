// Partner prediction with trained models: the planner's kPredicted prior (target, the prior mean
// without a reward, the reward weight's checks, obstacles) and the predictor over the fixture
// models (exclusion by the bytes, float versus double); the trainer's leave-one-out calibration
// (prediction_loo) and conditioning on a small model trained here.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <vector>

#include "planning_fixture.hpp"
#include "support/synthetic_model.hpp"
#include "train/prediction_train.hpp"
#include "train/trainer.hpp"

using Cfg = mf::SbcDouble;
using T = double;
constexpr int NT = Cfg::kSteps, J = Cfg::kJoints;

namespace {

const std::string kFixtures = std::string(MF_SOURCE_DIR) + "/fixtures/";

bool holds(const mf::Plan<Cfg>& p, int joints, const T* q) {
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < joints; ++j)
      if (p.q[t][j] != q[j]) return false;
  return true;
}

double dist(const T* a, const T* b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// The observations the checks below run over: every `step`-th test demo at a few fractions.
template <class Visit>
void each_observation(mf::test::PlanningFixture<>& fx, std::size_t step, std::initializer_list<double> ratios, Visit&& visit) {
  for (std::size_t i = 0; i < fx.test.demos.size(); i += step)
    for (double ratio : ratios) {
      INFO("test demo " << i << " ratio " << ratio);
      visit(fx.observe(i, ratio));
    }
}

}  // namespace

TEST_CASE("kPredicted: the plan's target and heading are the prior path's end, or its last step", "[planner][predicted]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  int planned = 0;
  each_observation(fx, 3, {0.3, 0.7, 1.0}, [&](mf::PlanRequest<Cfg> rq) {
    REQUIRE(rq.prior == mf::PriorMean::kPredicted);  // the default
    // Another path than the prediction: shifted, and without an end velocity.
    T path[NT][3];
    for (int t = 0; t < NT; ++t)
      for (int c = 0; c < 3; ++c) path[t][c] = rq.prior_path[t][c] + (c == 0 ? 0.03 : c == 1 ? -0.02 : 0.01) * t / (NT - 1);
    rq.prior_path = path;
    rq.prior_velocity_end = nullptr;
    const mf::Status st = fx.planner->plan(rq, plan.get());
    if (st == mf::Status::kUnreachable) return;
    REQUIRE(st == mf::Status::kOk);
    ++planned;
    for (int c = 0; c < 3; ++c) {
      CHECK(plan->target[c] == path[NT - 1][c]);
      CHECK(plan->target_velocity[c] == (path[NT - 1][c] - path[NT - 2][c]) * (NT - 1));
    }
    // With an explicit end velocity, that one.
    const T v[3] = {0.1, -0.2, 0.3};
    rq.prior_velocity_end = v;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    for (int c = 0; c < 3; ++c) CHECK(plan->target_velocity[c] == v[c]);
  });
  CHECK(planned >= 6);
}

TEST_CASE("kPredicted with reward weight 0 and no obstacles: the plan is the prior mean", "[planner][predicted]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto other = std::make_unique<mf::Plan<Cfg>>();
  const auto& ch = fx.planner->chain();
  const int nj = ch.joints();
  mf::FramePose<T> fr[Cfg::kFrames];
  double worst_follow = 0;
  each_observation(fx, 3, {0.3, 0.7, 1.0}, [&](mf::PlanRequest<Cfg> rq) {
    rq.reward_weight = 0;
    REQUIRE(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
    CHECK(plan->rounds == 0);
    CHECK(plan->ess == Approx(Cfg::kSamples));
    CHECK(plan->entropy == Approx(std::log(static_cast<double>(Cfg::kSamples))));
    const auto* mean = fx.planner->prior_mean();
    bool is_mean = true, ee_is_prior = true;
    for (int t = 0; t < NT; ++t) {
      for (int j = 0; j < nj; ++j) is_mean = is_mean && plan->q[t][j] == mean[t][j];
      for (int c = 0; c < 3; ++c) ee_is_prior = ee_is_prior && plan->ee[t][c] == plan->prior_ee[t][c];
    }
    CHECK(is_mean);
    CHECK(ee_is_prior);
    // It starts at the arm's pose and follows the predicted path to its end within the IK
    // tolerance (2% of the arm's reach + 1 mm) plus the start's own offset from the path.
    typename mf::Planner<Cfg>::JointVec q0;
    for (int j = 0; j < J; ++j) q0[j] = rq.q_now[j];
    ch.forward(q0, fr);
    const T* start = fr[ch.hand_frame()].p.data();
    CHECK(dist(plan->ee[0], start) < 1e-6);  // the GRP mean weights pass through the anchor to ~1e-8
    const double tol = 0.02 * ch.reach_scale() + 1e-3;
    CHECK(dist(plan->ee[NT - 1], rq.prior_path[NT - 1]) < tol);
    const double offset = dist(start, rq.prior_path[0]);
    for (int t = 0; t < NT; ++t) {
      const double d = dist(plan->ee[t], rq.prior_path[t]);
      worst_follow = std::max(worst_follow, d - offset);
      CHECK(d <= offset + tol);
    }
    // No sampling: the seed does not matter.
    rq.seed = 977;
    REQUIRE(fx.planner->plan(rq, other.get()) == mf::Status::kOk);
    CHECK(std::memcmp(plan->q, other->q, sizeof plan->q) == 0);
  });
  INFO("largest distance from the predicted path beyond the start's offset: " << worst_follow << " m");
  CHECK(worst_follow < 0.02 * ch.reach_scale() + 1e-3);
}

TEST_CASE("kPredicted: a reward weight above 1 or not finite is rejected with a holding plan", "[planner][predicted][bad-input]") {
  mf::test::PlanningFixture<> fx;
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto rq = fx.observe(4, 0.6);
  const int nj = fx.planner->chain().joints();
  for (T bad : {1.5, 1.0 + 1e-9, 1e9, std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                -std::numeric_limits<T>::infinity()}) {
    INFO("reward weight " << bad);
    rq.reward_weight = bad;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kInvalidArgument);
    CHECK(plan->status == mf::Status::kInvalidArgument);
    CHECK(holds(*plan, nj, rq.q_now));
  }
  for (T good : {1.0, 0.5, 0.0, -1.0, -0.25}) {  // negative: the model's trained weight
    INFO("reward weight " << good);
    rq.reward_weight = good;
    CHECK(fx.planner->plan(rq, plan.get()) == mf::Status::kOk);
  }
}

TEST_CASE("kPredicted: obstacles on the predicted path are still avoided", "[planner][predicted][obstacle]") {
  mf::test::PlanningFixture<> fx;
  auto free_plan = std::make_unique<mf::Plan<Cfg>>();
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  const int nj = fx.planner->chain().joints();
  int cleared = 0, held = 0;
  each_observation(fx, 5, {0.6}, [&](mf::PlanRequest<Cfg> rq) {
    for (T w : {0.0, 1.0}) {
      rq.reward_weight = w;
      rq.num_obstacles = 0;
      if (fx.planner->plan(rq, free_plan.get()) != mf::Status::kOk) continue;
      // A sphere on the free plan's hand path, half way.
      rq.num_obstacles = 1;
      for (int c = 0; c < 3; ++c) rq.obstacles[0].center[c] = free_plan->ee[NT / 2][c];
      rq.obstacles[0].radius = 0.05;
      const mf::Status st = fx.planner->plan(rq, plan.get());
      INFO("reward weight " << w << " status " << static_cast<int>(st));
      REQUIRE((st == mf::Status::kOk || st == mf::Status::kObstacleNotCleared));
      if (st == mf::Status::kObstacleNotCleared) {
        CHECK(holds(*plan, nj, rq.q_now));
        ++held;
        continue;
      }
      CHECK(plan->rounds >= 1);
      CHECK(plan->min_clearance > 0);
      // Independently: all four arm points stay outside the sphere at every step.
      double closest = 1e9;
      for (int a = 0; a < 4; ++a)
        for (int t = 0; t < NT; ++t) closest = std::min(closest, dist(plan->points[a][t], rq.obstacles[0].center) - 0.05);
      CHECK(closest > 0);
      CHECK(closest == Approx(plan->min_clearance).margin(1e-9));
      ++cleared;
    }
  });
  INFO(cleared << " cleared, " << held << " held");
  CHECK(cleared > held);
}

TEST_CASE("fixture predictor: a demo left out is never used (its bytes changed: the same prediction)", "[predictor][exclude]") {
  std::ifstream f(kFixtures + "models/baxter-sbc-double.mfm", std::ios::binary);
  REQUIRE(f);
  const std::vector<unsigned char> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  mf::test::AlignedBytes a(raw), b(raw);
  auto ma = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(mf::load_model<Cfg>(a.data(), a.size, ma.get()) == mf::Status::kOk);
  REQUIRE(ma->has_planning);
  const int i = ma->num_demos / 3;
  // Demo i's stored human and partner paths and its timing, changed in the copy's bytes.
  auto change = [&](const T* section, int from, int count, T by) {
    const auto off = static_cast<std::size_t>(reinterpret_cast<const unsigned char*>(section + from) - a.data());
    for (int k = 0; k < count; ++k) {
      T v;
      std::memcpy(&v, b.data() + off + sizeof(T) * static_cast<std::size_t>(k), sizeof v);
      v += by;
      std::memcpy(b.data() + off + sizeof(T) * static_cast<std::size_t>(k), &v, sizeof v);
    }
  };
  change(ma->demo_robot_motion, 3 * NT * i, 3 * NT, 0.2);
  change(ma->demo_human_motion, 3 * NT * i, 3 * NT, -0.1);
  change(ma->demo_timing, 3 * i, 3, 0.7);
  std::uint32_t zero = 0;
  std::memcpy(b.data() + mf::format::kOffCrc, &zero, 4);
  const std::uint32_t crc = mf::format::crc32(b.data(), b.size);
  std::memcpy(b.data() + mf::format::kOffCrc, &crc, 4);
  auto mb = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(mf::load_model<Cfg>(b.data(), b.size, mb.get()) == mf::Status::kOk);
  REQUIRE(mb->demo_timing[3 * i] == Approx(ma->demo_timing[3 * i] + 0.7));

  auto ra = std::make_unique<mf::Recognizer<Cfg>>(), rb = std::make_unique<mf::Recognizer<Cfg>>();
  auto pa = std::make_unique<mf::Predictor<Cfg>>(), pb = std::make_unique<mf::Predictor<Cfg>>();
  auto oa = std::make_unique<mf::Prediction<Cfg>>(), ob = std::make_unique<mf::Prediction<Cfg>>();
  REQUIRE(ra->bind(*ma) == mf::Status::kOk);
  REQUIRE(rb->bind(*mb) == mf::Status::kOk);
  REQUIRE(pa->bind(*ma) == mf::Status::kOk);
  REQUIRE(pb->bind(*mb) == mf::Status::kOk);
  const auto test = mf::apps::read_demos_csv(kFixtures + "demos/test.csv");
  int differ = 0, compared = 0;
  for (std::size_t d = 0; d < test.demos.size(); d += 5) {
    const auto& demo = test.demos[d];
    ra->reset();
    rb->reset();
    for (std::size_t k = 0; k < demo.t.size(); ++k) {
      ra->push_vec(demo.t[k], demo.h[k]);
      rb->push_vec(demo.t[k], demo.h[k]);
      if (k % 7 != 3) continue;
      for (int v = 0; v < 3; ++v) {
        mf::PredictRequest rq;
        rq.duration_s = v == 0 ? demo.duration() : 0.0;
        rq.span = v == 0 ? mf::PredictSpan::kWhole : mf::PredictSpan::kRemaining;
        rq.temp = v == 2 ? 1.0 : 0;  // every cluster taking part
        rq.exclude_demo = i;
        REQUIRE(pa->predict(*ra, rq, oa.get()) == mf::Status::kOk);
        REQUIRE(pb->predict(*rb, rq, ob.get()) == mf::Status::kOk);
        INFO("test demo " << d << " sample " << k << " variant " << v);
        CHECK(std::memcmp(oa->path, ob->path, sizeof oa->path) == 0);
        CHECK(std::memcmp(oa->responsibility, ob->responsibility, sizeof oa->responsibility) == 0);
        CHECK(oa->onset_s == ob->onset_s);
        CHECK(oa->motion_s == ob->motion_s);
        CHECK(oa->span_s == ob->span_s);
        rq.exclude_demo = -1;  // the control
        REQUIRE(pa->predict(*ra, rq, oa.get()) == mf::Status::kOk);
        REQUIRE(pb->predict(*rb, rq, ob.get()) == mf::Status::kOk);
        differ += std::memcmp(oa->path, ob->path, sizeof oa->path) != 0;
        ++compared;
      }
    }
  }
  INFO(differ << " of " << compared << " predictions changed when the changed demo was used");
  CHECK(differ > compared / 4);
}

TEST_CASE("fixture predictor: at every sample of a stream a well-formed prediction, the onset observed once the hand moves",
          "[predictor]") {
  mf::test::PlanningFixture<> fx;
  const auto& m = *fx.model;
  auto& P = *fx.prediction;
  int before = 0, after = 0;
  for (std::size_t i = 0; i < fx.test.demos.size(); i += 4) {
    const auto& d = fx.test.demos[i];
    fx.rec->reset();
    bool observed = false;
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      REQUIRE(fx.rec->push_vec(d.t[k], d.h[k]) == mf::Status::kOk);
      REQUIRE(fx.predictor->predict(*fx.rec, mf::PredictRequest{}, &P) == mf::Status::kOk);  // the controller's
      INFO("test demo " << i << " sample " << k);
      CHECK(P.now_s == Approx(static_cast<double>(fx.rec->grid_samples() - 1) * m.dt).margin(1e-12));
      CHECK(P.start_s == P.now_s);
      CHECK(P.span_s >= std::max(2 * m.dt, 0.1 * P.motion_s) * (1 - 1e-12));
      CHECK(P.end_s == Approx(P.onset_s + P.motion_s).epsilon(1e-12));
      double sum = 0;
      bool nonneg = true, finite = true;
      for (int c = 0; c < Cfg::kClusters; ++c) {
        nonneg = nonneg && P.responsibility[c] >= 0 && (c < m.num_clusters || P.responsibility[c] == 0);
        sum += P.responsibility[c];
      }
      for (int t = 0; t < NT; ++t)
        for (int c = 0; c < 3; ++c) finite = finite && std::isfinite(P.path[t][c]);
      CHECK(sum == Approx(1.0).epsilon(1e-12));
      CHECK(nonneg);
      CHECK(finite);
      CHECK(P.onset_observed == fx.rec->motion().started());
      if (!P.onset_observed) {
        CHECK_FALSE(observed);
        CHECK(P.onset_s > P.now_s);
        CHECK(P.progress == 0.0);
        ++before;
        continue;
      }
      if (!observed) CHECK(P.onset_s == Approx(P.now_s).margin(1e-12));  // the onset is the newest sample
      observed = true;
      CHECK(P.onset_s <= P.now_s + 1e-12);
      CHECK(P.onset_s == Approx(static_cast<double>(fx.rec->motion().onset_index()) * m.dt).margin(1e-12));
      ++after;
    }
    CHECK(observed);
  }
  CHECK(before > 0);  // the recorded demos start at rest
  CHECK(after > before);
}

TEST_CASE("fixture predictor: the float and the double model agree", "[predictor][float]") {
  mf::test::PlanningFixture<mf::SbcDouble> fd;
  mf::test::PlanningFixture<mf::SbcFloat> ff("baxter-sbc-float.mfm");
  double worst_whole = 0, worst_resp = 0, mean_remaining = 0;
  int n = 0;
  for (std::size_t i = 0; i < fd.test.demos.size(); i += 4)
    for (double ratio : {0.2, 0.5, 0.8, 1.0}) {
      fd.observe(i, ratio);  // the whole motion, its duration given
      ff.observe(i, ratio);
      for (int t = 0; t < NT; ++t)
        for (int c = 0; c < 3; ++c)
          worst_whole = std::max(worst_whole, std::fabs(fd.prediction->path[t][c] - static_cast<double>(ff.prediction->path[t][c])));
      for (int k = 0; k < Cfg::kClusters; ++k)
        worst_resp = std::max(worst_resp, std::fabs(fd.prediction->responsibility[k] -
                                                    static_cast<double>(ff.prediction->responsibility[k])));
      // The rest of the motion, its duration estimated (a choice among candidates: compared on average).
      REQUIRE(fd.predictor->predict(*fd.rec, mf::PredictRequest{}, fd.prediction.get()) == mf::Status::kOk);
      REQUIRE(ff.predictor->predict(*ff.rec, mf::PredictRequest{}, ff.prediction.get()) == mf::Status::kOk);
      double s = 0;
      for (int t = 0; t < NT; ++t)
        for (int c = 0; c < 3; ++c) s += std::pow(fd.prediction->path[t][c] - static_cast<double>(ff.prediction->path[t][c]), 2);
      mean_remaining += std::sqrt(s / NT);
      ++n;
    }
  mean_remaining /= n;
  INFO("largest path difference (whole motion) " << worst_whole << " m, responsibility " << worst_resp
                                                  << ", mean path RMS difference (remaining motion) " << mean_remaining << " m");
  CHECK(worst_whole < 1e-3);
  CHECK(worst_resp < 1e-3);
  CHECK(mean_remaining < 1e-3);
}

// ---- the trainer's side: a small model trained here ----------------------------------------

namespace {

// The first `per_label` demos of each label of the fixture's training demos.
mf::apps::DemoSet subset(int per_label) {
  mf::apps::DemoSet all = mf::apps::read_demos_csv(kFixtures + "demos/train.csv");
  mf::apps::DemoSet s = all;
  s.demos.clear();
  std::vector<std::string> labels;
  std::vector<int> seen;
  for (const auto& d : all.demos) {
    const auto it = std::find(labels.begin(), labels.end(), d.label);
    const auto k = static_cast<std::size_t>(it - labels.begin());
    if (it == labels.end()) {
      labels.push_back(d.label);
      seen.push_back(0);
    }
    if (seen[k]++ < per_label) s.demos.push_back(d);
  }
  return s;
}

mf::apps::TrainResult train_small() {
  mf::apps::TrainOptions opt;
  opt.robot = mf::apps::RobotDescription{};  // a Cartesian robot spanning the data
  return mf::apps::train_model(subset(3), opt, mf::apps::preset_capacities("sbc"));
}

}  // namespace

TEST_CASE("prediction_loo: finite scores, the trained parameters are among the best of their neighbours", "[predictor][loo]") {
  const mf::apps::TrainResult res = train_small();
  const auto& m = res.model;
  const mf::apps::PredictionParams trained{m.predict_ridge, m.predict_temp, m.predict_shape};
  // The trained parameters and every one-parameter change to another value of the trainer's grids.
  std::vector<mf::apps::PredictionParams> cands = {trained};
  for (double v : {0.001, 0.01, 0.1, 1.0})
    if (v != trained.temp) cands.push_back({trained.ridge, v, trained.shape});
  for (double v : {0.0, 0.01, 0.1, 1.0})
    if (v != trained.shape) cands.push_back({trained.ridge, trained.temp, v});
  for (double v : {0.1, 0.3, 1.0, 3.0, 10.0, 100.0})
    if (v != trained.ridge) cands.push_back({v, trained.temp, trained.shape});
  REQUIRE(cands.size() == 1 + 3 + 3 + 5);
  const auto scores = mf::apps::prediction_loo(res, mf::apps::preset_capacities("sbc"), cands);
  REQUIRE(scores.size() == cands.size());
  int better = 0;
  double best = scores[0].objective();
  for (std::size_t c = 0; c < scores.size(); ++c) {
    const auto& s = scores[c];
    INFO("ridge " << s.params.ridge << " temp " << s.params.temp << " shape " << s.params.shape << ": whole " << s.rms_whole
                  << " remaining " << s.rms_remaining);
    CHECK(s.params.ridge == cands[c].ridge);
    CHECK(std::isfinite(s.rms_whole));
    CHECK(std::isfinite(s.rms_remaining));
    CHECK(s.rms_whole > 0);
    CHECK(s.rms_remaining > 0);
    CHECK(s.rms_whole < 1.0);  // m: within the scale of the motions
    if (s.objective() < scores[0].objective() * (1 - 1e-3)) ++better;
    best = std::min(best, s.objective());
  }
  // The trainer's coordinate descent (a change must gain 0.1 %) ends where no one-parameter
  // change gains more than that; two passes at most: allow one neighbour it did not revisit.
  CHECK(better <= 1);
  CHECK(scores[0].objective() <= 1.02 * best);
  // The same candidates score the same again (deterministic).
  const auto again = mf::apps::prediction_loo(res, mf::apps::preset_capacities("sbc"), {cands[0], cands[3]});
  CHECK(again[0].rms_whole == scores[0].rms_whole);
  CHECK(again[1].rms_remaining == scores[3].rms_remaining);
}

TEST_CASE("trained predictor: conditioning on a training demo's own observation finds its partner path", "[predictor]") {
  const mf::apps::TrainResult res = train_small();
  mf::test::AlignedBytes bytes(mf::apps::serialize_model(res.model, mf::apps::preset_capacities("sbc"), 8));
  auto model = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(mf::load_model<Cfg>(bytes.data(), bytes.size, model.get()) == mf::Status::kOk);
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  auto pred = std::make_unique<mf::Predictor<Cfg>>();
  auto out = std::make_unique<mf::Prediction<Cfg>>();
  REQUIRE(rec->bind(*model) == mf::Status::kOk);
  REQUIRE(pred->bind(*model) == mf::Status::kOk);
  const double dt = model->dt;
  const auto& tm = res.model;
  double tiny_sum = 0, huge_sum = 0;
  for (std::size_t i = 0; i < res.demos.size(); ++i) {
    const auto& d = res.demos[i];
    rec->reset();
    for (Eigen::Index k = 0; k < d.hx.rows(); ++k) {
      const Eigen::Vector3d x = d.hx.row(k).transpose();
      REQUIRE(rec->push_vec(static_cast<double>(k) * dt, x) == mf::Status::kOk);
    }
    // The demo's partner in the robot frame on its grid.
    const Eigen::MatrixXd rx =
        (tm.data_to_robot_scale * (d.rx * tm.data_to_robot_R.transpose())).rowwise() + tm.data_to_robot_t.transpose();
    auto rms = [&](double ridge) {
      mf::PredictRequest rq;
      rq.duration_s = static_cast<double>(d.hx.rows() - 1) * dt;
      rq.span = mf::PredictSpan::kWhole;
      rq.ridge = ridge;
      rq.shape = 0;
      REQUIRE(pred->predict(*rec, rq, out.get()) == mf::Status::kOk);
      double s = 0;
      int n = 0;
      for (int t = 0; t < NT; ++t) {
        const double tq = out->span_s * t / (NT - 1.0);
        if (tq < out->onset_s) continue;
        const double pos = std::min(tq / dt, static_cast<double>(rx.rows() - 1));
        const auto lo = std::min<Eigen::Index>(static_cast<Eigen::Index>(pos), rx.rows() - 2);
        const Eigen::RowVector3d want = rx.row(lo) + (pos - static_cast<double>(lo)) * (rx.row(lo + 1) - rx.row(lo));
        s += (Eigen::RowVector3d(out->path[t][0], out->path[t][1], out->path[t][2]) - want).squaredNorm();
        ++n;
      }
      return std::sqrt(s / std::max(n, 1));
    };
    const double tiny = rms(1e-6), huge = rms(1e9);
    INFO("demo " << i << ": RMS " << tiny << " m conditioned, " << huge << " m the clusters' mean");
    CHECK(tiny <= huge + 1e-9);
    tiny_sum += tiny;
    huge_sum += huge;
  }
  INFO("sums over the demos: " << tiny_sum << " conditioned, " << huge_sum << " mean");
  CHECK(tiny_sum < 0.5 * huge_sum);
}
