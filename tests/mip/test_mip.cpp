// Mixture of interaction primitives (apps/mip, docs/mip.md). Data generated here: minimum-jerk
// reaching families with random durations, goals and noise.
#include "mip/mip.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/error.hpp"
#include "common/kmeans.hpp"
#include "common/random.hpp"

using mf::apps::Demo;
using namespace mf::mip;

namespace {

double minjerk(double z) { return z * z * z * (10.0 - 15.0 * z + 6.0 * z * z); }

struct Family {
  Eigen::Vector3d h0, h1, bump, r0, roff;
};

// Three well separated families: different human start/goal, lateral bump and robot goal offset.
std::vector<Family> families() {
  return {
      {{0.0, 0.0, 0.0}, {0.5, 0.3, 0.2}, {0.0, 0.0, 0.15}, {0.8, -0.4, 0.3}, {0.1, 0.0, 0.0}},
      {{0.0, 0.0, 0.0}, {-0.4, 0.5, 0.0}, {0.12, 0.0, 0.0}, {0.8, -0.4, 0.3}, {0.0, -0.1, 0.05}},
      {{0.0, 0.0, 0.0}, {0.1, -0.5, 0.4}, {0.0, 0.15, 0.0}, {0.8, -0.4, 0.3}, {-0.05, 0.1, 0.1}},
  };
}

// One demo of family f: duration T, rate hz, goal perturbation of std `spread`, position noise.
Demo make_demo(const Family& f, double T, double hz, double spread, double noise, std::mt19937& g) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector3d dg(spread * n01(g), spread * n01(g), spread * n01(g));
  const Eigen::Vector3d h1 = f.h1 + dg;
  const Eigen::Vector3d r1 = h1 + f.roff;  // the robot meets the hand near the human's goal
  const double amp = 1.0 + 0.2 * spread / 0.05 * n01(g) * 0.5;
  Demo d;
  d.id = "d";
  const int n = static_cast<int>(std::floor(T * hz)) + 1;
  for (int j = 0; j < n; ++j) {
    const double t = (j == n - 1) ? T : j / hz;
    const double z = t / T;
    const double s = minjerk(z);
    d.t.push_back(t + 10.0);  // demos need not start at t = 0
    Eigen::Vector3d h = f.h0 + (h1 - f.h0) * s + amp * f.bump * std::sin(M_PI * z);
    Eigen::Vector3d r = f.r0 + (r1 - f.r0) * minjerk(std::clamp(1.2 * z - 0.1, 0.0, 1.0));
    h += Eigen::Vector3d(noise * n01(g), noise * n01(g), noise * n01(g));
    r += Eigen::Vector3d(noise * n01(g), noise * n01(g), noise * n01(g));
    d.h.push_back(h);
    d.r.push_back(r);
  }
  return d;
}

struct Set {
  std::vector<Demo> demos;
  std::vector<int> family;
};

Set make_set(int per_family, std::uint32_t seed, double spread = 0.05, double noise = 0.002, int n_fam = 3) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> dur(2.0, 4.0);
  Set s;
  const auto fams = families();
  for (int i = 0; i < per_family; ++i)
    for (int f = 0; f < n_fam; ++f) {
      s.demos.push_back(make_demo(fams[static_cast<std::size_t>(f)], dur(g), 20.0, spread, noise, g));
      s.family.push_back(f);
    }
  return s;
}

std::vector<double> phases(int n) {
  std::vector<double> z(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) z[static_cast<std::size_t>(k)] = static_cast<double>(k) / (n - 1);
  return z;
}

// Robot trajectory of a demo at phases z (linear interpolation in time).
std::vector<Eigen::Vector3d> robot_at(const Demo& d, const std::vector<double>& z) {
  std::vector<Eigen::Vector3d> out;
  for (double zz : z) {
    const double t = d.t.front() + zz * d.duration();
    std::size_t j = 0;
    while (j + 2 < d.t.size() && d.t[j + 1] < t) ++j;
    const double a = std::clamp((t - d.t[j]) / (d.t[j + 1] - d.t[j]), 0.0, 1.0);
    out.push_back((1 - a) * d.r[j] + a * d.r[j + 1]);
  }
  return out;
}

