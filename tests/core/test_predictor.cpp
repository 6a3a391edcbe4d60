// Partner prediction (predictor.hpp) over the synthetic planning model (no trainer pipeline):
// statuses, the output span, responsibilities, the onset before the hand moved, the
// large-ridge limit against an independent mean of the stored partner paths, conditioning,
// leave-one-out exclusion, float versus double, determinism.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "support/synthetic_planning.hpp"
#include "support/test_presets.hpp"

namespace {

using mf::Status;

template <class Cfg>
mf::test::SyntheticPlanning planning(int per_family = 3) {
  return mf::test::make_synthetic_planning(per_family, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps, Cfg::kFeatures,
                                           Cfg::kVelWindow);
}

// A model (the synthetic planning one, or a given one), a recognizer and a predictor over it.
template <class Cfg>
struct Rig {
  mf::test::SyntheticPlanning sp;  // empty for a given model
  mf::test::LoadedModel<Cfg> lm;
  std::unique_ptr<mf::Recognizer<Cfg>> rec = std::make_unique<mf::Recognizer<Cfg>>();
  std::unique_ptr<mf::Predictor<Cfg>> pred = std::make_unique<mf::Predictor<Cfg>>();
  std::unique_ptr<mf::Prediction<Cfg>> out = std::make_unique<mf::Prediction<Cfg>>();
  explicit Rig(int per_family = 3) : sp(planning<Cfg>(per_family)), lm(sp.syn.model) { bind(); }
  explicit Rig(const mf::apps::TrainedModel& m) : lm(m) { bind(); }
  void bind() {
    REQUIRE(lm.status == Status::kOk);
    REQUIRE(rec->bind(*lm.model) == Status::kOk);
    REQUIRE(pred->bind(*lm.model) == Status::kOk);
  }
  const mf::Model<Cfg>& model() const { return *lm.model; }
  /// Resets the recognizer and pushes the first n samples of a stream.
  void observe(const mf::test::Track& tr, std::size_t n) {
    rec->reset();
    for (std::size_t i = 0; i < n && i < tr.t.size(); ++i) REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == Status::kOk);
  }
  Status predict(const mf::PredictRequest& rq) { return pred->predict(*rec, rq, out.get()); }
};

// Samples of a stream up to a fraction of it (at least one).
std::size_t upto(const mf::test::Track& tr, double ratio) {
  const auto n = static_cast<std::size_t>(std::ceil(ratio * static_cast<double>(tr.t.size())));
  return n < 1 ? 1 : n;
}

mf::PredictRequest whole(double duration) {
  mf::PredictRequest rq;
  rq.duration_s = duration;
  rq.span = mf::PredictSpan::kWhole;
  return rq;
}

// Position at time tq of a path of rows evenly spaced over [t0, t0 + span] (held outside).
Eigen::Vector3d at_time(const Eigen::MatrixXd& p, double t0, double span, double tq) {
  const double pos = span > 0 ? (tq - t0) / span * static_cast<double>(p.rows() - 1) : 0.0;
  if (!(pos > 0)) return p.row(0).transpose();
  if (pos >= static_cast<double>(p.rows() - 1)) return p.row(p.rows() - 1).transpose();
  const auto lo = static_cast<Eigen::Index>(std::floor(pos));
  const double f = pos - static_cast<double>(lo);
  return ((1 - f) * p.row(lo) + f * p.row(lo + 1)).transpose();
}

template <class Cfg>
Eigen::MatrixXd path_of(const mf::Prediction<Cfg>& P) {
  Eigen::MatrixXd p(Cfg::kSteps, 3);
  for (int t = 0; t < Cfg::kSteps; ++t)
    for (int c = 0; c < 3; ++c) p(t, c) = static_cast<double>(P.path[t][c]);
  return p;
}

// RMS between the prediction's path and a path on the model grid (from t = 0), at the
// prediction's own times from the onset on (before it the partner is predicted at its start).
template <class Cfg>
double rms_to(const mf::Prediction<Cfg>& P, const Eigen::MatrixXd& grid, double dt) {
  const Eigen::MatrixXd p = path_of(P);
  double s = 0;
  int n = 0;
  for (int t = 0; t < Cfg::kSteps; ++t) {
    const double tq = P.start_s + P.span_s * t / (Cfg::kSteps - 1.0);
    if (tq < P.onset_s) continue;
    s += (p.row(t).transpose() - at_time(grid, 0.0, dt * static_cast<double>(grid.rows() - 1), tq)).squaredNorm();
    ++n;
  }
  return std::sqrt(s / std::max(n, 1));
}

