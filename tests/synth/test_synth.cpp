// Tests of the synthetic demonstration generator (apps/synth, docs/synth.md).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/demos_csv.hpp"
#include "synth/synth.hpp"

using mf::apps::Demo;
using mf::synth::Geometry;
using mf::synth::SynthDemo;
using mf::synth::SynthOptions;

namespace {

SynthOptions defaults() { return SynthOptions{}; }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

double speed(const std::vector<Eigen::Vector3d>& p, std::size_t k, double rate) {
  return (p[k + 1] - p[k]).norm() * rate;
}

// Mean speed over the first / last n sample intervals.
double start_speed(const std::vector<Eigen::Vector3d>& p, double rate, std::size_t n = 3) {
  double s = 0;
  for (std::size_t k = 0; k < n; ++k) s += speed(p, k, rate);
  return s / static_cast<double>(n);
}
double end_speed(const std::vector<Eigen::Vector3d>& p, double rate, std::size_t n = 3) {
  double s = 0;
  for (std::size_t k = p.size() - 1 - n; k + 1 < p.size(); ++k) s += speed(p, k, rate);
  return s / static_cast<double>(n);
}
double peak_speed(const std::vector<Eigen::Vector3d>& p, double rate) {
  double m = 0;
  for (std::size_t k = 0; k + 1 < p.size(); ++k) m = std::max(m, speed(p, k, rate));
  return m;
}

// Largest distance of a sample from the straight line through the first and last sample.
double chord_deviation(const std::vector<Eigen::Vector3d>& p) {
  const Eigen::Vector3d a = p.front(), b = p.back();
  const Eigen::Vector3d u = (b - a).normalized();
  double m = 0;
  for (const auto& x : p) {
    const Eigen::Vector3d v = x - a;
    m = std::max(m, (v - v.dot(u) * u).norm());
  }
  return m;
}

// Movement span measured from the data: first sample farther than thr from the first sample,
// last sample farther than thr from the last one.
std::pair<double, double> measured_motion(const Demo& d, const std::vector<Eigen::Vector3d>& p, double thr = 0.02) {
  std::size_t i0 = 0, i1 = p.size() - 1;
  while (i0 < p.size() && (p[i0] - p.front()).norm() < thr) ++i0;
  while (i1 > 0 && (p[i1] - p.back()).norm() < thr) --i1;
  return {d.t[i0], d.t[i1]};
}

Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& x : v) s += x;
  return s / static_cast<double>(v.size());
}
double rms_spread(const std::vector<Eigen::Vector3d>& v) {
  const Eigen::Vector3d m = mean(v);
  double s = 0;
  for (const auto& x : v) s += (x - m).squaredNorm();
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

TEST_CASE("synth: same seed gives identical CSV text, a different seed different text", "[synth]") {
  SynthOptions a = defaults();
  const std::string t1 = mf::apps::format_demos_csv(mf::synth::synthesize(a));
  const std::string t2 = mf::apps::format_demos_csv(mf::synth::synthesize(a));
  REQUIRE(t1 == t2);
  SynthOptions b = a;
  b.seed = 2;
  const std::string t3 = mf::apps::format_demos_csv(mf::synth::synthesize(b));
  REQUIRE(t1 != t3);
  // Every demo differs, not just one.
  const auto d1 = mf::synth::synthesize(a), d3 = mf::synth::synthesize(b);
  REQUIRE(d1.size() == d3.size());
  for (std::size_t i = 0; i < d1.size(); ++i) CHECK((d1[i].h.front() - d3[i].h.front()).norm() > 1e-4);
}

TEST_CASE("synth: the fixtures are what the defaults generate (byte-identical)", "[synth]") {
  const SynthOptions o = defaults();
  const auto tt = mf::synth::split_train_test(mf::synth::synthesize_detailed(o), o);
  const std::string dir = std::string(MF_SOURCE_DIR) + "/fixtures/demos/";
  const std::string train = slurp(dir + "train.csv"), test = slurp(dir + "test.csv");
  REQUIRE(!train.empty());
  REQUIRE(!test.empty());
  CHECK(train == mf::apps::format_demos_csv(tt.train));
  CHECK(test == mf::apps::format_demos_csv(tt.test));
}

TEST_CASE("synth: labels, ids, counts and the train/test split", "[synth]") {
  const SynthOptions o = defaults();
  const auto all = mf::synth::synthesize_detailed(o);
  REQUIRE(all.size() == 80);
  std::map<std::string, int> per_label;
  std::set<std::string> ids;
  const std::regex id_re("(center_handover|right_handover|right_swipe|left_swipe)_([0-9]{2})");
  for (const SynthDemo& s : all) {
    per_label[s.demo.label]++;
    CHECK(ids.insert(s.demo.id).second);
    std::smatch m;
    REQUIRE(std::regex_match(s.demo.id, m, id_re));
    CHECK(m[1] == s.demo.label);
    CHECK(std::stoi(m[2]) == s.truth.index + 1);
    CHECK(s.demo.label == mf::synth::mode_label(s.truth.mode));
    CHECK(s.demo.t.size() == s.demo.h.size());
    CHECK(s.demo.t.size() == s.demo.r.size());
    CHECK(s.demo.t.size() >= 20);
  }
  CHECK(per_label.size() == 4);
  for (const char* l : {"center_handover", "right_handover", "right_swipe", "left_swipe"}) CHECK(per_label[l] == 20);

  const auto tt = mf::synth::split_train_test(all, o);
  REQUIRE(tt.train.size() == 40);
  REQUIRE(tt.test.size() == 40);
  std::map<std::string, int> tr, te;
  for (const Demo& d : tt.train) {
    tr[d.label]++;
    CHECK(std::stoi(d.id.substr(d.id.size() - 2)) <= 10);
  }
  for (const Demo& d : tt.test) {
    te[d.label]++;
    CHECK(std::stoi(d.id.substr(d.id.size() - 2)) > 10);
  }
  for (const auto& [l, n] : tr) CHECK(n == 10);
  for (const auto& [l, n] : te) CHECK(n == 10);

  SynthOptions o2 = o;
  o2.per_mode = 7;
  o2.test_fraction = 0.3;  // round(2.1) = 2 per mode to test
  const auto tt2 = mf::synth::split_train_test(mf::synth::synthesize_detailed(o2), o2);
  CHECK(tt2.test.size() == 8);
  CHECK(tt2.train.size() == 20);
  CHECK(mf::synth::demo_id(mf::synth::Mode::kLeftSwipe, 4, 150) == "left_swipe_005");
  CHECK(mf::synth::demo_id(mf::synth::Mode::kRightSwipe, 0, 5) == "right_swipe_01");
}

TEST_CASE("synth: times are exactly k / rate", "[synth]") {
  for (double rate : {10.0, 25.0, 7.0}) {
    SynthOptions o = defaults();
    o.rate = rate;
    o.per_mode = 3;
    for (const Demo& d : mf::synth::synthesize(o))
      for (std::size_t k = 0; k < d.t.size(); ++k) REQUIRE(d.t[k] == static_cast<double>(k) / rate);
  }
  // A higher rate gives proportionally more samples over the same motion.
  SynthOptions a = defaults(), b = defaults();
  b.rate = 50;
  const auto da = mf::synth::synthesize_detailed(a), db = mf::synth::synthesize_detailed(b);
  for (std::size_t i = 0; i < da.size(); ++i) {
    CHECK(da[i].truth.total == db[i].truth.total);  // the motion does not depend on the rate
    CHECK(std::abs(static_cast<double>(db[i].demo.t.size()) - 5.0 * static_cast<double>(da[i].demo.t.size())) <= 5.0);
  }
}

TEST_CASE("synth: every demo starts and ends at rest and moves in between", "[synth]") {
  const SynthOptions o = defaults();
  for (const SynthDemo& s : mf::synth::synthesize_detailed(o)) {
    const Demo& d = s.demo;
    INFO(d.id);
    // Noise of 2.5 mm per axis gives ~0.06 m/s of finite-difference "speed" at 10 Hz; motion peaks
    // are ~0.3-3 m/s.
    CHECK(start_speed(d.h, o.rate) < 0.15);
    CHECK(end_speed(d.h, o.rate) < 0.15);
    CHECK(start_speed(d.r, o.rate) < 0.15);
    CHECK(end_speed(d.r, o.rate) < 0.15);
    CHECK(peak_speed(d.h, o.rate) > 0.3);
    CHECK(peak_speed(d.r, o.rate) > 0.3);
    // Rests of 0.5-1 s at both ends (truth).
    CHECK(s.truth.human_start >= 0.5);
    CHECK(s.truth.human_start <= 1.0);
    CHECK(d.t.back() - std::max(s.truth.human_start + s.truth.human_duration,
                                s.truth.robot_start + s.truth.robot_duration) >= 0.4);
  }
  // Noise-free: exactly constant over the rests.
  SynthOptions q = o;
  q.noise_sd = 0;
  for (const SynthDemo& s : mf::synth::synthesize_detailed(q)) {
    CHECK(s.demo.h[0] == s.demo.h[4]);
    CHECK(s.demo.r[0] == s.demo.r[4]);
    CHECK(s.demo.h.back() == s.demo.h[s.demo.h.size() - 4]);
    CHECK(s.demo.r.back() == s.demo.r[s.demo.r.size() - 4]);
  }
}

TEST_CASE("synth: durations within one mode vary by up to 2x", "[synth]") {
  const SynthOptions o = defaults();
  const auto all = mf::synth::synthesize_detailed(o);
  for (mf::synth::Mode m : mf::synth::kModes) {
    double fmin = 1e9, fmax = 0, tmin = 1e9, tmax = 0, mmin = 1e9, mmax = 0;
    for (const SynthDemo& s : all) {
      if (s.truth.mode != m) continue;
      fmin = std::min(fmin, s.truth.human_duration);
      fmax = std::max(fmax, s.truth.human_duration);
      CHECK(s.truth.duration_factor >= 1.0);
      CHECK(s.truth.duration_factor < 2.0);
      tmin = std::min(tmin, s.demo.duration());
      tmax = std::max(tmax, s.demo.duration());
      const auto [a, b] = measured_motion(s.demo, s.demo.h);
      mmin = std::min(mmin, b - a);
      mmax = std::max(mmax, b - a);
    }
    INFO(mf::synth::mode_label(m) << ": truth " << fmin << ".." << fmax << ", measured " << mmin << ".." << mmax
                                  << ", demo " << tmin << ".." << tmax);
    CHECK(fmax / fmin >= 1.6);
    CHECK(fmax / fmin <= 2.0);
    CHECK(mmax / mmin >= 1.5);  // visible in the data, not only in the truth
    CHECK(tmax / tmin >= 1.3);
  }
}

TEST_CASE("synth: the robot reacts after the human and arrives around when the human does", "[synth]") {
  const SynthOptions o = defaults();
  std::vector<double> lags;
  for (const SynthDemo& s : mf::synth::synthesize_detailed(o)) {
    INFO(s.demo.id);
    const mf::synth::DemoTruth& t = s.truth;
    const double delay = t.robot_start - t.human_start;
    const double arrive = (t.robot_start + t.robot_duration) - (t.human_start + t.human_duration);
    CHECK(delay >= 0.25);
    CHECK(delay <= 0.45);
    CHECK(std::abs(arrive) <= 0.5);
    CHECK(t.robot_duration >= 0.8 * t.human_duration);
    CHECK(t.robot_duration <= 1.0 * t.human_duration);
    // In the data (2 cm from the rest position): the robot leaves its rest after the human.
    const auto [h0, h1] = measured_motion(s.demo, s.demo.h);
    const auto [r0, r1] = measured_motion(s.demo, s.demo.r);
    CHECK(r0 >= h0);
    CHECK(std::abs(r1 - h1) <= 0.7);
    lags.push_back(r0 - h0);
  }
  std::sort(lags.begin(), lags.end());
  CHECK(lags[lags.size() / 2] >= 0.2);
}

TEST_CASE("synth: every robot position is reachable by Baxter's right arm and above the table", "[synth]") {
  const Eigen::Vector3d shoulder = Geometry::shoulder();
  double worst = 0, lowest = 1e9, lowest_h = 1e9;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SynthOptions o = defaults();
    o.seed = seed;
    for (const Demo& d : mf::synth::synthesize(o)) {
      for (const auto& r : d.r) {
        worst = std::max(worst, (r - shoulder).norm());
        lowest = std::min(lowest, r.z());
      }
      for (const auto& h : d.h) lowest_h = std::min(lowest_h, h.z());
    }
  }
  INFO("max distance from right_lower_shoulder " << worst << " m, lowest robot z " << lowest << ", lowest hand z "
                                                 << lowest_h);
  CHECK(worst <= 0.95);
  CHECK(lowest > Geometry::kTableZ + 0.05);
  CHECK(lowest_h > Geometry::kTableZ + 0.02);
  // The robot rest is Baxter's neutral right_hand position.
  CHECK((Geometry::robot_rest() - shoulder).norm() < 0.8);
}

