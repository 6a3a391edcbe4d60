// Aggregate figures of a demonstrations CSV; definitions in describe.hpp and docs/synth.md.
#include "datatools/describe.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "common/text.hpp"

namespace mf::apps {
namespace {

std::vector<double> speeds(const Demo& d) {
  std::vector<double> v;
  for (std::size_t k = 0; k + 1 < d.t.size(); ++k) v.push_back((d.h[k + 1] - d.h[k]).norm() / (d.t[k + 1] - d.t[k]));
  return v;
}

// Median speed over the intervals within the first (from_end = false) or last 0.3 s.
bool at_rest(const Demo& d, const std::vector<double>& v, bool from_end) {
  std::vector<double> w;
  const std::size_t n = v.size();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = from_end ? n - 1 - j : j;  // interval k spans t[k] .. t[k + 1]
    const double span = from_end ? d.t.back() - d.t[k] : d.t[k + 1] - d.t.front();
    if (!w.empty() && span > kRestWindow + 1e-9) break;
    w.push_back(v[k]);
  }
  return !w.empty() && percentile(w, 0.5) < kRestSpeed;
}

std::size_t farthest(const std::vector<Eigen::Vector3d>& p) {
  std::size_t best = 0;
  double dmax = -1;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double dist = (p[k] - p.front()).norm();
    if (dist > dmax) {
      dmax = dist;
      best = k;
    }
  }
  return best;
}

std::string g3(double v) { return fmt("%.3g", v); }
std::string trio(const Spread& s) { return s.n ? g3(s.p10) + "/" + g3(s.p50) + "/" + g3(s.p90) : "n/a"; }
std::string pct(double f) { return fmt("%.0f %%", 100.0 * f); }

}  // namespace

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = p * static_cast<double>(values.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= values.size()) return values.back();
  return values[i] + (pos - static_cast<double>(i)) * (values[i + 1] - values[i]);
}

Spread spread(const std::vector<double>& values) {
  return {percentile(values, 0.1), percentile(values, 0.5), percentile(values, 0.9), values.size()};
}

double abs_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 3 || y.size() != n) return -1.0;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0) || !(syy > 0)) return -1.0;
  return std::min(1.0, std::fabs(sxy) / std::sqrt(sxx * syy));
}

DemoFigures describe_demo(const Demo& d) {
  DemoFigures f;
  const std::size_t n = d.t.size();
  f.samples = static_cast<double>(n);
  f.duration = d.duration();
  f.rate = f.duration > 0 ? static_cast<double>(n - 1) / f.duration : 0.0;
  const std::vector<double> v = speeds(d);
  f.speed_p99 = percentile(v, 0.99);
  f.jump = std::any_of(v.begin(), v.end(), [](double s) { return s > kJumpSpeed; });
  if (n >= 5) {
    double ss = 0;
    for (std::size_t k = 2; k + 2 < n; ++k) {
      const Eigen::Vector3d m = (d.h[k - 2] + d.h[k - 1] + d.h[k] + d.h[k + 1] + d.h[k + 2]) / 5.0;
      ss += (d.h[k] - m).squaredNorm();
    }
    f.noise_mm = 1000.0 * std::sqrt(ss / static_cast<double>(n - 4));
  }
  f.start_rest = at_rest(d, v, false);
  f.end_rest = at_rest(d, v, true);
  if (!d.h.empty()) f.human_far = d.h[farthest(d.h)];
  if (d.r.size() == n && n > 0) {
    f.partner_far = d.r[farthest(d.r)];
    f.extent = (f.partner_far - d.r.front()).norm();
    f.end_ratio = f.extent > 0 ? (d.r.back() - d.r.front()).norm() / f.extent : 0.0;
  }
  return f;
}

std::vector<double> coupling_values(const std::vector<Demo>& demos) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<DemoFigures>> by_label;
  for (const Demo& d : demos) {
    if (d.r.empty() || d.label.empty()) continue;
    if (!by_label.count(d.label)) order.push_back(d.label);
    by_label[d.label].push_back(describe_demo(d));
  }
  std::vector<double> out;
  for (const std::string& l : order)
    for (int a = 0; a < 3; ++a) {
      std::vector<double> x, y;
      for (const DemoFigures& f : by_label[l]) {
        x.push_back(f.human_far[a]);
        y.push_back(f.partner_far[a]);
      }
      const double c = abs_correlation(x, y);
      if (c >= 0) out.push_back(c);
    }
  return out;
}