// Every field of two predictions, bit for bit.
template <class Cfg>
bool identical(const mf::Prediction<Cfg>& a, const mf::Prediction<Cfg>& b) {
  return a.status == b.status && std::memcmp(a.path, b.path, sizeof a.path) == 0 &&
         std::memcmp(a.velocity_end, b.velocity_end, sizeof a.velocity_end) == 0 &&
         std::memcmp(a.responsibility, b.responsibility, sizeof a.responsibility) == 0 &&
         std::memcmp(&a.start_s, &b.start_s, sizeof(double)) == 0 && std::memcmp(&a.span_s, &b.span_s, sizeof(double)) == 0 &&
         std::memcmp(&a.now_s, &b.now_s, sizeof(double)) == 0 && std::memcmp(&a.onset_s, &b.onset_s, sizeof(double)) == 0 &&
         std::memcmp(&a.motion_s, &b.motion_s, sizeof(double)) == 0 && std::memcmp(&a.end_s, &b.end_s, sizeof(double)) == 0 &&
         std::memcmp(&a.progress, &b.progress, sizeof(double)) == 0 && a.onset_observed == b.onset_observed &&
         a.conditioned == b.conditioned;
}

// The stored partner path of demo i at phase phi (linear between the T phases).
template <class Cfg>
Eigen::Vector3d stored_partner(const mf::Model<Cfg>& m, int i, double phi) {
  Eigen::MatrixXd p(Cfg::kSteps, 3);
  for (int t = 0; t < Cfg::kSteps; ++t)
    for (int c = 0; c < 3; ++c) p(t, c) = static_cast<double>(m.demo_robot_motion[(i * Cfg::kSteps + t) * 3 + c]);
  return at_time(p, 0.0, 1.0, phi);
}

}  // namespace

// Not on the Cortex-M7 test image (MF_TEST_SMALL_RAM): its models and the trainer's need more
// than the board's 4 MB of RAM; run alone there, an allocation fails (and in a shard after other
// cases the heap ran into the painted stack). The hosted builds run it, the cross builds too.
#ifndef MF_TEST_SMALL_RAM
TEST_CASE("predictor statuses: not bound, no planning, bad arguments, empty observation, status always written",
          "[predictor][bad-input]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  auto& P = *rig.out;
  auto expect = [&](mf::Predictor<Cfg>& pr, const mf::Recognizer<Cfg>& rec, const mf::PredictRequest& rq, Status want) {
    P.status = want == Status::kOk ? Status::kNotReady : Status::kOk;  // something else first
    CHECK(pr.predict(rec, rq, &P) == want);
    CHECK(P.status == want);
  };
  rig.observe(sp.streams[4], 20);
  const mf::PredictRequest ok{};
  expect(*rig.pred, *rig.rec, ok, Status::kOk);
  CHECK(rig.pred->predict(*rig.rec, ok, nullptr) == Status::kInvalidArgument);

  SECTION("not bound, a model without planning or an invalid one does not bind") {
    auto pred = std::make_unique<mf::Predictor<Cfg>>();
    expect(*pred, *rig.rec, ok, Status::kNotReady);
    mf::test::LoadedModel<Cfg> recognition_only(
        mf::test::make_synthetic_model(2, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps).model);
    REQUIRE(recognition_only.status == Status::kOk);
    REQUIRE_FALSE(recognition_only.model->has_planning);
    CHECK(pred->bind(*recognition_only.model) == Status::kModelNoPlanning);
    expect(*pred, *rig.rec, ok, Status::kNotReady);
    const mf::Model<Cfg> invalid{};
    CHECK(pred->bind(invalid) == Status::kInvalidArgument);
    expect(*pred, *rig.rec, ok, Status::kNotReady);
  }
  SECTION("a recognizer of another model, or of none") {
    mf::test::LoadedModel<Cfg> same_bytes(sp.syn.model);  // equal contents, another model object
    auto other = std::make_unique<mf::Recognizer<Cfg>>();
    expect(*rig.pred, *other, ok, Status::kInvalidArgument);
    REQUIRE(other->bind(*same_bytes.model) == Status::kOk);
    for (std::size_t i = 0; i < 20; ++i) other->push_vec(sp.streams[4].t[i], sp.streams[4].p[i]);
    expect(*rig.pred, *other, ok, Status::kInvalidArgument);
  }
  SECTION("no sample yet") {
    rig.rec->reset();
    expect(*rig.pred, *rig.rec, ok, Status::kEmptyObservation);
    expect(*rig.pred, *rig.rec, whole(3.0), Status::kEmptyObservation);
  }
  SECTION("a demo to exclude that does not exist; non-finite numbers") {
    const int nd = rig.model().num_demos;
    mf::PredictRequest rq;
    rq.exclude_demo = nd;
    expect(*rig.pred, *rig.rec, rq, Status::kInvalidArgument);
    rq.exclude_demo = nd - 1;
    expect(*rig.pred, *rig.rec, rq, Status::kOk);
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()}) {
      INFO("value " << bad);
      for (int field = 0; field < 4; ++field) {
        mf::PredictRequest b;
        (field == 0 ? b.duration_s : field == 1 ? b.ridge : field == 2 ? b.temp : b.shape) = bad;
        INFO("field " << field);
        expect(*rig.pred, *rig.rec, b, Status::kInvalidArgument);
      }
    }
    // Zero and negative numbers mean "the model's" (or "estimate"), not an error.
    mf::PredictRequest z;
    z.duration_s = -1;
    z.ridge = -1;
    z.temp = 0;
    z.shape = -2;
    expect(*rig.pred, *rig.rec, z, Status::kOk);
  }
  SECTION("excluding the only demo of a cluster, and the only demo of the model") {
    auto one = mf::test::make_synthetic_planning(1, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps, Cfg::kFeatures);
    Rig<Cfg> r1(one.syn.model);
    r1.observe(one.streams[0], 15);
    mf::PredictRequest rq;
    rq.exclude_demo = 0;  // cluster 0's only member
    REQUIRE(r1.predict(rq) == Status::kOk);
    CHECK(r1.out->responsibility[0] == 0.0);
    CHECK(r1.out->responsibility[1] + r1.out->responsibility[2] == Approx(1.0));
    // A model of one demo (the first cluster and its member only).
    mf::apps::TrainedModel& m = one.syn.model;
    m.clusters.resize(1);
    m.cluster_labels.resize(1);
    for (auto* v : {&m.demo_human_motion, &m.demo_robot_motion, &m.demo_robot_path}) v->resize(1);
    for (auto* v : {&m.demo_onset, &m.demo_motion_duration}) v->resize(1);
    m.demos.resize(1);
    m.demo_cluster.resize(1);
    m.demo_final_pos.resize(1);
    m.demo_final_vel.resize(1);
    Rig<Cfg> lone(m);
    lone.observe(one.streams[0], 15);
    CHECK(lone.predict(rq) == Status::kInvalidArgument);
    CHECK(lone.out->status == Status::kInvalidArgument);
    rq.exclude_demo = -1;
    CHECK(lone.predict(rq) == Status::kOk);
  }
}
#endif  // MF_TEST_SMALL_RAM