double rms(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / static_cast<double>(a.size()));
}

std::vector<Eigen::Vector3d> mean_traj(const std::vector<std::vector<Eigen::Vector3d>>& ts) {
  std::vector<Eigen::Vector3d> m(ts.front().size(), Eigen::Vector3d::Zero());
  for (const auto& t : ts)
    for (std::size_t i = 0; i < m.size(); ++i) m[i] += t[i] / static_cast<double>(ts.size());
  return m;
}

int argmax_row(const Eigen::MatrixXd& R, Eigen::Index i) {
  Eigen::Index k = 0;
  R.row(i).maxCoeff(&k);
  return static_cast<int>(k);
}

MipOptions opts3() {
  MipOptions o;
  o.n_components = 3;
  return o;
}

}  // namespace

TEST_CASE("basis rows are a partition of unity and the ProMP fit is translation-exact", "[mip]") {
  const auto z = phases(37);
  const Eigen::MatrixXd phi = basis_matrix(z, 12, 1.0);
  REQUIRE(phi.rows() == 37);
  REQUIRE(phi.cols() == 12);
  for (Eigen::Index i = 0; i < phi.rows(); ++i) REQUIRE(phi.row(i).sum() == Approx(1.0).margin(1e-12));
  std::vector<Eigen::Vector3d> y, y2;
  for (double zz : z) {
    y.emplace_back(std::sin(3 * zz), zz * zz, std::cos(zz));
    y2.push_back(y.back() + Eigen::Vector3d(1000.0, -50.0, 7.0));
  }
  const Eigen::MatrixXd w = fit_promp(z, y, 12, 1.0, 1e-3);
  const Eigen::MatrixXd w2 = fit_promp(z, y2, 12, 1.0, 1e-3);
  REQUIRE((w2.rowwise() - Eigen::RowVector3d(1000.0, -50.0, 7.0) - w).cwiseAbs().maxCoeff() < 1e-9);
  const Eigen::MatrixXd fit = phi * w;
  double e = 0.0;
  for (std::size_t i = 0; i < z.size(); ++i) e = std::max(e, (fit.row(static_cast<Eigen::Index>(i)).transpose() - y[i]).norm());
  REQUIRE(e < 0.02);
}

TEST_CASE("(1) conditioning on a full training demo with its true phase reproduces its robot trajectory", "[mip]") {
  const Set s = make_set(10, 11);
  const Model m = train(s.demos, opts3());
  const auto z = phases(50);
  std::vector<std::vector<Eigen::Vector3d>> truth;
  for (const auto& d : s.demos) truth.push_back(robot_at(d, z));
  // Spread of the robot trajectories (all, and within each family) around their mean.
  const auto all_mean = mean_traj(truth);
  double spread = 0.0;
  for (const auto& t : truth) spread += rms(t, all_mean) / static_cast<double>(truth.size());
  double within = 0.0, err = 0.0, err_max = 0.0;
  for (int f = 0; f < 3; ++f) {
    std::vector<std::vector<Eigen::Vector3d>> fam;
    for (std::size_t i = 0; i < truth.size(); ++i)
      if (s.family[i] == f) fam.push_back(truth[i]);
    const auto fm = mean_traj(fam);
    for (const auto& t : fam) within += rms(t, fm) / static_cast<double>(truth.size());
  }
  for (std::size_t i = 0; i < s.demos.size(); ++i) {
    const Demo& d = s.demos[i];
    Observation o;
    o.t = d.t;
    o.h = d.h;
    o.robot_start = d.r.front();
    const Prediction p = predict(m, o, z, d.duration());
    const double e = rms(p.r, truth[i]);
    err += e / static_cast<double>(s.demos.size());
    err_max = std::max(err_max, e);
  }
  INFO("spread " << spread << " within-family spread " << within << " mean err " << err << " max err " << err_max);
  REQUIRE(spread > 0.1);
  REQUIRE(err < 0.05 * spread);
  REQUIRE(err < 0.5 * within);  // the human samples are used, not just the component mean
  REQUIRE(err_max < 0.15 * spread);
}