Description describe(const DemoSet& set) {
  Description out;
  out.demos = set.demos.size();
  out.has_labels = set.has_labels;
  out.has_robot = set.has_robot;
  std::vector<double> dur, n, rate, p99, noise, ext, ratio;
  std::map<std::string, int> labels;
  double jumps = 0, r0 = 0, r1 = 0;
  for (const Demo& d : set.demos) {
    const DemoFigures f = describe_demo(d);
    if (set.has_labels) labels[d.label]++;
    dur.push_back(f.duration);
    n.push_back(f.samples);
    rate.push_back(f.rate);
    p99.push_back(f.speed_p99);
    if (f.noise_mm >= 0) noise.push_back(f.noise_mm);
    jumps += f.jump;
    r0 += f.start_rest;
    r1 += f.end_rest;
    if (set.has_robot) {
      ext.push_back(f.extent);
      ratio.push_back(f.end_ratio);
    }
  }
  const double nd = std::max<double>(1.0, static_cast<double>(out.demos));
  out.labels = labels.size();
  out.duration = spread(dur);
  out.samples = spread(n);
  out.rate = spread(rate);
  out.speed_p99 = spread(p99);
  out.noise_mm = spread(noise);
  out.extent = spread(ext);
  out.end_ratio = spread(ratio);
  out.jump_fraction = jumps / nd;
  out.start_rest_fraction = r0 / nd;
  out.end_rest_fraction = r1 / nd;
  if (set.has_labels && set.has_robot) out.coupling = spread(coupling_values(set.demos));
  return out;
}

std::string format_description(const Description& d, const std::string& title) {
  std::string s = "## " + title + "\n";
  s += "- " + std::to_string(d.demos) + " demos, " + (d.has_labels ? std::to_string(d.labels) : std::string("no")) +
       " labels; duration s (p10/p50/p90) " + trio(d.duration) + "; samples " + trio(d.samples) + "; rate Hz " +
       trio(d.rate) + "\n";
  s += "- hand speed p99 within a demo, m/s: " + trio(d.speed_p99) + "; demos with a jump > 3 m/s: " +
       pct(d.jump_fraction) + "; hand noise (residual to a 5-sample mean), mm: " + trio(d.noise_mm) + "\n";
  s += "- demos starting at rest " + pct(d.start_rest_fraction) + ", ending at rest " + pct(d.end_rest_fraction) + "\n";
  if (!d.has_robot) {
    s += "- no partner columns (rx,ry,rz): no partner figures\n";
    return s;
  }
  s += "- partner path extent m " + trio(d.extent) + "; partner end-to-start distance / extent " + trio(d.end_ratio) +
       " (small = returns to rest; extent = largest distance from the partner's first point)\n";
  if (!d.has_labels)
    s += "- no labels: no within-mode coupling\n";
  else
    s += "- within a mode, |corr| of the human's and partner's farthest points per axis: " + trio(d.coupling) +
         " (p10/p50/p90 over " + std::to_string(d.coupling.n) + " modes x axes)\n";
  return s;
}

std::string format_description_csv(const Description& d) {
  std::string s = "figure,value\n";
  auto row = [&s](const std::string& k, double v) { s += k + "," + fmt("%.6g", v) + "\n"; };
  auto trio_rows = [&](const std::string& k, const Spread& sp) {
    if (!sp.n) return;
    row(k + "_p10", sp.p10);
    row(k + "_p50", sp.p50);
    row(k + "_p90", sp.p90);
  };
  row("demos", static_cast<double>(d.demos));
  row("labels", static_cast<double>(d.labels));
  trio_rows("duration_s", d.duration);
  trio_rows("samples", d.samples);
  trio_rows("rate_hz", d.rate);
  trio_rows("hand_speed_p99_m_s", d.speed_p99);
  row("jump_fraction", d.jump_fraction);
  trio_rows("hand_noise_mm", d.noise_mm);
  row("start_rest_fraction", d.start_rest_fraction);
  row("end_rest_fraction", d.end_rest_fraction);
  trio_rows("partner_extent_m", d.extent);
  trio_rows("partner_end_to_start_over_extent", d.end_ratio);
  trio_rows("coupling_abs_corr", d.coupling);
  if (d.coupling.n) row("coupling_values", static_cast<double>(d.coupling.n));
  return s;
}

}  // namespace mf::apps
