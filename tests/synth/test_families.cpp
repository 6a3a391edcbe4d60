// Tests of the demonstration families (apps/synth/families.*, docs/synth.md "Families") and of the
// figures `motionflow describe` computes for them (apps/datatools/describe.*).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <sstream>
#include <string>

#include "common/demos_csv.hpp"
#include "datatools/describe.hpp"
#include "synth/families.hpp"

using mf::apps::Demo;
using mf::synth::FamilyDemo;
using mf::synth::FamilyOptions;

namespace {

FamilyOptions family(const std::string& name, int per_mode = 0, std::uint64_t seed = 1) {
  FamilyOptions o;
  o.family = name;
  o.per_mode = per_mode;
  o.seed = seed;
  return o;
}

std::vector<Demo> demos_of(const std::vector<FamilyDemo>& v) {
  std::vector<Demo> out;
  for (const FamilyDemo& d : v) out.push_back(d.demo);
  return out;
}

mf::apps::Description describe_all(const std::vector<FamilyDemo>& v) {
  mf::apps::DemoSet set;
  set.demos = demos_of(v);
  set.has_labels = set.has_robot = true;
  return mf::apps::describe(set);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Generated once per family and seed: the tests share them (the whole file runs in a few seconds).
const std::vector<FamilyDemo>& cached(const std::string& name, int per_mode = 0) {
  static std::map<std::pair<std::string, int>, std::vector<FamilyDemo>> cache;
  auto it = cache.find({name, per_mode});
  if (it == cache.end()) it = cache.emplace(std::make_pair(name, per_mode), mf::synth::synthesize_family(family(name, per_mode))).first;
  return it->second;
}

}  // namespace

double corr(const std::vector<double>& x, const std::vector<double>& y) { return mf::apps::abs_correlation(x, y); }

// Families at 200 demos a mode (fast: under a second for all five).
constexpr int kBig = 200;

TEST_CASE("families: same seed, same bytes, another seed, other demos", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    INFO(name);
    const FamilyOptions o = family(name, 5);
    const std::string a = mf::apps::format_demos_csv(demos_of(mf::synth::synthesize_family(o)));
    const std::string b = mf::apps::format_demos_csv(demos_of(mf::synth::synthesize_family(o)));
    CHECK(a == b);
    const auto c = mf::synth::synthesize_family(family(name, 5, 2));
    const auto d = mf::synth::synthesize_family(o);
    REQUIRE(c.size() == d.size());
    for (std::size_t i = 0; i < c.size(); ++i) CHECK(c[i].demo.h.front() != d[i].demo.h.front());
  }
}

TEST_CASE("families: the bundled splits are what the documented commands generate", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    INFO(name);
    const FamilyOptions o = family(name);
    const mf::synth::FamilySplit s = mf::synth::split_family(cached(name), o);
    const std::string dir = std::string(MF_SOURCE_DIR) + "/fixtures/families/" + name + "/";
    const std::string train = slurp(dir + "train.csv"), test = slurp(dir + "test.csv");
    REQUIRE(!train.empty());
    CHECK(train == mf::apps::format_demos_csv(s.train));
    CHECK(test == mf::apps::format_demos_csv(s.test));
    CHECK(s.train.size() <= 128);  // the sbc preset's demo capacity
    const double frac = static_cast<double>(s.test.size()) / static_cast<double>(s.train.size() + s.test.size());
    CHECK(frac >= 0.3);
    CHECK(frac <= 0.52);
    CHECK(train.size() + test.size() < 2600000);
  }
}