TEST_CASE("synth: robot paths are curved, not straight lines between their end points", "[synth]") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SynthOptions o = defaults();
    o.seed = seed;
    for (const Demo& d : mf::synth::synthesize(o)) {
      INFO(d.id << " seed " << seed);
      CHECK(chord_deviation(d.r) > 0.05);
      CHECK(chord_deviation(d.h) > 0.01);
    }
  }
}

TEST_CASE("synth: modes are spatially distinct, demos of one mode vary by several cm", "[synth]") {
  const SynthOptions o = defaults();
  const auto all = mf::synth::synthesize_detailed(o);
  std::map<int, std::vector<Eigen::Vector3d>> hs, he, rs, re;
  for (const SynthDemo& s : all) {
    const int m = static_cast<int>(s.truth.mode);
    hs[m].push_back(s.demo.h.front());
    he[m].push_back(s.demo.h.back());
    rs[m].push_back(s.demo.r.front());
    re[m].push_back(s.demo.r.back());
  }
  for (int m = 0; m < mf::synth::kNumModes; ++m) {
    INFO(mf::synth::mode_label(mf::synth::kModes[static_cast<std::size_t>(m)]));
    CHECK(rms_spread(hs[m]) > 0.03);
    CHECK(rms_spread(hs[m]) < 0.10);
    CHECK(rms_spread(he[m]) > 0.03);
    CHECK(rms_spread(he[m]) < 0.10);
    CHECK(rms_spread(rs[m]) > 0.02);
    CHECK(rms_spread(re[m]) > 0.015);
    CHECK(rms_spread(re[m]) < 0.10);
    for (int n = m + 1; n < mf::synth::kNumModes; ++n) {
      INFO("vs " << mf::synth::mode_label(mf::synth::kModes[static_cast<std::size_t>(n)]));
      CHECK((mean(he[m]) - mean(he[n])).norm() > 0.2);
      CHECK((mean(re[m]) - mean(re[n])).norm() > 0.2);
      // Distinct beyond the spread: the nearest pair of end points of two modes is apart.
      double nearest = 1e9;
      for (const auto& a : re[m])
        for (const auto& b : re[n]) nearest = std::min(nearest, (a - b).norm());
      CHECK(nearest > 0.1);
    }
  }
}