TEST_CASE("predictor span: whole motion over [0, D], the remaining motion from now, at least max(2 dt, M / 10)",
          "[predictor]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  const double dt = rig.model().dt;
  auto& P = *rig.out;
  int over = 0;
  for (std::size_t i = 0; i < sp.streams.size(); i += 2) {
    mf::test::Track tr = sp.streams[i];
    const double D = tr.t.back();
    // The stream, then the hand resting at its end for a while (the motion is over).
    for (int r = 1; r <= 30; ++r) {
      tr.t.push_back(D + r * dt);
      tr.p.push_back(tr.p.back());
    }
    for (double ratio : {0.15, 0.3, 0.5, 0.7, 0.9, 1.0}) {
      rig.observe(tr, upto(tr, ratio));
      INFO("demo " << i << " ratio " << ratio);
      const double now = static_cast<double>(rig.rec->grid_samples() - 1) * dt;
      REQUIRE(rig.predict(whole(D)) == Status::kOk);
      CHECK(P.start_s == 0.0);
      CHECK(P.span_s == D);
      CHECK(P.end_s == D);
      CHECK(P.now_s == now);
      if (P.onset_observed) {
        CHECK(P.onset_s == Approx(static_cast<double>(rig.rec->motion().onset_index()) * dt).margin(1e-12));
        CHECK(P.conditioned == std::min<int>(static_cast<int>(rig.rec->motion().steps_since_onset()) + 1, Cfg::kSteps));
      }
      // The remaining motion, duration estimated.
      mf::PredictRequest rq;
      REQUIRE(rig.predict(rq) == Status::kOk);
      CHECK(P.start_s == now);
      CHECK(P.motion_s > 0);
      CHECK(P.end_s == Approx(P.onset_s + P.motion_s).epsilon(1e-12));
      const double min_span = std::max(2 * dt, 0.1 * P.motion_s);
      CHECK(P.span_s >= min_span * (1 - 1e-12));
      CHECK(P.span_s == Approx(std::max(P.end_s - now, min_span)).epsilon(1e-12));
      CHECK(P.progress >= 0.0);
      CHECK(P.progress <= 1.0);
      if (P.end_s - now < min_span) ++over;
      // The whole motion, duration estimated: [0, the predicted end].
      const double end = P.end_s;
      rq.span = mf::PredictSpan::kWhole;
      REQUIRE(rig.predict(rq) == Status::kOk);
      CHECK(P.start_s == 0.0);
      CHECK(P.end_s == end);
      CHECK(P.span_s == end);
      rq.span = mf::PredictSpan::kRemaining;
      // The remaining motion, duration given.
      rq.duration_s = D + 1.0;
      REQUIRE(rig.predict(rq) == Status::kOk);
      CHECK(P.start_s == now);
      CHECK(P.end_s == D + 1.0);
      CHECK(P.span_s == Approx(std::max(D + 1.0 - now, std::max(2 * dt, 0.1 * P.motion_s))).epsilon(1e-12));
      // The given duration bounds every cluster's motion: it ends by then.
      for (int k = 0; k < rig.model().num_clusters; ++k)
        CHECK(P.cluster_motion_s[k] <= std::max(D + 1.0 - P.onset_s, dt) * (1 + 1e-12));
    }
  }
  CHECK(over > 0);  // some observations were past the predicted end: the short final move was tested
}

