// Recognition core against an independent dense reference (dynamic Eigen, LU solves), streaming
// versus batch at every prefix, the paper's properties, and every bad-sample case.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "motionflow/gp.hpp"
#include "motionflow/model.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/similarity.hpp"
#include "support/synthetic_model.hpp"
#include "support/test_presets.hpp"

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

// ---- dense reference, written plainly ---------------------------------------------------------
struct DenseGp {
  MatrixXd X, Y;
  double len, sf2, sw2;
  double k(const Vector3d& a, const Vector3d& b) const {
    return sf2 * std::exp(-(a - b).squaredNorm() / (2 * len * len));
  }
  void predict(const Vector3d& x, Vector3d& mean, double& var) const {
    const Eigen::Index n = X.rows();
    MatrixXd K(n, n);
    VectorXd kx(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      kx(i) = k(x, X.row(i).transpose());
      for (Eigen::Index j = 0; j < n; ++j) K(i, j) = k(X.row(i).transpose(), X.row(j).transpose());
      K(i, i) += sw2;
    }
    const Eigen::PartialPivLU<MatrixXd> lu(K);
    mean = (kx.transpose() * lu.solve(Y)).transpose();
    var = sf2 - kx.dot(lu.solve(kx));
    if (var < 0) var = 0;
  }
};

double ref_dcos(const Vector3d& a, const Vector3d& b, double eps) {
  double den = a.norm() * b.norm();
  if (den < eps * eps) den = eps * eps;
  double d = 1.0 - a.dot(b) / den;
  return std::min(2.0, std::max(0.0, d));
}

// Reference velocity: the FIR table applied directly (causal).
MatrixXd ref_velocities(const MatrixXd& x, const MatrixXd& fir) {
  const int w = static_cast<int>(fir.rows());
  MatrixXd v = MatrixXd::Zero(x.rows(), 3);
  for (int t = 0; t < x.rows(); ++t) {
    const int n = std::min(t + 1, w);
    for (int j = 0; j < n; ++j) v.row(t) += fir(n - 1, j) * x.row(t - j);
  }
  return v;
}

template <class Cfg>
struct Loaded {
  mf::test::SyntheticModel syn;
  std::unique_ptr<mf::test::AlignedBytes> bytes;
  mf::Model<Cfg> model;
  std::vector<DenseGp> cref, dref;
  explicit Loaded(int per_family = 3) {
    syn = mf::test::make_synthetic_model(per_family, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps);
    const auto caps = mf::apps::Capacities::of<Cfg>("test");
    bytes = std::make_unique<mf::test::AlignedBytes>(
        mf::apps::serialize_model(syn.model, caps, static_cast<int>(sizeof(typename Cfg::Scalar))));
    REQUIRE(mf::load_model<Cfg>(bytes->data(), bytes->size, &model) == mf::Status::kOk);
    for (std::size_t k = 0; k < syn.cluster_X.size(); ++k)
      cref.push_back({syn.cluster_X[k], syn.cluster_Y[k], syn.model.gp_lengthscale, 1.0, syn.model.gp_noise_var});
    for (std::size_t i = 0; i < syn.demo_X.size(); ++i)
      dref.push_back({syn.demo_X[i], syn.demo_Y[i], syn.model.demo_gp_lengthscale, 1.0, syn.model.demo_gp_noise_var});
  }
};

// Dense d over the window ending at sample `end` (inclusive) of a grid trajectory.
double ref_similarity(const DenseGp& g, const MatrixXd& x, const MatrixXd& v, int end, int window, double eps) {
  const int begin = std::max(0, end - window + 1);
  double s = 0;
  for (int t = begin; t <= end; ++t) {
    Vector3d mean;
    double var;
    g.predict(x.row(t).transpose(), mean, var);
    s += ref_dcos(v.row(t).transpose(), mean, eps) + var;
  }
  return s / (end - begin + 1);
}