TEST_CASE("synth: the CSV round-trips through read_demos_csv", "[synth]") {
  const SynthOptions o = defaults();
  const auto demos = mf::synth::synthesize(o);
  const std::string path = "synth_roundtrip_test.csv";
  mf::apps::write_demos_csv(path, demos);
  const mf::apps::DemoSet set = mf::apps::read_demos_csv(path);
  std::remove(path.c_str());
  REQUIRE(set.has_labels);
  REQUIRE(set.has_robot);
  REQUIRE(set.demos.size() == demos.size());
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Demo &a = demos[i], &b = set.demos[i];
    REQUIRE(a.id == b.id);
    REQUIRE(a.label == b.label);
    REQUIRE(a.t == b.t);  // exact: t = k / 10 and positions rounded to 1e-6 m print exactly
    REQUIRE(a.h == b.h);
    REQUIRE(a.r == b.r);
  }
  // Positions are on the 1e-6 m grid.
  for (const Demo& d : demos)
    for (const auto& h : d.h)
      for (int k = 0; k < 3; ++k) REQUIRE(std::round(h[k] * 1e6) / 1e6 == h[k]);
}

TEST_CASE("demos CSV writer: replaces a file whole, or leaves what was there untouched", "[synth][csv]") {
  const auto demos = mf::synth::synthesize(defaults());
  const std::vector<Demo> one(demos.begin(), demos.begin() + 1);
  const std::string path = "csv_atomic_test.csv";
  {
    std::ofstream(path) << "old contents\n";
  }
  mf::apps::write_demos_csv(path, one);
  REQUIRE(slurp(path) == mf::apps::format_demos_csv(one));
  REQUIRE(!std::ifstream(path + ".tmp").good());
  std::remove(path.c_str());

  // The target is a directory holding a file: the rename fails, the error names the path, the
  // directory and its file are as they were and no temporary file is left behind.
  const std::string dir = "csv_atomic_test_dir";
  std::remove((dir + "/keep").c_str());
  std::remove(dir.c_str());
  REQUIRE(std::system(("mkdir -p " + dir).c_str()) == 0);
  {
    std::ofstream(dir + "/keep") << "kept\n";
  }
  try {
    mf::apps::write_demos_csv(dir, one);
    FAIL("writing over a directory did not fail");
  } catch (const mf::apps::DataError& e) {
    REQUIRE(std::string(e.what()).find(dir) != std::string::npos);
  }
  REQUIRE(slurp(dir + "/keep") == "kept\n");
  REQUIRE(!std::ifstream(dir + ".tmp").good());
  std::remove((dir + "/keep").c_str());
  std::remove(dir.c_str());
}