TEST_CASE("families: counts, labels, ids, rates and lengths", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    INFO(name);
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    CHECK(info.labels.size() >= 4);
    CHECK(info.labels.size() <= 12);
    for (int n : info.per_mode) {
      CHECK(n >= 7);
      CHECK(n <= 50);
    }
    CHECK(info.rate >= 29);
    CHECK(info.rate <= 40);
    const auto& v = cached(name);
    std::map<std::string, int> per_label;
    std::set<std::string> ids;
    for (const FamilyDemo& d : v) {
      INFO(d.demo.id);
      per_label[d.demo.label]++;
      CHECK(ids.insert(d.demo.id).second);
      CHECK(d.demo.id.rfind(d.demo.label + "_", 0) == 0);
      CHECK(d.demo.label == info.labels[static_cast<std::size_t>(d.truth.mode)]);
      CHECK(d.demo.t.size() >= 50);
      CHECK(d.demo.t.size() <= 600);
      CHECK(d.demo.t.front() == 0.0);
      for (std::size_t k = 1; k < d.demo.t.size(); ++k) REQUIRE(d.demo.t[k] > d.demo.t[k - 1]);
      const double rate = static_cast<double>(d.demo.t.size() - 1) / d.demo.duration();
      CHECK(rate <= info.rate * 1.01);
      CHECK(rate >= info.rate * 0.85);  // dropouts lower the mean rate a little
    }
    for (std::size_t m = 0; m < info.labels.size(); ++m) CHECK(per_label[info.labels[m]] == info.per_mode[m]);
  }
  // --per-mode and --rate override the defaults; the motion does not depend on the rate.
  FamilyOptions o = family("handover", 3);
  o.rate = 60;
  const auto fast = mf::synth::synthesize_family(o);
  const auto slow = mf::synth::synthesize_family(family("handover", 3));
  REQUIRE(fast.size() == 12);
  for (std::size_t i = 0; i < fast.size(); ++i) {
    CHECK(fast[i].truth.human_goal == slow[i].truth.human_goal);
    CHECK(std::abs(fast[i].demo.duration() - slow[i].demo.duration()) < 0.05);
    CHECK(static_cast<double>(fast[i].demo.t.size()) > 1.8 * static_cast<double>(slow[i].demo.t.size()));
  }
  // Bad options name themselves.
  auto msg = [](FamilyOptions f) -> std::string {
    try {
      mf::synth::validate(f);
    } catch (const mf::apps::Error& e) {
      return e.what();
    }
    return "";
  };
  CHECK(msg(family("nope")).find("--family") != std::string::npos);
  FamilyOptions bad = family("many");
  bad.rate = 0.5;
  CHECK(msg(bad).find("--rate") != std::string::npos);
  bad = family("many");
  bad.noise_sd = 0.2;
  CHECK(msg(bad).find("--noise") != std::string::npos);
  bad = family("many");
  bad.test_fraction = 1.5;
  CHECK(msg(bad).find("--test-fraction") != std::string::npos);
}

TEST_CASE("families: the partner's goal follows the human's with the documented coupling per axis", "[synth][families]") {
  double lo = 1, hi = 0;
  for (const std::string& name : mf::synth::family_names()) {
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    const auto& v = cached(name, 2 * kBig);
    double err = 0, n = 0;
    for (std::size_t m = 0; m < info.labels.size(); ++m)
      for (int a = 0; a < 3; ++a) {
        std::vector<double> x, y;
        for (const FamilyDemo& d : v)
          if (d.truth.mode == static_cast<int>(m)) {
            x.push_back(d.truth.human_goal[a]);
            y.push_back(d.truth.partner_goal[a]);
          }
        const double beta = info.coupling[m][a];
        INFO(name << " " << info.labels[m] << " axis " << a << " beta " << beta);
        // sampling sd of a correlation over 400 demos: (1 - beta^2) / 20, at most 0.05
        CHECK(std::abs(corr(x, y) - beta) < 0.2);
        err += std::abs(corr(x, y) - beta);
        n += 1;
        lo = std::min(lo, beta);
        hi = std::max(hi, beta);
      }
    INFO(name << ": mean |measured - beta| " << err / n);
    CHECK(err / n < 0.06);
  }
  CHECK(lo <= 0.1);   // from weak ...
  CHECK(hi >= 0.95);  // ... to strong
}