TEST_CASE("predictor output: responsibilities a distribution over the clusters, finite paths, the end velocity",
          "[predictor]") {
  using Cfg = mf::test::TestDouble;
  using T = double;
  constexpr int S = Cfg::kSteps;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  const int nk = rig.model().num_clusters;
  REQUIRE(nk < Cfg::kClusters);
  auto& P = *rig.out;
  int calls = 0;
  for (std::size_t i = 0; i < sp.streams.size(); ++i)
    for (double ratio : {0.05, 0.4, 1.0}) {
      rig.observe(sp.streams[i], upto(sp.streams[i], ratio));
      for (int v = 0; v < 6; ++v) {
        mf::PredictRequest rq;
        rq.span = v % 2 ? mf::PredictSpan::kWhole : mf::PredictSpan::kRemaining;
        rq.duration_s = v / 2 == 1 ? sp.streams[i].t.back() : 0.0;
        rq.exclude_demo = v / 2 == 2 ? static_cast<int>(i) : -1;
        rq.shape = v / 2 == 2 ? 1.0 : -1;
        INFO("demo " << i << " ratio " << ratio << " variant " << v);
        REQUIRE(rig.predict(rq) == Status::kOk);
        ++calls;
        T sum = 0;
        bool nonneg = true, zero_beyond = true, finite = true;
        for (int k = 0; k < Cfg::kClusters; ++k) {
          if (k < nk) {
            sum += P.responsibility[k];
            nonneg = nonneg && P.responsibility[k] >= 0;
          } else {
            zero_beyond = zero_beyond && P.responsibility[k] == 0;
          }
        }
        CHECK(sum == Approx(1.0).epsilon(1e-12));
        CHECK(nonneg);
        CHECK(zero_beyond);
        for (int t = 0; t < S; ++t)
          for (int c = 0; c < 3; ++c) finite = finite && std::isfinite(P.path[t][c]);
        CHECK(finite);
        for (int c = 0; c < 3; ++c) CHECK(P.velocity_end[c] == Approx((P.path[S - 1][c] - P.path[S - 2][c]) * (S - 1)).margin(1e-12));
        CHECK(std::isfinite(P.motion_s));
        CHECK(std::isfinite(P.end_s));
      }
    }
  CHECK(calls == 9 * 3 * 6);
}