TEST_CASE("(2) responsibilities pick the generating component on held-out demos", "[mip]") {
  const Set s = make_set(10, 21);
  const Model m = train(s.demos, opts3());
  // Component of each family = the majority of its training demos; the families must map 1:1.
  std::vector<int> comp_of(3, -1);
  for (int f = 0; f < 3; ++f) {
    std::vector<int> votes(3, 0);
    for (std::size_t i = 0; i < s.demos.size(); ++i)
      if (s.family[i] == f) ++votes[static_cast<std::size_t>(argmax_row(m.gmm.resp, static_cast<Eigen::Index>(i)))];
    comp_of[static_cast<std::size_t>(f)] =
        static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
    REQUIRE(votes[static_cast<std::size_t>(comp_of[static_cast<std::size_t>(f)])] == 10);
  }
  REQUIRE(comp_of[0] != comp_of[1]);
  REQUIRE(comp_of[1] != comp_of[2]);
  REQUIRE(comp_of[0] != comp_of[2]);
  const Set test = make_set(5, 99);
  int correct = 0, total = 0;
  for (double ratio : {0.4, 0.7, 1.0})
    for (std::size_t i = 0; i < test.demos.size(); ++i) {
      const Prediction p = predict(m, observe_prefix(test.demos[i], ratio), phases(20));
      const int want = comp_of[static_cast<std::size_t>(test.family[i])];
      REQUIRE(p.responsibilities.size() == 3);
      REQUIRE(p.responsibilities.sum() == Approx(1.0).margin(1e-9));
      if (p.map_component == want && p.responsibilities(want) > 0.9) ++correct;
      ++total;
    }
  INFO(correct << " of " << total);
  REQUIRE(correct == total);
}

TEST_CASE("(3) phase estimation recovers a known speed from half of a demo", "[mip]") {
  // One family, small spatial variation, durations in [2, 4] s.
  const Set s = make_set(20, 31, 0.01, 0.001, 1);
  MipOptions o;
  o.n_components = 1;
  const Model m = train(s.demos, o);
  const double step = m.candidate_durations[1] - m.candidate_durations[0];
  std::mt19937 g(5);
  for (double T : {2.3, 3.1, 3.7}) {
    const Demo d = make_demo(families()[0], T, 20.0, 0.01, 0.001, g);
    const Prediction p = predict(m, observe_prefix(d, 0.5), phases(10));
    INFO("true " << T << " estimated " << p.duration << " grid step " << step);
    REQUIRE(std::abs(p.duration - T) < 1.5 * step);
    REQUIRE(p.speed == Approx(1.0 / p.duration));
    REQUIRE(p.candidate_durations.size() == p.log_score.size());
  }
  // With the whole motion observed the estimate is the observed span.
  const Demo d = make_demo(families()[0], 2.71, 20.0, 0.01, 0.001, g);
  REQUIRE(predict(m, observe_prefix(d, 1.0), phases(5)).duration == Approx(2.71).epsilon(1e-9));
}

TEST_CASE("predictions are equivariant to translation and scale of the data frame", "[mip]") {
  const Set s = make_set(6, 41);
  const Eigen::Vector3d off(250.0, -1300.0, 40.0);
  const double sc = 1000.0;  // metres -> millimetres
  std::vector<Demo> moved = s.demos;
  for (auto& d : moved) {
    for (auto& p : d.h) p = sc * p + off;
    for (auto& p : d.r) p = sc * p + off;
  }
  const Model a = train(s.demos, opts3());
  const Model b = train(moved, opts3());
  const Set test = make_set(1, 43);
  for (std::size_t i = 0; i < test.demos.size(); ++i) {
    Observation oa = observe_prefix(test.demos[i], 0.5), ob = oa;
    for (auto& p : ob.h) p = sc * p + off;
    ob.robot_start = sc * ob.robot_start + off;
    const Prediction pa = predict(a, oa, phases(20));
    const Prediction pb = predict(b, ob, phases(20));
    REQUIRE(pa.duration == Approx(pb.duration));
    for (std::size_t k = 0; k < pa.r.size(); ++k) REQUIRE(((sc * pa.r[k] + off) - pb.r[k]).norm() < 1e-5 * sc);
  }
}