VectorXd ref_descriptor(const VectorXd& d) {
  VectorXd l = -d.array().square();
  const double m = l.maxCoeff();
  VectorXd p = (l.array() - m).exp();
  return p / p.sum();
}

struct SmallWindowCap : mf::test::TestCapacity {
  static constexpr int kWindow = 16;
};

}  // namespace

TEMPLATE_TEST_CASE("GP predictive mean and variance match a dense reference", "[gp]", double, float) {
  using Cfg = mf::test::TestConfig<TestType>;
  Loaded<Cfg> L;
  const double tol = std::is_same<TestType, double>::value ? 1e-12 : 2e-4;  // float: stated tolerance
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.5);
  TestType scratch[mf::gp_scratch_size(Cfg::kClusterPoints)];
  for (int k = 0; k < L.model.num_clusters; ++k) {
    for (int q = 0; q < 40; ++q) {
      // Half the queries near training points (variance near 0), half anywhere.
      Vector3d x = q % 2 ? Vector3d(u(rng), u(rng), u(rng))
                         : Vector3d(L.cref[static_cast<std::size_t>(k)].X.row(q % L.cref[static_cast<std::size_t>(k)].X.rows()).transpose() +
                                    Vector3d::Constant(0.01));
      Vector3d mref;
      double vref;
      L.cref[static_cast<std::size_t>(k)].predict(x, mref, vref);
      TestType xq[3] = {static_cast<TestType>(x[0]), static_cast<TestType>(x[1]), static_cast<TestType>(x[2])};
      TestType mean[3], var;
      mf::gp_predict(L.model.cluster[k], xq, mean, &var, scratch);
      for (int c = 0; c < 3; ++c) CHECK(std::fabs(static_cast<double>(mean[c]) - mref[c]) <= tol * (1.0 + std::fabs(mref[c])));
      CHECK(std::fabs(static_cast<double>(var) - vref) <= tol);
      CHECK(var >= 0);
      CHECK(var <= 1);
    }
  }
}