TEST_CASE("predictor before the onset: the onset is predicted later than now from the members' onsets",
          "[predictor]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  const auto& m = rig.model();
  auto& P = *rig.out;
  REQUIRE(sp.onset[0] >= mf::test::kRestPrefix);
  for (std::size_t n = 1; n <= static_cast<std::size_t>(mf::test::kRestPrefix); ++n) {
    rig.observe(sp.streams[0], n);  // the hand still at rest
    REQUIRE_FALSE(rig.rec->motion().started());
    for (auto span : {mf::PredictSpan::kRemaining, mf::PredictSpan::kWhole}) {
      mf::PredictRequest rq;
      rq.span = span;
      REQUIRE(rig.predict(rq) == Status::kOk);
      INFO("samples " << n);
      CHECK_FALSE(P.onset_observed);
      CHECK(P.onset_s > P.now_s);
      CHECK(P.progress == 0.0);
      CHECK(P.conditioned == 0);
      // The responsibility-weighted mean onset of each cluster's members later than now.
      double ws = 0, os = 0;
      for (int i = 0; i < m.num_demos; ++i) {
        const int k = static_cast<int>(m.demo_cluster[i]);
        int members = 0;
        for (int j = 0; j < m.num_demos; ++j) members += static_cast<int>(m.demo_cluster[j]) == k;
        const double o = m.demo_timing[3 * i];
        if (o > P.now_s) {
          ws += P.responsibility[k] / members;
          os += P.responsibility[k] / members * o;
        }
      }
      CHECK(P.onset_s == Approx(ws > 0 ? os / ws : P.now_s + m.dt).epsilon(1e-12));
      // Until the onset the partner is predicted where it starts.
      if (span == mf::PredictSpan::kRemaining) {
        for (int c = 0; c < 3; ++c) CHECK(P.path[0][c] == Approx(P.path[1][c]).margin(1e-12));
      }
    }
  }
}

TEST_CASE("predictor: with a huge ridge the path is the responsibility-weighted mix of the clusters' mean partner paths",
          "[predictor]") {
  using Cfg = mf::test::TestDouble;
  constexpr int S = Cfg::kSteps;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  const auto& m = rig.model();
  const int nk = m.num_clusters;
  auto& P = *rig.out;
  for (std::size_t i : {std::size_t{1}, std::size_t{4}, std::size_t{8}})
    for (double ratio : {0.3, 0.7, 1.0})
      for (int exclude : {-1, static_cast<int>(i)}) {
        const auto& tr = sp.streams[i];
        rig.observe(tr, upto(tr, ratio));
        const double D = tr.t.back() + 0.5;
        for (auto span : {mf::PredictSpan::kWhole, mf::PredictSpan::kRemaining}) {
          mf::PredictRequest rq = whole(D);
          rq.span = span;
          rq.ridge = 1e12;
          rq.shape = 0;  // responsibilities from the motion flow only
          rq.exclude_demo = exclude;
          REQUIRE(rig.predict(rq) == Status::kOk);
          INFO("demo " << i << " ratio " << ratio << " exclude " << exclude);
          // Responsibilities: softmax(-d^2 / temp) over the clusters that keep a member.
          std::vector<double> pi(static_cast<std::size_t>(nk));
          std::vector<int> n(static_cast<std::size_t>(nk), 0);
          for (int d = 0; d < m.num_demos; ++d)
            if (d != exclude) ++n[m.demo_cluster[d]];
          double z = 0, lmax = -1e300;
          for (int k = 0; k < nk; ++k) lmax = std::max(lmax, -rig.rec->distances()[k] * rig.rec->distances()[k] / m.predict_temp);
          for (int k = 0; k < nk; ++k) {
            const double d = rig.rec->distances()[k];
            pi[static_cast<std::size_t>(k)] = n[static_cast<std::size_t>(k)] ? std::exp(-d * d / m.predict_temp - lmax) : 0.0;
            z += pi[static_cast<std::size_t>(k)];
          }
          for (int k = 0; k < nk; ++k) CHECK(P.responsibility[k] == Approx(pi[static_cast<std::size_t>(k)] / z).margin(1e-12));
          // Each cluster at the phase of the output time in its own motion duration, its
          // members' mean.
          const double onset = P.onset_s;
          double worst = 0;
          for (int t = 0; t < S; ++t) {
            const double time = P.start_s + P.span_s * t / (S - 1.0);
            Eigen::Vector3d want = Eigen::Vector3d::Zero();
            for (int d = 0; d < m.num_demos; ++d) {
              const auto k = static_cast<std::size_t>(m.demo_cluster[d]);
              const double phi = std::min(1.0, time <= onset ? 0.0 : (time - onset) / P.cluster_motion_s[k]);
              if (d != exclude) want += pi[k] / z / n[k] * stored_partner(m, d, phi);
            }
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(P.path[t][c] - want[c]));
          }
          CHECK(worst < 1e-6);
        }
      }
}