TEST_CASE("families: modes are far apart compared with their within-mode spread", "[synth][families]") {
  // Goal families: the nearest mean human goals of two modes are at least 0.28 m and 6 within-mode
  // sd (the largest per-axis sd of either mode) apart, while the within-mode spread stays several cm
  // (the partner's coupling to it must matter). Measured on 200 demos a mode.
  for (const std::string& name : mf::synth::family_names()) {
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    if (info.partner_copy || info.objects) continue;  // objects: one kind of motion (below)
    const std::size_t M = info.labels.size();
    std::vector<Eigen::Vector3d> mean(M, Eigen::Vector3d::Zero()), sd(M, Eigen::Vector3d::Zero());
    std::vector<double> count(M, 0);
    for (const FamilyDemo& d : cached(name, kBig)) {
      const auto m = static_cast<std::size_t>(d.truth.mode);
      mean[m] += d.truth.human_goal;
      count[m] += 1;
    }
    for (std::size_t m = 0; m < M; ++m) mean[m] /= count[m];
    for (const FamilyDemo& d : cached(name, kBig)) {
      const auto m = static_cast<std::size_t>(d.truth.mode);
      sd[m] += (d.truth.human_goal - mean[m]).cwiseAbs2();
    }
    double nearest = 1e9, ratio = 1e9;
    for (std::size_t m = 0; m < M; ++m) {
      sd[m] = (sd[m] / count[m]).cwiseSqrt();
      INFO(name << " " << info.labels[m] << " goal sd " << sd[m].transpose());
      CHECK(sd[m].maxCoeff() >= 0.025);  // several cm: the partner's path depends on it
      CHECK(sd[m].maxCoeff() <= 0.06);
    }
    for (std::size_t a = 0; a < M; ++a)
      for (std::size_t b = a + 1; b < M; ++b) {
        const double dist = (mean[a] - mean[b]).norm();
        nearest = std::min(nearest, dist);
        ratio = std::min(ratio, dist / std::max(sd[a].maxCoeff(), sd[b].maxCoeff()));
      }
    INFO(name << ": nearest mode goals " << nearest << " m, " << ratio << " within-mode sd");
    CHECK(nearest >= 0.28);
    CHECK(ratio >= 6.0);
  }
  // Writing: the noise-free stroke of each shape sampled at 20 fractions of its duration (relative
  // to its first point); the RMS distance between two shapes' mean strokes is at least 3 times the
  // largest within-shape RMS deviation from its mean stroke. Demos not cut at the start.
  FamilyOptions o = family("writing", 40);
  o.noise_sd = 0;
  const auto v = mf::synth::synthesize_family(o);
  const std::size_t M = mf::synth::family_info("writing").labels.size();
  constexpr int kS = 20;
  auto stroke = [](const FamilyDemo& d) {
    std::vector<Eigen::Vector3d> s;
    for (int i = 0; i < kS; ++i) {
      const double t = d.truth.human_onset + (d.truth.human_arrival - d.truth.human_onset) * i / (kS - 1.0);
      std::size_t k = 1;
      while (k + 1 < d.demo.t.size() && d.demo.t[k] < t) ++k;
      const double u = std::min(1.0, std::max(0.0, (t - d.demo.t[k - 1]) / (d.demo.t[k] - d.demo.t[k - 1])));
      s.push_back(d.demo.h[k - 1] + u * (d.demo.h[k] - d.demo.h[k - 1]) - d.truth.human_rest);
    }
    return s;
  };
  auto rms = [](const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
    double s = 0;
    for (int i = 0; i < kS; ++i) s += (a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]).squaredNorm();
    return std::sqrt(s / kS);
  };
  std::vector<std::vector<Eigen::Vector3d>> mean(M, std::vector<Eigen::Vector3d>(kS, Eigen::Vector3d::Zero()));
  std::vector<double> count(M, 0);
  for (const FamilyDemo& d : v) {
    if (d.truth.cut_start) continue;
    const auto m = static_cast<std::size_t>(d.truth.mode);
    const auto s = stroke(d);
    for (int i = 0; i < kS; ++i) mean[m][static_cast<std::size_t>(i)] += s[static_cast<std::size_t>(i)];
    count[m] += 1;
  }
  for (std::size_t m = 0; m < M; ++m)
    for (auto& p : mean[m]) p /= count[m];
  double within = 0, between = 1e9;
  for (const FamilyDemo& d : v)
    if (!d.truth.cut_start) within = std::max(within, rms(stroke(d), mean[static_cast<std::size_t>(d.truth.mode)]));
  for (std::size_t a = 0; a < M; ++a)
    for (std::size_t b = a + 1; b < M; ++b) between = std::min(between, rms(mean[a], mean[b]));
  INFO("writing: nearest shapes " << between << " m RMS apart, largest within-shape deviation " << within << " m");
  CHECK(within > 0.01);
  CHECK(between >= 3.0 * within);
}