TEST_CASE("demos CSV writer: writes only the columns the demos have, quotes ids", "[synth][csv]") {
  const auto demos = mf::synth::synthesize(defaults());
  std::vector<Demo> bare(demos.begin(), demos.begin() + 2);
  for (Demo& d : bare) {
    d.label.clear();
    d.r.clear();
  }
  bare[0].id = "a,\"b\"";
  const std::string text = mf::apps::format_demos_csv(bare);
  REQUIRE(text.substr(0, text.find('\n')) == "demo,t,hx,hy,hz");
  const mf::apps::DemoSet back = mf::apps::parse_demos_csv(text, "bare.csv", mf::apps::ReadOptions{false, 2});
  CHECK_FALSE(back.has_labels);
  CHECK_FALSE(back.has_robot);
  REQUIRE(back.demos.size() == 2);
  CHECK(back.demos[0].id == bare[0].id);
  CHECK(back.demos[1].h == bare[1].h);
  bare[1].r = demos[1].r;  // one demo with robot samples, one without: no single file holds both
  CHECK_THROWS_AS(mf::apps::format_demos_csv(bare), mf::apps::DataError);
}

TEST_CASE("synth: bad options are rejected with the option's name", "[synth]") {
  auto msg = [](SynthOptions o) -> std::string {
    try {
      mf::synth::validate(o);
    } catch (const mf::apps::Error& e) {
      return e.what();
    }
    return "";
  };
  SynthOptions o = defaults();
  CHECK(msg(o).empty());
  o.rate = 0;
  CHECK(msg(o).find("--rate") != std::string::npos);
  o.rate = -3;
  CHECK(msg(o).find("--rate") != std::string::npos);
  o.rate = 0.5;
  CHECK(msg(o).find("--rate") != std::string::npos);
  o.rate = 2000;
  CHECK(msg(o).find("--rate") != std::string::npos);
  o.rate = std::nan("");
  CHECK(msg(o).find("--rate") != std::string::npos);
  o = defaults();
  o.per_mode = 0;
  CHECK(msg(o).find("--per-mode") != std::string::npos);
  o = defaults();
  o.test_fraction = 1.5;
  CHECK(msg(o).find("--test-fraction") != std::string::npos);
  o = defaults();
  o.noise_sd = -1;
  CHECK(msg(o).find("--noise") != std::string::npos);
  o = defaults();
  o.per_mode = 0;
  CHECK_THROWS_AS(mf::synth::synthesize(o), mf::apps::Error);
}