TEST_CASE("predictor: conditioning on the observed human finds the partner path better than the cluster mean",
          "[predictor]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig(4);
  const auto& sp = rig.sp;
  const double dt = rig.model().dt;
  auto& P = *rig.out;
  auto rms = [&](std::size_t i, double ratio, double ridge, int exclude) {
    const auto& tr = sp.streams[i];
    rig.observe(tr, upto(tr, ratio));
    mf::PredictRequest rq = whole(tr.t.back());
    rq.ridge = ridge;
    rq.temp = 1e-3;  // the demo's own cluster
    rq.shape = 0;
    rq.exclude_demo = exclude;
    REQUIRE(rig.predict(rq) == Status::kOk);
    return rms_to(P, sp.partner[i], dt);
  };
  double own_tiny = 0, own_huge = 0, half_tiny = 0, half_huge = 0, loo_cond = 0, loo_huge = 0;
  for (std::size_t i = 0; i < sp.streams.size(); ++i) {
    INFO("demo " << i);
    // A training demo's own whole observation: the prediction is its own partner path.
    const double a = rms(i, 1.0, 1e-6, -1), b = rms(i, 1.0, 1e9, -1);
    CHECK(a < 0.2 * b);
    CHECK(a < 2e-3);
    own_tiny += a;
    own_huge += b;
    // Half of it observed: the rest is predicted from the start.
    half_tiny += rms(i, 0.5, 1e-6, -1);
    half_huge += rms(i, 0.5, 1e9, -1);
    // Left out (the trainer's protocol), with a moderate ridge.
    loo_cond += rms(i, 0.5, 0.1, static_cast<int>(i));
    loo_huge += rms(i, 0.5, 1e9, static_cast<int>(i));
  }
  INFO("mean RMS: own " << own_tiny << " vs " << own_huge << ", half " << half_tiny << " vs " << half_huge
                        << ", left out " << loo_cond << " vs " << loo_huge << " (sums over demos)");
  CHECK(own_huge > 0.02 * static_cast<double>(sp.streams.size()));  // the demos' partners do differ
  CHECK(half_tiny < 0.5 * half_huge);
  CHECK(loo_cond < loo_huge);
}

TEST_CASE("predictor: a demo left out is never used (its stored paths and timing changed: the same prediction)",
          "[predictor][exclude]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> a;
  const auto& sp = a.sp;
  const int nd = a.model().num_demos;
  for (int i : {0, 4, nd - 1}) {
    // A copy of the model in which demo i's partner and human paths and its timing differ.
    mf::apps::TrainedModel changed = sp.syn.model;
    const auto ui = static_cast<std::size_t>(i);
    changed.demo_robot_motion[ui].array() += 0.25;
    changed.demo_human_motion[ui].col(1).array() -= 0.05;
    changed.demo_onset[ui] += 2.0;
    changed.demo_motion_duration[ui] *= 1.7;
    Rig<Cfg> b(changed);
    for (std::size_t s : {std::size_t{2}, ui, std::size_t{7}})
      for (std::size_t n : {std::size_t{3}, upto(sp.streams[s], 0.4), sp.streams[s].t.size()}) {
        a.observe(sp.streams[s], n);
        b.observe(sp.streams[s], n);
        for (int v = 0; v < 3; ++v) {
          mf::PredictRequest rq = v == 0 ? whole(sp.streams[s].t.back()) : mf::PredictRequest{};
          rq.shape = v == 2 ? 1.0 : -1;  // with the shape likelihood
          rq.temp = 1.0;                  // every cluster takes part
          INFO("excluded " << i << " stream " << s << " samples " << n << " variant " << v);
          rq.exclude_demo = i;
          REQUIRE(a.predict(rq) == Status::kOk);
          REQUIRE(b.predict(rq) == Status::kOk);
          CHECK(identical(*a.out, *b.out));
          // The control: used, the changed demo changes the prediction.
          rq.exclude_demo = -1;
          REQUIRE(a.predict(rq) == Status::kOk);
          REQUIRE(b.predict(rq) == Status::kOk);
          CHECK_FALSE(identical(*a.out, *b.out));
        }
      }
  }
}

TEST_CASE("predictor: the same input gives bit-identical output, an earlier call leaves nothing behind",
          "[predictor][determinism]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  auto rec2 = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec2->bind(rig.model()) == Status::kOk);
  for (std::size_t i = 0; i < sp.streams[7].t.size(); ++i) rec2->push_vec(sp.streams[7].t[i], sp.streams[7].p[i]);
  auto first = std::make_unique<mf::Prediction<Cfg>>();
  auto again = std::make_unique<mf::Prediction<Cfg>>();
  auto fresh = std::make_unique<mf::Predictor<Cfg>>();
  REQUIRE(fresh->bind(rig.model()) == Status::kOk);
  for (double ratio : {0.1, 0.5, 1.0}) {
    rig.observe(sp.streams[1], upto(sp.streams[1], ratio));
    for (int v = 0; v < 3; ++v) {
      mf::PredictRequest rq = v == 0 ? whole(4.0) : mf::PredictRequest{};
      rq.shape = v == 2 ? 0.5 : -1;
      INFO("ratio " << ratio << " variant " << v);
      REQUIRE(rig.pred->predict(*rig.rec, rq, first.get()) == Status::kOk);
      REQUIRE(rig.pred->predict(*rig.rec, rq, again.get()) == Status::kOk);
      CHECK(identical(*first, *again));
      // Another observation and request in between, then the first again; and a fresh predictor.
      mf::PredictRequest other;
      other.exclude_demo = 7;
      other.ridge = 1e-3;
      REQUIRE(rig.pred->predict(*rec2, other, again.get()) == Status::kOk);
      REQUIRE(rig.pred->predict(*rig.rec, rq, again.get()) == Status::kOk);
      CHECK(identical(*first, *again));
      REQUIRE(fresh->predict(*rig.rec, rq, again.get()) == Status::kOk);
      CHECK(identical(*first, *again));
    }
  }
}