TEST_CASE("families: hand-overs anywhere in a region, labels that name objects", "[synth][families]") {
  // handover_region (recorded hand-overs, recorded-motion.md): the partner's end points spread
  // continuously (sd about 5 / 8 / 12 cm per axis, range over 4 sd), every object is handed over
  // along the same motion (the objects' mean human goals within 3 cm, the sampling error of 200
  // demos: labels do not name motions), and human and partner final positions correlate 0.85 to 0.95 per axis over all demos.
  const mf::synth::FamilyInfo info = mf::synth::family_info("handover_region");
  CHECK(info.objects);
  const auto& v = cached("handover_region", kBig);
  std::map<int, Eigen::Vector3d> goal_sum;
  std::map<int, double> count;
  std::vector<std::vector<double>> hf(3), rf(3);
  for (const FamilyDemo& d : v) {
    goal_sum.emplace(d.truth.mode, Eigen::Vector3d::Zero()).first->second += d.truth.human_goal;
    count[d.truth.mode] += 1;
    for (int a = 0; a < 3; ++a) {
      hf[static_cast<std::size_t>(a)].push_back(d.demo.h.back()[a]);
      rf[static_cast<std::size_t>(a)].push_back(d.demo.r.back()[a]);
    }
  }
  std::vector<Eigen::Vector3d> means;
  for (const auto& [m, s] : goal_sum) means.push_back(s / count[m]);
  for (std::size_t a = 0; a < means.size(); ++a)
    for (std::size_t b = a + 1; b < means.size(); ++b) CHECK((means[a] - means[b]).norm() < 0.03);
  const double want_sd[3] = {0.05, 0.08, 0.12};
  for (int a = 0; a < 3; ++a) {
    const auto& r = rf[static_cast<std::size_t>(a)];
    double m = 0, s = 0, lo = 1e9, hi = -1e9;
    for (double x : r) m += x / static_cast<double>(r.size());
    for (double x : r) {
      s += (x - m) * (x - m) / static_cast<double>(r.size());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const double c = corr(hf[static_cast<std::size_t>(a)], r);
    INFO("axis " << a << ": partner end sd " << std::sqrt(s) << ", range " << hi - lo << ", final corr " << c);
    CHECK(std::abs(std::sqrt(s) - want_sd[a]) < 0.3 * want_sd[a]);
    CHECK(hi - lo > 4 * std::sqrt(s));
    CHECK(c > 0.8);
    CHECK(c < 0.97);
  }
}

TEST_CASE("families: coupling is visible in the data (farthest points) within each family's range", "[synth][families]") {
  // Median over modes and axes of |corr| of the farthest-from-start points (what describe reports).
  const std::map<std::string, std::pair<double, double>> range = {
      {"interaction", {0.2, 0.6}}, {"handover", {0.45, 0.9}}, {"cooperation", {0.25, 0.6}},
      {"writing", {0.99, 1.0}}, {"many", {0.3, 0.8}}, {"handover_region", {0.85, 0.95}}};
  for (const std::string& name : mf::synth::family_names()) {
    const std::vector<double> c = mf::apps::coupling_values(demos_of(cached(name, kBig)));
    const double med = mf::apps::percentile(c, 0.5);
    INFO(name << " median |corr| " << med);
    CHECK(med >= range.at(name).first);
    CHECK(med <= range.at(name).second);
  }
}

TEST_CASE("families: partners return to rest or end elsewhere, as documented", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    if (info.partner_copy) continue;
    double returns = 0, ok_r = 0, stays = 0, ok_s = 0;
    for (const FamilyDemo& d : cached(name, kBig)) {
      CHECK(d.truth.partner_returns == info.partner_returns[static_cast<std::size_t>(d.truth.mode)]);
      const double ratio = mf::apps::describe_demo(d.demo).end_ratio;
      if (d.truth.partner_returns) {
        returns += 1;
        ok_r += ratio < 0.3;
      } else {
        stays += 1;
        ok_s += ratio > 0.7;
      }
    }
    INFO(name << ": " << returns << " returning, " << stays << " ending elsewhere");
    if (returns > 0) CHECK(ok_r / returns >= 0.9);
    if (stays > 0) CHECK(ok_s / stays >= 0.9);
  }
  CHECK(mf::synth::family_info("interaction").partner_returns == std::vector<bool>(4, true));
  CHECK(mf::synth::family_info("handover").partner_returns == std::vector<bool>(4, false));
}

