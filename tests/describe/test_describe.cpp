// The figures of `motionflow describe` (apps/datatools/describe.*) on demos whose answers are known.
#include <catch2/catch.hpp>

#include <cmath>

#include "datatools/describe.hpp"

using mf::apps::Demo;

namespace {

// A demo at `rate` Hz: rest for `rest0` s at the origin, then 1 m/s along x for `move` s, then rest
// for `rest1` s; the partner (if any) is f(hand).
Demo straight(double rate, double rest0, double move, double rest1, bool partner = true) {
  Demo d;
  d.id = "d";
  d.label = "a";
  const int n = static_cast<int>(std::lround((rest0 + move + rest1) * rate)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / rate;
    const double x = std::min(std::max(t - rest0, 0.0), move);
    d.t.push_back(t);
    d.h.emplace_back(x, 0, 0);
    if (partner) d.r.emplace_back(1.0 - x, 0.5, 0.2);
  }
  return d;
}

}  // namespace

TEST_CASE("describe: percentiles interpolate linearly between order statistics", "[describe]") {
  CHECK(mf::apps::percentile({3, 1, 2, 4, 5}, 0.5) == Approx(3));
  CHECK(mf::apps::percentile({1, 2, 3, 4, 5}, 0.1) == Approx(1.4));
  CHECK(mf::apps::percentile({1, 2}, 0.9) == Approx(1.9));
  CHECK(mf::apps::percentile({7}, 0.9) == 7);
  CHECK(mf::apps::percentile({}, 0.5) == 0);
}

TEST_CASE("describe: one demo's figures", "[describe]") {
  const Demo d = straight(10, 1.0, 1.0, 1.0);
  const mf::apps::DemoFigures f = mf::apps::describe_demo(d);
  CHECK(f.samples == 31);
  CHECK(f.duration == Approx(3.0));
  CHECK(f.rate == Approx(10.0));
  CHECK(f.speed_p99 == Approx(1.0));
  CHECK_FALSE(f.jump);
  CHECK(f.start_rest);
  CHECK(f.end_rest);
  CHECK(f.extent == Approx(1.0));        // the partner moves 1 m from its start ...
  CHECK(f.end_ratio == Approx(1.0));     // ... and ends there
  CHECK(f.noise_mm > 1.0);               // the corners where motion starts and stops leave a residual ...
  CHECK(mf::apps::describe_demo(straight(10, 0, 3, 0)).noise_mm < 1e-9);  // ... a line at constant speed none
  // Cut at both ends: moving in the first and last 0.3 s.
  const mf::apps::DemoFigures g = mf::apps::describe_demo(straight(10, 0.0, 2.0, 0.0));
  CHECK_FALSE(g.start_rest);
  CHECK_FALSE(g.end_rest);
  // A 20 cm single-sample spike at 10 Hz: a jump of 2 m/s is not > 3 m/s; at 30 Hz it is.
  Demo s = straight(10, 1, 1, 1);
  s.h[5].y() += 0.2;
  CHECK_FALSE(mf::apps::describe_demo(s).jump);
  Demo s30 = straight(30, 0, 3, 0);
  s30.h[10].y() += 0.2;
  const mf::apps::DemoFigures j = mf::apps::describe_demo(s30);
  CHECK(j.jump);
  // Residual of a lone spike of 0.2 m: 0.8 * 0.2 at it and 0.2 * 0.2 at four neighbours.
  const double expect = 1000.0 * std::sqrt((0.16 * 0.16 + 4 * 0.04 * 0.04) / static_cast<double>(s30.t.size() - 4));
  CHECK(j.noise_mm == Approx(expect).epsilon(1e-6));
  // A partner that goes out and comes back: small end-to-start / extent.
  Demo back = straight(10, 1, 1, 1);
  back.r.back() = back.r.front() + Eigen::Vector3d(0.05, 0, 0);
  CHECK(mf::apps::describe_demo(back).end_ratio == Approx(0.05));
}

TEST_CASE("describe: set figures, coupling within a label", "[describe]") {
  mf::apps::DemoSet set;
  set.has_labels = set.has_robot = true;
  for (int i = 0; i < 6; ++i) {
    Demo d = straight(30, 0.5, 0.5 + 0.1 * i, 0.5);
    d.id = "d" + std::to_string(i);
    // partner: the same hand, mirrored and shifted (|corr| 1 on x); y and z constant (no value)
    for (std::size_t k = 0; k < d.r.size(); ++k) d.r[k] = Eigen::Vector3d(2.0 - d.h[k].x(), 0.3, 0.1);
    set.demos.push_back(d);
  }
  const mf::apps::Description s = mf::apps::describe(set);
  CHECK(s.demos == 6);
  CHECK(s.labels == 1);
  CHECK(s.rate.p50 == Approx(30));
  CHECK(s.start_rest_fraction == 1.0);
  CHECK(s.jump_fraction == 0.0);
  CHECK(s.coupling.n == 1);  // x only: y and z have no variance
  CHECK(s.coupling.p50 == Approx(1.0));
  CHECK(s.extent.p10 == Approx(0.55));  // extents 0.5 .. 1.0: position 0.1 * 5 = 0.5
  const std::string text = mf::apps::format_description(s, "t");
  CHECK(text.find("6 demos, 1 labels") != std::string::npos);
  CHECK(text.find("rate Hz 30/30/30") != std::string::npos);
  CHECK(mf::apps::format_description_csv(s).find("\ndemos,6\n") != std::string::npos);
  // Without partner columns or labels, the figures that need them are left out.
  for (Demo& d : set.demos) d.r.clear();
  set.has_robot = false;
  CHECK(mf::apps::format_description(mf::apps::describe(set), "t").find("no partner columns") != std::string::npos);
}