TEST_CASE("predictor: float and double models agree", "[predictor][float]") {
  Rig<mf::test::TestDouble> d;
  const auto& sp = d.sp;
  Rig<mf::test::TestFloat> f(sp.syn.model);
  for (std::size_t i = 0; i < sp.streams.size(); i += 2)
    for (double ratio : {0.1, 0.5, 1.0}) {
      d.observe(sp.streams[i], upto(sp.streams[i], ratio));
      f.observe(sp.streams[i], upto(sp.streams[i], ratio));
      for (int v = 0; v < 2; ++v) {
        mf::PredictRequest rq = v == 0 ? whole(sp.streams[i].t.back()) : mf::PredictRequest{};
        INFO("demo " << i << " ratio " << ratio << " variant " << v);
        REQUIRE(d.predict(rq) == Status::kOk);
        REQUIRE(f.predict(rq) == Status::kOk);
        const auto& P = *d.out;
        const auto& Q = *f.out;
        CHECK(P.onset_observed == Q.onset_observed);
        CHECK(P.onset_s == Approx(Q.onset_s).margin(1e-5));
        CHECK(P.now_s == Approx(Q.now_s).margin(1e-9));
        CHECK(P.motion_s == Approx(Q.motion_s).epsilon(1e-3));
        CHECK(P.span_s == Approx(Q.span_s).epsilon(1e-3));
        double worst = 0, resp = 0;
        for (int t = 0; t < mf::test::TestDouble::kSteps; ++t)
          for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(P.path[t][c] - static_cast<double>(Q.path[t][c])));
        for (int k = 0; k < mf::test::TestDouble::kClusters; ++k)
          resp = std::max(resp, std::fabs(P.responsibility[k] - static_cast<double>(Q.responsibility[k])));
        CHECK(worst < 1e-3);
        CHECK(resp < 1e-3);
      }
    }
}

TEST_CASE("predictor: the recognizer's onset is the trainer's rule and its track holds the stream's grid positions",
          "[predictor][onset]") {
  using Cfg = mf::test::TestDouble;
  Rig<Cfg> rig;
  const auto& sp = rig.sp;
  for (std::size_t i = 0; i < sp.streams.size(); ++i) {
    const auto& tr = sp.streams[i];
    rig.observe(tr, tr.t.size());
    const auto& mo = rig.rec->motion();
    INFO("demo " << i);
    REQUIRE(mo.started());
    CHECK(mo.onset_index() == static_cast<std::uint64_t>(sp.onset[i]));
    CHECK(mo.onsets() == 1);
    CHECK(mo.steps_since_onset() == tr.t.size() - 1 - static_cast<std::size_t>(sp.onset[i]));
    CHECK(rig.model().demo_timing[3 * i] == Approx(sp.onset[i] * rig.model().dt));
    double x[3];
    mo.at(0.0, x);
    for (int c = 0; c < 3; ++c) CHECK(x[c] == Approx(tr.p[static_cast<std::size_t>(sp.onset[i])][c]).margin(1e-12));
    mo.at(static_cast<double>(mo.steps_since_onset()), x);
    for (int c = 0; c < 3; ++c) CHECK(x[c] == Approx(tr.p.back()[c]).margin(1e-12));
  }
}