// The GP block layout (gp.hpp): written and read back exactly, junk padding refused; the variance
// is the serial row-by-row forward substitution's (bit for bit where nothing is contracted into
// multiply-adds), the mean within the lane sum's stated bound.
TEMPLATE_TEST_CASE("GP block: layout round trip, padding checked, the variance of a serial forward substitution, the mean's bound",
                   "[gp]", double, float) {
  using T = TestType;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {1, 2, 4, 5, 7, 8, 9, 12, 13, 16, 17, 20, 28, 33}) {  // every position in an octet of columns
    for (int cap : {n, n + 5}) {
      CAPTURE(n);
      CAPTURE(cap);
      MatrixXd X(n, 3), A(n, 3);
      for (int i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          X(i, c) = u(rng);
          A(i, c) = u(rng);
        }
      const double inv2l2 = 1.0 / (2 * 0.4 * 0.4), sw2 = 0.01;
      MatrixXd K(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) K(i, j) = std::exp(-(X.row(i) - X.row(j)).squaredNorm() * inv2l2) + (i == j ? sw2 : 0.0);
      const MatrixXd L = K.llt().matrixL();
      std::vector<T> block(mf::gp_block_size(cap, 3), T(-7));  // junk first: every entry is written
      mf::gp_write_block<T, 3>(
          n, cap, [&](int i, int c) { return X(i, c); }, [&](int i, int c) { return A(i, c); },
          [&](int i, int j) { return L(i, j); }, block.data());
      const auto g = mf::gp_bind_block<T, 3>(block.data(), n, cap, static_cast<T>(inv2l2), T(1));
      int wrong = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) wrong += mf::gp_factor_entry(g, i, j) != static_cast<T>(L(i, j));
      CHECK(wrong == 0);
      CHECK(mf::gp_padding_ok(g));
      // Junk in any padding slot is refused (the model loader checks it): one slot at a time.
      const int ld = mf::gp_padded(cap);
      int refused = 0, slots = 0;
      for (int c = 0; c < 6; ++c)
        for (int i = n; i < ld; ++i) {
          std::vector<T> junk = block;
          junk[static_cast<std::size_t>(c * ld + i)] = T(0.5);
          refused += !mf::gp_padding_ok(mf::gp_bind_block<T, 3>(junk.data(), n, cap, T(1), T(1)));
          ++slots;
        }
      for (int i = n; i < ld; ++i) {
        std::vector<T> junk = block;
        junk[static_cast<std::size_t>(6 * ld + i)] = T(0.5);  // a padding diagonal
        refused += !mf::gp_padding_ok(mf::gp_bind_block<T, 3>(junk.data(), n, cap, T(1), T(1)));
        ++slots;
      }
      if (n % 4 != 0) {  // a padding row of the last quad's triangle
        std::vector<T> junk = block;
        junk[static_cast<std::size_t>(7 * ld + 6 * (n / 4) + 5)] = T(0.5);  // L(4p+3, 4p+2), row 4p+3 >= n
        refused += !mf::gp_padding_ok(mf::gp_bind_block<T, 3>(junk.data(), n, cap, T(1), T(1)));
        ++slots;
      }
      CHECK(refused == slots);
      std::vector<T> scratch(static_cast<std::size_t>(mf::gp_scratch_size(cap)));
      for (int q = 0; q < 10; ++q) {
        const T x[3] = {static_cast<T>(u(rng)), static_cast<T>(u(rng)), static_cast<T>(u(rng))};
        T mean[3], var;
        mf::gp_predict(g, x, mean, &var, scratch.data());
        // Serial reference in T: the same kernel values, rows in order.
        std::vector<T> k(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
          T d2 = T(0);
          for (int c = 0; c < 3; ++c) d2 += mf::sqr(x[c] - static_cast<T>(X(i, c)));
          k[static_cast<std::size_t>(i)] = T(1) * mf::portable_exp_kernel(-d2 * static_cast<T>(inv2l2));
        }
        T qs = T(0);
        for (int i = 0; i < n; ++i) {
          T s = k[static_cast<std::size_t>(i)];
          for (int j = 0; j < i; ++j) s -= static_cast<T>(L(i, j)) * z[static_cast<std::size_t>(j)];
          z[static_cast<std::size_t>(i)] = s / static_cast<T>(L(i, i));
          qs += z[static_cast<std::size_t>(i)] * z[static_cast<std::size_t>(i)];
        }
        const T vref = mf::clamp(T(1) - qs, T(0), T(1));
#if defined(MF_DETERMINISTIC) || (defined(__x86_64__) && !defined(__FMA__))
        CHECK(std::memcmp(&var, &vref, sizeof var) == 0);  // nothing contracted: the same operations
#else
        CHECK(std::fabs(static_cast<double>(var - vref)) <= 64.0 * n * static_cast<double>(std::numeric_limits<T>::epsilon()));
#endif
        for (int c = 0; c < 3; ++c) {
          double ref = 0, mag = 0;
          for (int i = 0; i < n; ++i) {
            ref += static_cast<double>(k[static_cast<std::size_t>(i)]) * static_cast<double>(static_cast<T>(A(i, c)));
            mag += std::fabs(static_cast<double>(k[static_cast<std::size_t>(i)]) * static_cast<double>(static_cast<T>(A(i, c))));
          }
          CHECK(std::fabs(static_cast<double>(mean[c]) - ref) <= (n + 1.0) * static_cast<double>(std::numeric_limits<T>::epsilon()) * mag);
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("streaming d_k and p equal the batch formula at every prefix, also past the window", "[recognizer]",
                   double, float) {
  // A small window so that the stream runs past it.
  using Cfg = mf::Config<TestType, SmallWindowCap>;
  Loaded<Cfg> L;
  const double tol = std::is_same<TestType, double>::value ? 1e-12 : 5e-4;
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec->bind(L.model) == mf::Status::kOk);

  const mf::test::Track tr = mf::test::family_track(1, 3.0, 10.0, 0.4, 0.005);
  const MatrixXd x = mf::apps::resample(tr.t, tr.p, 0.1);
  const MatrixXd v = ref_velocities(x, L.syn.model.vel_fir);
  REQUIRE(x.rows() == static_cast<Eigen::Index>(tr.t.size()));
  const double eps = L.syn.model.dcos_eps;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
    const int end = static_cast<int>(i);
    REQUIRE(rec->window_count() == std::min(end + 1, Cfg::kWindow));
    VectorXd d(L.model.num_clusters);
    for (int k = 0; k < L.model.num_clusters; ++k) {
      d(k) = ref_similarity(L.cref[static_cast<std::size_t>(k)], x, v, end, Cfg::kWindow, eps);
      CHECK(std::fabs(static_cast<double>(rec->distances()[k]) - d(k)) <= tol);
    }
    const VectorXd p = ref_descriptor(d);
    for (int k = 0; k < L.model.num_clusters; ++k) CHECK(std::fabs(static_cast<double>(rec->descriptor()[k]) - p(k)) <= tol);
    Eigen::Index best;
    p.maxCoeff(&best);
    CHECK(rec->most_likely() == static_cast<int>(best));
    for (int m = 0; m < L.model.num_demos; ++m) {
      const double dd = ref_similarity(L.dref[static_cast<std::size_t>(m)], x, v, end, Cfg::kWindow, eps);
      CHECK(std::fabs(static_cast<double>(rec->demo_distances()[m]) - dd) <= tol);
    }
  }
}

TEST_CASE("recognizer resamples a faster, irregular stream onto the model grid like the trainer", "[recognizer]") {
  using Cfg = mf::test::TestDouble;
  Loaded<Cfg> L;
  auto a = std::make_unique<mf::Recognizer<Cfg>>();
  auto b = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(a->bind(L.model) == mf::Status::kOk);
  REQUIRE(b->bind(L.model) == mf::Status::kOk);
  // Stream a at 33 Hz with jitter; stream b pushes the trainer's resampled grid (10 Hz).
  mf::test::Track fast = mf::test::family_track(2, 2.5, 33.0, 0.2, 0.0);
  for (std::size_t i = 1; i + 1 < fast.t.size(); ++i) fast.t[i] += 0.004 * std::sin(3.0 * static_cast<double>(i));
  const MatrixXd grid = mf::apps::resample(fast.t, fast.p, 0.1);
  for (std::size_t i = 0; i < fast.t.size(); ++i) REQUIRE(a->push_vec(fast.t[i], fast.p[i]) == mf::Status::kOk);
  for (Eigen::Index i = 0; i < grid.rows(); ++i)
    REQUIRE(b->push_vec(fast.t[0] + 0.1 * static_cast<double>(i), grid.row(i)) == mf::Status::kOk);
  REQUIRE(a->grid_samples() == static_cast<std::uint64_t>(grid.rows()));
  REQUIRE(b->grid_samples() == static_cast<std::uint64_t>(grid.rows()));
  for (int k = 0; k < L.model.num_clusters; ++k) CHECK(a->distances()[k] == Approx(b->distances()[k]).margin(1e-9));
}

TEST_CASE("motion-flow similarity: self near zero, reversal near 2, alignment-free under time warping", "[similarity]") {
  using Cfg = mf::test::TestDouble;
  Loaded<Cfg> L;
  const double eps = L.syn.model.dcos_eps;
  double scratch[mf::gp_scratch_size(Cfg::kClusterPoints)];
  const MatrixXd& fir = L.syn.model.vel_fir;

  // d(xi; xi): a training demo against its own GP.
  for (int i = 0; i < L.model.num_demos; ++i) {
    const MatrixXd& X = L.syn.demo_X[static_cast<std::size_t>(i)];
    const MatrixXd& Y = L.syn.demo_Y[static_cast<std::size_t>(i)];
    std::vector<double> xs(static_cast<std::size_t>(X.size())), vs(static_cast<std::size_t>(Y.size()));
    for (int t = 0; t < X.rows(); ++t)
      for (int c = 0; c < 3; ++c) {
        xs[static_cast<std::size_t>(3 * t + c)] = X(t, c);
        vs[static_cast<std::size_t>(3 * t + c)] = Y(t, c);
      }
    const double d = mf::flow_similarity(L.model.demo[i], xs.data(), vs.data(), static_cast<int>(X.rows()), eps, scratch);
    INFO("demo " << i);
    CHECK(d < 0.1);
  }

  auto grid_of = [&](const mf::test::Track& tr, MatrixXd& x, MatrixXd& v) {
    x = mf::apps::resample(tr.t, tr.p, 0.1);
    v = ref_velocities(x, fir);
  };
  auto similarity = [&](const MatrixXd& x, const MatrixXd& v, int k, bool temporal_only) {
    double s = 0;
    for (int t = 0; t < x.rows(); ++t) {
      double xv[3] = {x(t, 0), x(t, 1), x(t, 2)}, vv[3] = {v(t, 0), v(t, 1), v(t, 2)}, mean[3], var;
      mf::gp_predict(L.model.cluster[k], xv, mean, &var, scratch);
      s += mf::dcos<double, 3>(vv, mean, eps) + (temporal_only ? 0.0 : var);
    }
    return s / static_cast<double>(x.rows());
  };

  // Reversed trajectory of family 0: the temporal term is near 2.
  mf::test::Track fwd = mf::test::family_track(0, 2.0, 10.0, 0.0, 0.0);
  mf::test::Track rev = fwd;
  for (std::size_t i = 0; i < fwd.p.size(); ++i) rev.p[i] = fwd.p[fwd.p.size() - 1 - i];
  MatrixXd xf, vf, xr, vr;
  grid_of(fwd, xf, vf);
  grid_of(rev, xr, vr);
  // Skip the first W samples, where the causal velocity estimate is still building up.
  const int skip = static_cast<int>(fir.rows());
  const MatrixXd xr2 = xr.bottomRows(xr.rows() - skip), vr2 = vr.bottomRows(vr.rows() - skip);
  const MatrixXd xf2 = xf.bottomRows(xf.rows() - skip), vf2 = vf.bottomRows(vf.rows() - skip);
  CHECK(similarity(xf2, vf2, 0, true) < 0.15);
  CHECK(similarity(xr2, vr2, 0, true) > 1.7);

  // Same path, other speed profile and 1.75x the duration: nearly the same score, while a
  // point-wise (time-aligned) Euclidean distance between the two is large.
  mf::test::Track slow = mf::test::family_track(0, 3.5, 10.0, 0.8, 0.0);
  MatrixXd xs, vs;
  grid_of(slow, xs, vs);
  const double d_fwd = similarity(xf, vf, 0, false), d_slow = similarity(xs, vs, 0, false);
  const double d_other = std::min(similarity(xs, vs, 1, false), similarity(xs, vs, 2, false));
  double pointwise = 0;
  const Eigen::Index n = std::min(xf.rows(), xs.rows());
  for (Eigen::Index t = 0; t < n; ++t) pointwise += (xf.row(t) - xs.row(t)).norm();
  pointwise /= static_cast<double>(n);
  double extent = 0;
  for (Eigen::Index t = 0; t < xf.rows(); ++t) extent = std::max(extent, (xf.row(t) - xf.row(0)).norm());
  INFO("d_fwd " << d_fwd << " d_slow " << d_slow << " d_other " << d_other << " pointwise " << pointwise << " extent "
                << extent);
  CHECK(std::fabs(d_slow - d_fwd) < 0.1);
  CHECK(d_other - d_slow > 0.5);
  CHECK(pointwise > 0.2 * extent);
}

TEST_CASE("invalid samples are rejected with a code and leave the state exactly as it was", "[recognizer]") {
  using Cfg = mf::test::TestDouble;
  Loaded<Cfg> L;
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  auto snap = std::make_unique<mf::Recognizer<Cfg>>();
  static_assert(std::is_trivially_copyable<mf::Recognizer<Cfg>>::value, "snapshot by memcpy");
  double x[3] = {0.1, 0.0, 0.0};
  CHECK(rec->push(0.0, x) == mf::Status::kNotReady);
  REQUIRE(rec->bind(L.model) == mf::Status::kOk);
  const mf::test::Track tr = mf::test::family_track(0, 1.0, 10.0, 0.0, 0.0);
  for (std::size_t i = 0; i < tr.t.size(); ++i) REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
  const double tl = tr.t.back();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    double t;
    double p[3];
    mf::Status want;
  };
  const Case cases[] = {
      {nan, {0, 0, 0}, mf::Status::kNonFiniteTime},        {inf, {0, 0, 0}, mf::Status::kNonFiniteTime},
      {-inf, {0, 0, 0}, mf::Status::kNonFiniteTime},       {tl + 0.1, {nan, 0, 0}, mf::Status::kNonFinitePosition},
      {tl + 0.1, {0, inf, 0}, mf::Status::kNonFinitePosition}, {tl + 0.1, {0, 0, -inf}, mf::Status::kNonFinitePosition},
      {tl - 0.05, {0, 0, 0}, mf::Status::kTimeBackwards},  {tl, {0, 0, 0}, mf::Status::kDuplicateTime},
  };
  for (const Case& c : cases) {
    std::memcpy(static_cast<void*>(snap.get()), static_cast<const void*>(rec.get()), sizeof(*rec));
    CHECK(rec->push(c.t, c.p) == c.want);
    CHECK(std::memcmp(static_cast<const void*>(snap.get()), static_cast<const void*>(rec.get()), sizeof(*rec)) == 0);
  }
  // And the stream goes on as if nothing happened.
  double next[3] = {0.31, 0.0, 0.05};
  CHECK(rec->push(tl + 0.1, next) == mf::Status::kOk);
  CHECK(rec->grid_samples() == tr.t.size() + 1);
}

