// Targets outside the demonstrations (the paper's green and red cylinders): how far each test
// demo's partner end point lies outside the convex hull of the training demos' partner end points,
// and the RMS of the default and of MIP against that distance (hull.csv, its table in summary.txt).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

#include "common/atomic_file.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"

namespace mf::apps::eval_detail {

// Wolfe's minimum-norm-point algorithm (Math. Programming 11, 1976) on the points shifted by x:
// the distance from x to the convex hull of pts. Exact up to the tolerance; O(n) per major
// iteration plus a solve over the active set (at most 4 points in 3-D, plus degenerate extras).
double hull_distance(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& x) {
  if (pts.empty()) return std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector3d> q;
  double scale = 0;
  for (const auto& p : pts) {
    q.push_back(p - x);
    scale = std::max(scale, q.back().squaredNorm());
  }
  const double tol = 1e-12 * std::max(scale, 1e-300);
  std::size_t first = 0;
  for (std::size_t i = 1; i < q.size(); ++i)
    if (q[i].squaredNorm() < q[first].squaredNorm()) first = i;
  std::vector<std::size_t> S = {first};
  std::vector<double> lam = {1.0};
  Eigen::Vector3d w = q[first];
  for (int major = 0; major < 1000; ++major) {
    std::size_t j = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < q.size(); ++i)
      if (q[i].dot(w) < best) {
        best = q[i].dot(w);
        j = i;
      }
    if (w.squaredNorm() - best <= tol || std::find(S.begin(), S.end(), j) != S.end()) break;
    S.push_back(j);
    lam.push_back(0.0);
    for (int minor = 0; minor < 100; ++minor) {
      // The affine minimiser of the active set: [Q^T Q 1; 1^T 0] [a; mu] = [0; 1].
      const auto m = static_cast<Eigen::Index>(S.size());
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + 1, m + 1);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(m + 1);
      for (Eigen::Index a = 0; a < m; ++a) {
        for (Eigen::Index c = 0; c < m; ++c) A(a, c) = q[S[static_cast<std::size_t>(a)]].dot(q[S[static_cast<std::size_t>(c)]]);
        A(a, m) = A(m, a) = 1.0;
      }
      b(m) = 1.0;
      const Eigen::VectorXd sol = A.completeOrthogonalDecomposition().solve(b);
      bool interior = true;
      for (Eigen::Index a = 0; a < m; ++a) interior = interior && sol(a) > 1e-12;
      if (interior) {
        for (Eigen::Index a = 0; a < m; ++a) lam[static_cast<std::size_t>(a)] = sol(a);
        break;
      }
      double theta = 1.0;
      for (Eigen::Index a = 0; a < m; ++a) {
        const double la = lam[static_cast<std::size_t>(a)];
        if (sol(a) <= 1e-12 && la - sol(a) > 0) theta = std::min(theta, la / (la - sol(a)));
      }
      std::vector<std::size_t> S2;
      std::vector<double> l2;
      for (Eigen::Index a = 0; a < m; ++a) {
        const double v = theta * sol(a) + (1 - theta) * lam[static_cast<std::size_t>(a)];
        if (v > 1e-12) {
          S2.push_back(S[static_cast<std::size_t>(a)]);
          l2.push_back(v);
        }
      }
      S = S2;
      lam = l2;
      if (S.empty()) break;
    }
    double sum = 0;
    w.setZero();
    for (std::size_t a = 0; a < S.size(); ++a) {
      w += lam[a] * q[S[a]];
      sum += lam[a];
    }
    if (sum > 0) w /= sum;
  }
  const double d = w.norm();
  return d * d <= 1e-10 * std::max(scale, 1e-300) ? 0.0 : d;
}

namespace {

// Least-squares slope of y on x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / static_cast<double>(x.size());
    my += y[i] / static_cast<double>(x.size());
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

}  // namespace