TEST_CASE("the robot start position is an observation of the robot at phase 0", "[mip]") {
  const Set s = make_set(8, 51);
  // Every training demo starts the robot at the same point, so the prior at phase 0 is tight
  // (std ~ sqrt(gmm_reg * v)); a tight start observation still moves the prediction onto it.
  MipOptions tight = opts3();
  tight.robot_start_noise = 1e-6;
  const Model m = train(s.demos, tight);
  Observation o = observe_prefix(s.demos[0], 0.3);
  o.robot_start += Eigen::Vector3d(0.05, -0.04, 0.03);
  const Prediction p = predict(m, o, {0.0, 1.0});
  REQUIRE((p.r[0] - o.robot_start).norm() < 0.005);
  // With the default noise the start still pulls the prediction most of the way.
  const Model md = train(s.demos, opts3());
  REQUIRE((predict(md, o, {0.0, 1.0}).r[0] - o.robot_start).norm() < 0.03);
  MipOptions off = opts3();
  off.condition_on_robot_start = false;
  const Model m2 = train(s.demos, off);
  const Prediction p2 = predict(m2, o, {0.0, 1.0});
  REQUIRE((p2.r[0] - o.robot_start).norm() > 0.03);
}

TEST_CASE("information-form scores equal the observation-space Gaussian formulas", "[mip]") {
  // Mixed rates and lengths in one training set.
  std::mt19937 g(81);
  std::uniform_real_distribution<double> dur(1.5, 6.0);
  std::vector<Demo> demos;
  const auto fams = families();
  for (int i = 0; i < 6; ++i)
    for (std::size_t f = 0; f < 2; ++f) demos.push_back(make_demo(fams[f], dur(g), i % 2 ? 30.0 : 10.0, 0.05, 0.003, g));
  MipOptions o;
  o.n_components = 2;
  o.n_basis = 7;
  o.n_speed_candidates = 9;
  const Model m = train(demos, o);
  const Demo test = make_demo(fams[1], 3.0, 10.0, 0.05, 0.003, g);
  const Observation obs = observe_prefix(test, 0.6);
  const auto z = phases(11);
  const Prediction p = predict(m, obs, z);
  const Eigen::Index B = 7, n = static_cast<Eigen::Index>(obs.t.size());
  const double s2h = o.obs_noise * m.var_h, s2r = o.robot_start_noise * m.var_r;
  Eigen::VectorXd y(3 * n + 3);
  for (Eigen::Index d = 0; d < 3; ++d) {
    for (Eigen::Index j = 0; j < n; ++j) y(d * n + j) = obs.h[static_cast<std::size_t>(j)](d);
    y(3 * n + d) = obs.robot_start(d);
  }
  auto design = [&](double T) {
    std::vector<double> zz;
    for (double t : obs.t) zz.push_back((t - obs.t.front()) / T);
    const Eigen::MatrixXd phi = basis_matrix(zz, 7, o.basis_width);
    const Eigen::MatrixXd phi0 = basis_matrix({0.0}, 7, o.basis_width);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n + 3, 6 * B);
    for (Eigen::Index d = 0; d < 3; ++d) {
      A.block(d * n, d * B, n, B) = phi;
      A.block(3 * n + d, (3 + d) * B, 1, B) = phi0;
    }
    return A;
  };
  auto log_normal = [](const Eigen::VectorXd& x, const Eigen::VectorXd& mu, const Eigen::MatrixXd& S) {
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    const Eigen::VectorXd u = llt.matrixL().solve(x - mu);
    const double ld = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    return -0.5 * (static_cast<double>(x.size()) * std::log(2.0 * M_PI) + ld + u.squaredNorm());
  };
  REQUIRE(p.candidate_durations.size() >= 2);
  for (std::size_t c = 0; c < p.candidate_durations.size(); ++c) {
    const double T = p.candidate_durations[c];
    const Eigen::MatrixXd AH = design(T).topLeftCorner(3 * n, 3 * B);
    Eigen::VectorXd lk(2);
    for (std::size_t k = 0; k < 2; ++k) {
      const Eigen::MatrixXd S = AH * m.gmm.sigma[k].topLeftCorner(3 * B, 3 * B) * AH.transpose() +
                                s2h * Eigen::MatrixXd::Identity(3 * n, 3 * n);
      lk(static_cast<Eigen::Index>(k)) = std::log(m.gmm.pi[k]) + log_normal(y.head(3 * n), AH * m.gmm.mu[k].head(3 * B), S);
    }
    const double mx = lk.maxCoeff();
    const double zs = (1.0 / T - m.speed_mean) / m.speed_std;
    const double direct = mx + std::log((lk.array() - mx).exp().sum()) - 0.5 * zs * zs;
    REQUIRE(p.log_score[c] == Approx(direct).epsilon(1e-7));
  }
  // Responsibilities and conditioned robot weights at the MAP duration, human + robot-start rows.
  const Eigen::MatrixXd A = design(p.duration);
  Eigen::VectorXd R = Eigen::VectorXd::Constant(3 * n + 3, s2h);
  R.tail(3).setConstant(s2r);
  Eigen::VectorXd lk(2);
  std::vector<Eigen::VectorXd> wr;
  for (std::size_t k = 0; k < 2; ++k) {
    const Eigen::MatrixXd& Sg = m.gmm.sigma[k];
    const Eigen::MatrixXd S = A * Sg * A.transpose() + Eigen::MatrixXd(R.asDiagonal());
    lk(static_cast<Eigen::Index>(k)) = std::log(m.gmm.pi[k]) + log_normal(y, A * m.gmm.mu[k], S);
    const Eigen::VectorXd post = m.gmm.mu[k] + Sg * A.transpose() * S.ldlt().solve(y - A * m.gmm.mu[k]);
    wr.push_back(post.tail(3 * B));
  }
  const Eigen::VectorXd resp_n = (lk.array() - lk.maxCoeff()).exp() / (lk.array() - lk.maxCoeff()).exp().sum();
  for (Eigen::Index k = 0; k < 2; ++k) REQUIRE(p.responsibilities(k) == Approx(resp_n(k)).margin(1e-9));
  const Eigen::VectorXd w = resp_n(0) * wr[0] + resp_n(1) * wr[1];
  REQUIRE((p.robot_weights - w).cwiseAbs().maxCoeff() < 1e-7);
  const Eigen::MatrixXd phi_out = basis_matrix(z, 7, o.basis_width);
  for (std::size_t j = 0; j < z.size(); ++j)
    for (Eigen::Index d = 0; d < 3; ++d)
      REQUIRE(p.r[j](d) == Approx(phi_out.row(static_cast<Eigen::Index>(j)).dot(w.segment(d * B, B))).margin(1e-9));
}