TEST_CASE("a long gap starts a new motion, reset forgets the motion", "[recognizer]") {
  using Cfg = mf::test::TestDouble;
  Loaded<Cfg> L;
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec->bind(L.model) == mf::Status::kOk);
  const mf::test::Track tr = mf::test::family_track(0, 1.0, 10.0, 0.0, 0.0);
  for (std::size_t i = 0; i < tr.t.size(); ++i) REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
  CHECK_FALSE(rec->restarted());
  const double gap = tr.t.back() + 0.1 * (Cfg::kWindow + 5);
  REQUIRE(rec->push_vec(gap, tr.p.back()) == mf::Status::kOk);
  CHECK(rec->restarted());
  CHECK(rec->window_count() == 1);
  rec->reset();
  CHECK(rec->empty());
  CHECK(rec->descriptor()[0] == Approx(1.0 / L.model.num_clusters));
}

TEST_CASE("rest gate: samples at rest leave the window as it is, streaming equals the gated batch formula",
          "[recognizer][rest-gate]") {
  using Cfg = mf::test::TestDouble;
  Loaded<Cfg> L;
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  mf::RecognizerOptions ro;
  ro.rest_gate = mf::RestGate::kOn;  // the synthetic model has no gate: use its dcos eps as the rest speed
  ro.window = 12;
  REQUIRE(rec->bind(L.model, ro) == mf::Status::kOk);
  const double gate = L.syn.model.dcos_eps;
  REQUIRE(rec->rest_gate() == Approx(gate));
  // Rest, motion, rest: the hand stays at the start for 1 s, moves, then rests at the end.
  mf::test::Track mv = mf::test::family_track(1, 2.0, 10.0, 0.3, 0.0, 1.0);
  mf::test::Track tr;
  for (int i = 0; i < 10; ++i) {
    tr.t.push_back(0.1 * i);
    tr.p.push_back(mv.p.front());
  }
  for (std::size_t i = 0; i < mv.t.size(); ++i) {
    tr.t.push_back(mv.t[i]);
    tr.p.push_back(mv.p[i]);
  }
  for (int i = 1; i <= 15; ++i) {
    tr.t.push_back(mv.t.back() + 0.1 * i);
    tr.p.push_back(mv.p.back());
  }
  const MatrixXd x = mf::apps::resample(tr.t, tr.p, 0.1);
  const MatrixXd v = ref_velocities(x, L.syn.model.vel_fir);
  std::vector<int> entered;
  double w[Cfg::kDemos];
  CHECK(rec->demo_weights(w) == mf::Status::kEmptyObservation);
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
    if (v.row(static_cast<Eigen::Index>(i)).norm() >= gate) entered.push_back(static_cast<int>(i));
    CHECK(rec->window_count() == std::min<int>(static_cast<int>(entered.size()), 12));
    REQUIRE(rec->demo_weights(w) == mf::Status::kOk);
    if (entered.empty()) {
      // Only rest so far: nothing known, uniform weights and descriptor.
      for (int m = 0; m < L.model.num_demos; ++m) CHECK(w[m] == Approx(1.0 / L.model.num_demos));
      CHECK(rec->descriptor()[0] == Approx(1.0 / L.model.num_clusters));
      continue;
    }
    // Batch over the last 12 samples that entered the window.
    for (int k = 0; k < L.model.num_clusters; ++k) {
      double s = 0;
      int n = 0;
      for (auto it = entered.rbegin(); it != entered.rend() && n < 12; ++it, ++n) {
        Vector3d mean;
        double var;
        L.cref[static_cast<std::size_t>(k)].predict(x.row(*it).transpose(), mean, var);
        s += ref_dcos(v.row(*it).transpose(), mean, L.syn.model.dcos_eps) + var;
      }
      CHECK(rec->distances()[k] == Approx(s / n).margin(1e-12));
    }
  }
  // The motion entered the window, the rests before and after did not.
  CHECK(entered.size() > 5);
  CHECK(entered.size() < tr.t.size() - 15);
  CHECK(entered.front() >= 9);
}