namespace {
// Predictions with small ridges over demos, observed fractions, shape weights and both protocols:
// how many were kOk with a finite path, of how many, and the first that was not.
struct Tally {
  int good = 0, calls = 0;
  std::string first_bad;
};
template <class Cfg>
Tally small_ridge_predictions(std::initializer_list<double> ridges, std::initializer_list<double> shapes) {
  Rig<Cfg> rig(4);
  const auto& sp = rig.sp;
  Tally r;
  for (std::size_t i = 0; i < sp.streams.size(); i += 3)
    for (double ratio : {0.2, 0.6, 1.0})
      for (double ridge : ridges)
        for (double shape : shapes)
          for (int v = 0; v < 2; ++v) {
            rig.observe(sp.streams[i], upto(sp.streams[i], ratio));
            mf::PredictRequest rq = v == 0 ? whole(sp.streams[i].t.back()) : mf::PredictRequest{};
            rq.ridge = ridge;
            rq.shape = shape;
            ++r.calls;
            const Status st = rig.predict(rq);
            bool ok = st == Status::kOk;
            for (int t = 0; t < Cfg::kSteps; ++t)
              for (int c = 0; c < 3; ++c) ok = ok && std::isfinite(rig.out->path[t][c]);
            r.good += ok;
            if (!ok && r.first_bad.empty()) {
              std::ostringstream o;
              o << "demo " << i << " ratio " << ratio << " ridge " << ridge << " shape " << shape << " variant " << v
                << ": status " << mf::status_message(st);
              r.first_bad = o.str();
            }
          }
  return r;
}
}  // namespace

TEST_CASE("predictor: a tiny ridge still gives a finite prediction (double)", "[predictor][ridge]") {
  const auto r = small_ridge_predictions<mf::test::TestDouble>({1e-9, 1e-20, 1e-30}, {0.0, 1.0});
  INFO(r.first_bad);
  CHECK(r.good == r.calls);
}

// Known bug (see the report): in float a small ridge makes the packed Cholesky of
// (Z Z^T / n + s2 I) fail (s2 is below the float rounding of the rank-deficient Z Z^T / n), so
// condition() returns -inf and, with shape weight 0, predict() forms 0 * -inf = NaN in the
// logits: kNonFiniteInput instead of a prediction.
TEST_CASE("predictor: a small ridge still gives a finite prediction (float)", "[predictor][ridge]") {
  const auto r = small_ridge_predictions<mf::test::TestFloat>({1e-6, 1e-9, 1e-30}, {0.0});
  INFO(r.good << " of " << r.calls << " finite, the first not: " << r.first_bad);
  CHECK(r.good == r.calls);
}

TEST_CASE("predictor: the trainer's ridges and somewhat smaller give a finite prediction (float)", "[predictor][ridge]") {
  const auto r = small_ridge_predictions<mf::test::TestFloat>({1e-1, 1e-2, 1e-3, 1e-4}, {0.0, 1.0});
  INFO(r.first_bad);
  CHECK(r.good == r.calls);
}

// Known bug (see the report): the observation noise s2 = ridge * (the cluster's mean human
// variance) is 1e-12 for a cluster of one demo (no spread), so its log marginal likelihood is
// about -|y - mu|^2 / 2e-12 and any shape weight > 0 gives it responsibility 0, however well the
// motion flow and the observation match it.
TEST_CASE("predictor: the shape likelihood does not rule out a matching cluster of one demo",
          "[predictor][shape]") {
  using Cfg = mf::test::TestDouble;
  auto sp = planning<Cfg>(3);
  // Demos 1 and 2 (family 0) removed: cluster 0 keeps demo 0 only.
  mf::apps::TrainedModel& m = sp.syn.model;
  auto drop = [](auto& v) { v.erase(v.begin() + 1, v.begin() + 3); };
  drop(m.demos);
  drop(m.demo_cluster);
  drop(m.demo_robot_path);
  drop(m.demo_final_pos);
  drop(m.demo_final_vel);
  drop(m.demo_human_motion);
  drop(m.demo_robot_motion);
  drop(m.demo_onset);
  drop(m.demo_motion_duration);
  Rig<Cfg> rig(m);
  REQUIRE(rig.model().num_demos == 7);
  for (double ratio : {0.5, 1.0}) {
    rig.observe(sp.streams[0], upto(sp.streams[0], ratio));
    mf::PredictRequest rq = whole(sp.streams[0].t.back());
    rq.temp = 1.0;
    rq.shape = 0;
    REQUIRE(rig.predict(rq) == Status::kOk);
    const double flow_only = rig.out->responsibility[0];
    rq.shape = 1.0;
    REQUIRE(rig.predict(rq) == Status::kOk);
    INFO("ratio " << ratio << ": responsibility of the one-demo cluster " << flow_only << " by the flow, "
                  << rig.out->responsibility[0] << " with the shape likelihood");
    CHECK(flow_only > 0.34);  // its own family: the most likely by the motion flow
    CHECK(rig.out->responsibility[0] > 0.34);
  }
}