void run_hull_experiment(std::ostringstream& table, const EvalOptions& opt, const DemoSet& train, const DemoSet& test,
                         TestResults& res) {
  std::vector<Eigen::Vector3d> ends;
  for (const Demo& d : train.demos)
    if (!d.r.empty()) ends.push_back(d.r.back());
  if (ends.empty()) return;
  const std::size_t n = test.demos.size();
  std::vector<double> outside(n), nearest(n);
  AtomicTextFile csv(opt.out + "/hull.csv");
  csv << "demo,label,outside,nearest\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d e = test.demos[i].r.back();
    outside[i] = hull_distance(ends, e);
    nearest[i] = std::numeric_limits<double>::infinity();
    for (const auto& p : ends) nearest[i] = std::min(nearest[i], (p - e).norm());
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%.6f,%.6f\n", csv_field(test.demos[i].id).c_str(),
                  csv_field(test.demos[i].label).c_str(), outside[i], nearest[i]);
    csv << line;
  }
  csv.commit();
  // Bins: inside; outside up to the median outside distance; beyond it.
  std::vector<double> out_d;
  for (double d : outside)
    if (d > 0) out_d.push_back(d);
  std::sort(out_d.begin(), out_d.end());
  const double med = out_d.empty() ? 0.0 : out_d[(out_d.size() - 1) / 2];
  auto bin = [&](double d) { return d <= 0 ? 0 : d <= med ? 1 : 2; };
  std::vector<double> near_out;
  for (std::size_t i = 0; i < n; ++i)
    if (outside[i] > 0) near_out.push_back(nearest[i]);
  std::sort(near_out.begin(), near_out.end());
  auto pct = [](const std::vector<double>& v, double p) {
    if (v.empty()) return 0.0;
    const double pos = p * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  char line[512];
  table << "\nTargets outside the demonstrations: " << out_d.size() << " of " << n
        << " test partner end points lie outside the convex hull of the " << ends.size() << " training end points";
  if (!out_d.empty()) {
    std::snprintf(line, sizeof line,
                  " (distance to the hull p50 %.4f, max %.4f; to the nearest training end point p50 %.4f, p90 %.4f, max %.4f)",
                  pct(out_d, 0.5), out_d.back(), pct(near_out, 0.5), pct(near_out, 0.9), near_out.back());
    table << line;
  }
  table << "\nRMS by the test end point's distance outside the training hull (hull.csv), mean over the demos of a bin:\n";
  std::snprintf(line, sizeof line, "%-40s %4s", "bin (distance outside)", "n");
  table << line;
  const std::vector<double> rs = {opt.ratios[opt.ratios.size() / 2], opt.ratios.back()};
  for (int proto : {1, 2})
    for (double r : rs)
      for (const char* m : {"iaal", "mip"}) {
        std::snprintf(line, sizeof line, "  %-5s P%d r=%.1f", m, proto, r);
        table << line;
      }
  table << "\n";
    for (int b = 0; b < 3; ++b) {
    int cnt = 0;
    double lo = 1e300, hi = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (bin(outside[i]) == b) {
        ++cnt;
        lo = std::min(lo, outside[i]);
        hi = std::max(hi, outside[i]);
      }
    if (cnt == 0) continue;
    std::string label = "inside";
    if (b > 0) label = (b == 1 ? "outside, to the median " : "outside, beyond it ") + fmt("(%.4f-", lo) + fmt("%.4f)", hi);
    std::snprintf(line, sizeof line, "%-40s %4d", label.c_str(), cnt);
    table << line;
    for (int proto : {1, 2})
      for (double r : rs)
        for (const char* m : {"iaal", "mip"}) {
          const auto& v = res.rms[{proto, m}][r];
          double s = 0;
          for (std::size_t i = 0; i < n && i < v.size(); ++i)
            if (bin(outside[i]) == b) s += v[i];
          std::snprintf(line, sizeof line, "  %14.4f", s / cnt);
          table << line;
        }
    table << "\n";
  }
  std::snprintf(line, sizeof line, "%-45s", "slope: RMS per unit of distance outside");
  table << line;
  for (int proto : {1, 2})
    for (double r : rs)
      for (const char* m : {"iaal", "mip"}) {
        const auto& v = res.rms[{proto, m}][r];
        std::snprintf(line, sizeof line, "  %14.3f", v.size() == n ? slope(outside, v) : 0.0);
        table << line;
      }
  table << "\n";
}

}  // namespace mf::apps::eval_detail