TEST_CASE("grid resampler: a far-off stamp saturates the pending count instead of an out-of-range cast",
          "[recognition][resampler]") {
  mf::GridResampler<double, 3> rs;
  rs.reset(0.1);
  const double x[3] = {0.0, 0.0, 0.0};
  rs.push(0.0, x, [](const double*) {});
  CHECK(rs.pending(0.25) == 2);
  CHECK(rs.pending(-1.0) == 0);
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  for (double t : {1e18, 1e19, 1e300, std::numeric_limits<double>::max()}) CHECK(rs.pending(t) == kMax);
  CHECK(rs.pending(1e17) == static_cast<std::uint64_t>(1e18));  // below 2^63: exact
}

TEST_CASE("dcos: an overflowing flow mean counts as uninformative (1), never NaN", "[recognition][bad-input]") {
  // A model whose GP weights are huge but finite (found by fuzz_model_load) made the predicted
  // mean overflow: inf / inf gave a NaN distance.
  const float v[3] = {1.0f, 0.0f, 0.0f};
  const float inf_mean[3] = {std::numeric_limits<float>::infinity(), 1.0f, 0.0f};
  const float big_mean[3] = {3e38f, 3e38f, 3e38f};
  CHECK(mf::dcos<float, 3>(v, inf_mean, 1e-3f) == 1.0f);
  CHECK(std::isfinite(mf::dcos<float, 3>(v, big_mean, 1e-3f)));
  const float same[3] = {2.0f, 0.0f, 0.0f};
  CHECK(mf::dcos<float, 3>(v, same, 1e-3f) == Approx(0.0f).margin(1e-6));
}