TEST_CASE("(4) bad inputs give clear errors", "[mip]") {
  const Set s = make_set(2, 61);  // 6 demos
  MipOptions o;
  o.n_components = 4;  // needs 8 demos
  REQUIRE_THROWS_AS(train(s.demos, o), mf::apps::Error);
  REQUIRE_THROWS_WITH(train(s.demos, o), Catch::Contains("too few demos"));
  REQUIRE_THROWS_AS(train({}, opts3()), mf::apps::Error);
  o.n_components = 2;
  const Model m = train(s.demos, o);
  Observation empty;
  REQUIRE_THROWS_WITH(predict(m, empty, phases(5)), Catch::Contains("empty observation"));
  Observation nan = observe_prefix(s.demos[0], 0.5);
  nan.h[1].x() = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(predict(m, nan, phases(5)), Catch::Contains("non-finite"));
  Observation r0 = observe_prefix(s.demos[0], 0.5);
  r0.robot_start.y() = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_AS(predict(m, r0, phases(5)), mf::apps::Error);
  Observation back = observe_prefix(s.demos[0], 0.5);
  back.t[2] = back.t[1];
  REQUIRE_THROWS_WITH(predict(m, back, phases(5)), Catch::Contains("strictly increasing"));
  Observation mism = observe_prefix(s.demos[0], 0.5);
  mism.h.pop_back();
  REQUIRE_THROWS_AS(predict(m, mism, phases(5)), mf::apps::Error);
  REQUIRE_THROWS_AS(predict(m, observe_prefix(s.demos[0], 0.5), {0.5, std::nan("")}), mf::apps::Error);
  std::vector<Demo> bad = s.demos;
  bad[3].r[2].z() = std::numeric_limits<double>::quiet_NaN();
  REQUIRE_THROWS_WITH(train(bad, o), Catch::Contains("non-finite"));
  bad = s.demos;
  bad[1].r.clear();
  REQUIRE_THROWS_WITH(train(bad, o), Catch::Contains("robot"));
  bad = s.demos;
  bad[2].t.resize(1);
  bad[2].h.resize(1);
  bad[2].r.resize(1);
  REQUIRE_THROWS_AS(train(bad, o), mf::apps::Error);
  MipOptions neg = o;
  neg.gmm_reg = 0.0;
  REQUIRE_THROWS_AS(train(s.demos, neg), mf::apps::Error);
  neg = o;
  neg.obs_noise = -1.0;
  REQUIRE_THROWS_AS(train(s.demos, neg), mf::apps::Error);
  REQUIRE_THROWS_AS(observe_prefix(s.demos[0], 0.0), mf::apps::Error);
  GmmOptions go;
  go.n_components = 3;
  REQUIRE_THROWS_AS(fit_gmm(Eigen::MatrixXd::Random(5, 4), go), mf::apps::Error);
}