TEST_CASE("families: onsets vary, some demos are cut at the start or the end", "[synth][families]") {
  // Target fractions at rest: 1 - p(cut) (docs/synth.md); measured with describe's definition.
  const std::map<std::string, std::pair<double, double>> rest = {{"interaction", {0.40, 0.84}},
                                                                 {"handover", {0.11, 0.58}},
                                                                 {"cooperation", {1.0, 1.0}},
                                                                 {"writing", {0.75, 0.66}},
                                                                 {"many", {0.70, 0.80}},
                                                                 {"handover_region", {0.11, 0.58}}};
  for (const std::string& name : mf::synth::family_names()) {
    const auto& v = cached(name, kBig);
    const mf::apps::Description d = describe_all(v);
    INFO(name << ": at rest " << d.start_rest_fraction << " / " << d.end_rest_fraction);
    CHECK(std::abs(d.start_rest_fraction - rest.at(name).first) < 0.08);
    CHECK(std::abs(d.end_rest_fraction - rest.at(name).second) < 0.08);
    double lo = 1e9, hi = -1e9;
    for (const FamilyDemo& x : v)
      if (!x.truth.cut_start) {
        lo = std::min(lo, x.truth.human_onset);
        hi = std::max(hi, x.truth.human_onset);
      }
    CHECK(hi - lo > 0.25);
    // The slowest human of a mode takes 1.5x to 3.75x as long as the fastest (stratified f).
    std::map<int, std::pair<double, double>> span;
    for (const FamilyDemo& x : v) {
      auto& s = span.emplace(x.truth.mode, std::make_pair(1e9, 0.0)).first->second;
      s.first = std::min(s.first, x.truth.tempo);
      s.second = std::max(s.second, x.truth.tempo);
    }
    for (const auto& [m, s] : span) {
      CHECK(s.first >= 0.8);
      CHECK(s.second / s.first >= 1.4);
      CHECK(s.second / s.first <= 3.75);
    }
  }
  // A slow human has a slow partner: partner onset-to-arrival grows with the human's tempo.
  std::vector<double> f, dur;
  for (const FamilyDemo& x : cached("interaction", kBig)) {
    f.push_back(x.truth.tempo);
    dur.push_back(x.truth.partner_end - x.truth.partner_onset);
  }
  CHECK(corr(f, dur) > 0.6);
}

TEST_CASE("families: tracker jumps, dropouts and noise where the family has them", "[synth][families]") {
  const std::map<std::string, double> jumps = {
      {"interaction", 0.08}, {"handover", 0.20}, {"cooperation", 0.0}, {"writing", 0.0}, {"many", 0.10},
      {"handover_region", 0.20}};
  for (const std::string& name : mf::synth::family_names()) {
    const auto& v = cached(name, kBig);
    const mf::apps::Description d = describe_all(v);
    const double rate = mf::synth::family_info(name).rate;
    INFO(name << ": jumps " << d.jump_fraction << ", noise p50 " << d.noise_mm.p50 << " mm");
    CHECK(std::abs(d.jump_fraction - jumps.at(name)) < 0.05);
    int dropouts = 0, gaps = 0;
    for (const FamilyDemo& x : v) {
      dropouts += x.truth.dropped > 0;
      bool gap = false;
      for (std::size_t k = 1; k < x.demo.t.size(); ++k) gap = gap || x.demo.t[k] - x.demo.t[k - 1] > 1.5 / rate;
      gaps += gap;
      CHECK(gap == (x.truth.dropped > 0));
    }
    if (name != "writing") CHECK(dropouts > 0);
    CHECK(gaps == dropouts);
  }
  // Without noise, the rest before the motion is exactly constant.
  FamilyOptions q = family("cooperation", 3);
  q.noise_sd = 0;
  for (const FamilyDemo& x : mf::synth::synthesize_family(q)) {
    CHECK(x.demo.h[0] == x.demo.h[5]);
    CHECK(x.demo.r[0] == x.demo.r[5]);
  }
}

TEST_CASE("families: the partner is in a frame not registered to the human's", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    INFO(name);
    CHECK(info.frame_translation.norm() > 0.5);
    for (const FamilyDemo& x : cached(name)) {
      if (x.truth.cut_start) continue;
      // The first partner sample is the partner's rest seen from its own frame (rotated 180 degrees
      // about z and translated), not where the rest is in the human's frame.
      const Eigen::Vector3d r0 = mf::synth::to_partner_frame(info, x.truth.partner_rest);
      CHECK((x.demo.r.front() - r0).norm() < 0.02);
      CHECK((x.demo.r.front() - x.truth.partner_rest).norm() > 0.5);
    }
  }
  // Writing: the partner is the same hand, to within its tiny noise.
  const mf::synth::FamilyInfo w = mf::synth::family_info("writing");
  for (const FamilyDemo& x : cached("writing"))
    for (std::size_t k = 0; k < x.demo.t.size(); ++k)
      REQUIRE((mf::synth::to_partner_frame(w, x.demo.h[k]) - x.demo.r[k]).norm() < 0.002);
}

TEST_CASE("families: hands move like people's and stay within reach", "[synth][families]") {
  for (const std::string& name : mf::synth::family_names()) {
    const mf::synth::FamilyInfo info = mf::synth::family_info(name);
    const auto& v = cached(name, kBig);
    const mf::apps::Description d = describe_all(v);
    INFO(name << ": speed p99 " << d.speed_p99.p10 << "/" << d.speed_p99.p50 << "/" << d.speed_p99.p90);
    CHECK(d.speed_p99.p50 >= 0.3);
    CHECK(d.speed_p99.p50 <= 1.8);
    double far_h = 0, far_p = 0;
    for (const FamilyDemo& x : v) {
      if (x.truth.spikes || x.truth.offset_samples) continue;  // faults are not positions
      for (std::size_t k = 0; k < x.demo.t.size(); ++k) {
        far_h = std::max(far_h, (x.demo.h[k] - info.human_shoulder).norm());
        // back into the human frame: the 180-degree rotation about z is its own inverse
        const Eigen::Vector3d back(info.frame_translation.x() - x.demo.r[k].x(),
                                   info.frame_translation.y() - x.demo.r[k].y(),
                                   info.frame_translation.z() + x.demo.r[k].z());
        far_p = std::max(far_p, (back - info.partner_shoulder).norm());
      }
    }
    INFO("farthest human sample from the shoulder " << far_h << " m, partner " << far_p << " m");
    CHECK(far_h < 1.1);
    CHECK(far_p < 1.1);
  }
}

TEST_CASE("families: describe figures resemble the recorded sets they stand for", "[synth][families][describe]") {
  struct Want {
    double dur_p50, speed_p50, extent_p50, ratio_p50;
  };
  // recorded-motion.md medians; each family within a factor of 1.5 (ratios: on the same side of 0.5).
  const std::map<std::string, Want> want = {{"interaction", {8.89, 1.29, 0.875, 0.048}},
                                            {"handover", {2.17, 1.56, 0.277, 0.968}},
                                            {"handover_region", {2.17, 1.56, 0.277, 0.968}},
                                            {"cooperation", {13.0, 0.768, 0.885, 0.058}},
                                            {"writing", {4.73, 0.37, 0.586, 0.694}}};
  for (const auto& [name, w] : want) {
    const mf::apps::Description d = describe_all(cached(name));
    INFO(name);
    auto near = [](double got, double ref) { return got > ref / 1.5 && got < ref * 1.5; };
    CHECK(near(d.duration.p50, w.dur_p50));
    CHECK(near(d.speed_p99.p50, w.speed_p50));
    CHECK(near(d.extent.p50, w.extent_p50));
    CHECK((d.end_ratio.p50 < 0.5) == (w.ratio_p50 < 0.5));
  }
}

TEST_CASE("families: diagnostics", "[.diag]") {
  for (const std::string& name : mf::synth::family_names()) {
    const auto& v = cached(name, 200);
    double cut0 = 0, rest0 = 0, rest0_uncut = 0, uncut = 0, cut1 = 0, rest1_uncut = 0, uncut1 = 0;
    for (const FamilyDemo& d : v) {
      const mf::apps::DemoFigures f = mf::apps::describe_demo(d.demo);
      cut0 += d.truth.cut_start;
      rest0 += f.start_rest;
      if (!d.truth.cut_start) {
        uncut += 1;
        rest0_uncut += f.start_rest;
      }
      cut1 += d.truth.cut_end;
      if (!d.truth.cut_end) {
        uncut1 += 1;
        rest1_uncut += f.end_rest;
      }
    }
    const double n = static_cast<double>(v.size());
    std::printf("%-12s cut0 %.2f rest0 %.2f rest0|uncut %.2f  cut1 %.2f rest1|uncut %.2f\n", name.c_str(), cut0 / n,
                rest0 / n, rest0_uncut / std::max(1.0, uncut), cut1 / n, rest1_uncut / std::max(1.0, uncut1));
  }
}