TEST_CASE("GMM EM recovers well separated clusters and is deterministic", "[mip]") {
  std::mt19937 g(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::MatrixXd X(60, 2);
  for (Eigen::Index i = 0; i < 60; ++i) {
    const double cx = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 10.0 : -10.0);
    X(i, 0) = cx + n01(g);
    X(i, 1) = (i % 3 == 2 ? 8.0 : 0.0) + 0.5 * n01(g);
  }
  GmmOptions go;
  go.n_components = 3;
  go.reg = 1e-3;
  const Gmm a = fit_gmm(X, go);
  const Gmm b = fit_gmm(X, go);
  REQUIRE(a.log_likelihood == b.log_likelihood);
  for (Eigen::Index i = 0; i < 60; ++i) {
    REQUIRE(a.resp.row(i).sum() == Approx(1.0));
    REQUIRE(argmax_row(a.resp, i) == argmax_row(a.resp, i % 3));
    REQUIRE(a.resp.row(i).maxCoeff() > 0.99);
  }
  double pis = 0.0;
  for (double p : a.pi) pis += p;
  REQUIRE(pis == Approx(1.0));
}

TEST_CASE("(5) tuning returns values from its grid and is deterministic", "[mip]") {
  const Set s = make_set(5, 71);  // 15 demos
  MipOptions base;
  base.n_components = 3;
  base.em_restarts = 2;
  TuneGrid grid;
  grid.n_basis = {8, 14};
  grid.ridge = {1e-4, 1e-1};
  grid.obs_noise = {1e-4, 1e-2};
  grid.gmm_reg = {1e-3, 1e-1};
  grid.n_components = {2, 3};
  grid.ratios = {0.3, 1.0};
  grid.folds = 3;
  const TuneResult a = tune(s.demos, base, grid);
  const TuneResult b = tune(s.demos, base, grid);
  auto in = [](const auto& v, auto x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  REQUIRE(in(grid.n_basis, a.best.n_basis));
  REQUIRE(in(grid.ridge, a.best.ridge));
  REQUIRE(in(grid.obs_noise, a.best.obs_noise));
  REQUIRE(in(grid.gmm_reg, a.best.gmm_reg));
  REQUIRE(in(grid.n_components, a.best.n_components));
  REQUIRE(a.best.robot_start_noise == base.robot_start_noise);
  REQUIRE(std::isfinite(a.best_rms));
  REQUIRE(a.best.n_basis == b.best.n_basis);
  REQUIRE(a.best.ridge == b.best.ridge);
  REQUIRE(a.best.obs_noise == b.best.obs_noise);
  REQUIRE(a.best.gmm_reg == b.best.gmm_reg);
  REQUIRE(a.best.n_components == b.best.n_components);
  REQUIRE(a.best_rms == b.best_rms);
  REQUIRE(a.evaluated.size() == b.evaluated.size());
  double min_rms = std::numeric_limits<double>::infinity();
  for (const auto& e : a.evaluated) min_rms = std::min(min_rms, e.cv_rms);
  REQUIRE(a.best_rms == min_rms);
  // Full search over the same grid can only do as well or better.
  grid.full_search = true;
  const TuneResult f = tune(s.demos, base, grid);
  REQUIRE(f.evaluated.size() == 2u * 2u * 2u * 2u * 2u);
  REQUIRE(f.best_rms <= a.best_rms);
}

// The desktop tools' generators (apps/common/random.hpp) reproduce the streams of the copies they
// replaced (golden values from the former train/clustering.hpp SplitMix64 and synth's Rng).
TEST_CASE("desktop random numbers: SplitMix64 and xoshiro256** streams are the former ones", "[mip][rng]") {
  mf::apps::SplitMix64 a(20150601);
  REQUIRE(a.next() == 0xda5ef7c368aa04c6ULL);
  REQUIRE(a.next() == 0x4c4068a291c7303bULL);
  REQUIRE(a.next() == 0xe7e938e7e7519368ULL);
  REQUIRE(a.uniform() == 0.80713983988269022);
  std::uint64_t stream = 7;
  mf::apps::Xoshiro256 x(1 ^ mf::apps::splitmix64(stream));  // synth's Rng(seed 1, stream 7)
  REQUIRE(x.next() == 0x9c5c7575cd2893f7ULL);
  REQUIRE(x.next() == 0x760c84b0e202d3edULL);
  REQUIRE(x.next() == 0xbd3ae2b2908af351ULL);
  REQUIRE(x.uniform() == 0.5599468611857128);
  mf::apps::SplitMix64 b(3);
  for (int i = 0; i < 1000; ++i) REQUIRE(b.index(5) < 5u);
}

TEST_CASE("k-means (apps/common/kmeans.hpp): separated blobs, numbered by first appearance, deterministic", "[mip][kmeans]") {
  std::mt19937 g(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Index N = 60;
  Eigen::MatrixXd X(N, 2);
  for (Eigen::Index i = 0; i < N; ++i) {
    const double cx = (i % 3 == 0) ? 5.0 : (i % 3 == 1 ? -5.0 : 0.0);
    X(i, 0) = cx + 0.3 * n01(g);
    X(i, 1) = (i % 3 == 2 ? 6.0 : 0.0) + 0.3 * n01(g);
  }
  mf::apps::SplitMix64 r1(9), r2(9);
  const mf::apps::KMeansResult a = mf::apps::kmeans(X, 3, r1, mf::apps::KMeansOptions{5, 300});
  const mf::apps::KMeansResult b = mf::apps::kmeans(X, 3, r2, mf::apps::KMeansOptions{5, 300});
  REQUIRE(a.assignment == b.assignment);
  REQUIRE(a.inertia == b.inertia);
  for (Eigen::Index i = 0; i < N; ++i) REQUIRE(a.assignment[static_cast<std::size_t>(i)] == static_cast<int>(i % 3));
  REQUIRE(a.inertia < 0.5 * static_cast<double>(N));  // E = 2 * 0.3^2 per point
  REQUIRE_THROWS_AS(mf::apps::kmeans(X, 0, r1), mf::apps::Error);
  REQUIRE_THROWS_AS(mf::apps::kmeans(X, static_cast<int>(N) + 1, r1), mf::apps::Error);
}
