// The intention-switch experiment: test demos stitched into one hand trajectory whose intention
// changes, streamed through the recogniser with a replan every replan_period
// (intention_switch.csv, its table lines and its plot).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"
#include "eval/iaal.hpp"

namespace mf::apps::eval_detail {

namespace {

// The human's motion in a demo: the first and last sample whose speed (over the surrounding
// 0.2 s, so tracker noise does not count) is at least `speed`; the whole demo if none is.
struct MotionBounds {
  std::size_t onset = 0, end = 0;
};

MotionBounds motion_bounds(const Demo& d, double speed) {
  MotionBounds mb{0, d.t.size() - 1};
  bool found = false;
  std::size_t j = 0;
  for (std::size_t i = 0; i < d.t.size(); ++i) {
    while (j + 1 < d.t.size() && d.t[j] < d.t[i] + 0.2) ++j;
    const double span = d.t[j] - d.t[i];
    if (!(span > 0) || (d.h[j] - d.h[i]).norm() / span < speed) continue;
    if (!found) mb.onset = i;
    mb.end = j;
    found = true;
  }
  if (!found || mb.end <= mb.onset) return MotionBounds{0, d.t.size() - 1};
  return mb;
}

constexpr double kTransition = 0.5;  // s, the hand's move between two intentions (switch experiment)

// Each test demo's intention: its label when the test file has labels, otherwise the cluster the
// recogniser gives the whole demo (so any data, labelled or not, gets the experiment).
std::vector<std::string> demo_intentions(const DemoSet& test, Iaal& iaal) {
  std::vector<std::string> mode(test.demos.size());
  for (std::size_t i = 0; i < test.demos.size(); ++i) {
    if (test.has_labels) {
      mode[i] = test.demos[i].label;
      continue;
    }
    iaal.reset();
    for (std::size_t k = 0; k < test.demos[i].t.size(); ++k) iaal.push(test.demos[i].t[k], test.demos[i].h[k]);
    mode[i] = "cluster " + std::to_string(iaal.recognizer().most_likely());
  }
  return mode;
}

// The cases: sequences of test demos (indices) whose intentions follow one another.
std::vector<std::vector<std::size_t>> switch_cases(const std::vector<std::string>& mode) {
  std::map<std::string, std::size_t> first_of;
  for (std::size_t i = 0; i < mode.size(); ++i)
    if (!first_of.count(mode[i])) first_of[mode[i]] = i;
  std::vector<std::vector<std::size_t>> cases;
  auto has = [&](const char* l) { return first_of.count(l) > 0; };
  if (has("left_swipe") && has("center_handover"))
    cases.push_back({first_of["left_swipe"], first_of["center_handover"]});
  if (has("center_handover") && has("right_handover"))
    cases.push_back({first_of["center_handover"], first_of["right_handover"], first_of["center_handover"]});
  if (cases.empty() && first_of.size() >= 2) {
    // Other data: for each intention in order of first appearance, its first demo, then the
    // first demo of the next intention (the last one's is followed by the first one's).
    std::vector<std::size_t> firsts;
    for (std::size_t i = 0; i < mode.size(); ++i)
      if (first_of[mode[i]] == i) firsts.push_back(i);
    for (std::size_t a = 0; a < firsts.size(); ++a) cases.push_back({firsts[a], firsts[(a + 1) % firsts.size()]});
  }
  return cases;
}

// One case as one hand trajectory: times, positions, segment of every sample, switch times.
struct Stitched {
  std::vector<double> T;
  std::vector<Eigen::Vector3d> H;
  std::vector<int> seg;
  std::vector<double> switch_time;
};

// Segment s: from its demo's motion onset (s > 0; the first one from its start) to the
// middle of its motion (s < last; the last one to its end): the human starts one
// intention and changes their mind halfway. Between two segments the hand moves from where
// it is to where the next motion starts, in kTransition s (minimum jerk), so the new motion
// is seen as it was recorded; the switch is at the start of the new motion. Times continue
// at the demo's own spacing. The hand then rests at the new target for one replanning period.
Stitched stitch_case(const DemoSet& test, const std::vector<std::size_t>& idx, double onset_speed, double replan_period) {
  Stitched st;
  std::vector<double>& T = st.T;
  std::vector<Eigen::Vector3d>& H = st.H;
  std::vector<int>& seg = st.seg;
  for (std::size_t s = 0; s < idx.size(); ++s) {
    const Demo& d = test.demos[idx[s]];
    const MotionBounds mb = motion_bounds(d, onset_speed);
    const std::size_t a = s == 0 ? 0 : mb.onset;
    std::size_t b = d.t.size();
    if (s + 1 < idx.size()) {
      const double mid = 0.5 * (d.t[mb.onset] + d.t[mb.end]);
      b = a + 1;
      while (b < d.t.size() && d.t[b] <= mid) ++b;
    }
    const double step = d.t.size() > 1 ? d.t[1] - d.t[0] : 0.1;
    if (!T.empty()) {  // the transition (counted in the previous segment)
      const Eigen::Vector3d from = H.back(), to = d.h[a];
      const int n = std::max(1, static_cast<int>(std::lround(kTransition / step)));
      const int sg = seg.back();
      const double t_last = T.back();
      for (int k = 1; k <= n; ++k) {
        const double u = static_cast<double>(k) / n, w = u * u * u * (10 - 15 * u + 6 * u * u);
        T.push_back(t_last + k * step);
        H.push_back(from + w * (to - from));
        seg.push_back(sg);
      }
      st.switch_time.push_back(T.back());
    }
    const double t_shift = T.empty() ? -d.t[a] : T.back() + step - d.t[a];
    for (std::size_t k = a; k < b; ++k) {
      T.push_back(d.t[k] + t_shift);
      H.push_back(d.h[k]);
      seg.push_back(static_cast<int>(s));
    }
  }
  const double dt = T.size() > 1 ? T[1] - T[0] : 0.1;
  const Eigen::Vector3d last = H.back();
  const int sg = seg.back();
  const double t_last = T.back();
  const int extra = static_cast<int>(std::floor(replan_period / dt + 1e-9));
  for (int k = 1; k <= extra; ++k) {
    T.push_back(t_last + k * dt);
    H.push_back(last);
    seg.push_back(sg);
  }
  return st;
}

// Streams case c through the recogniser (a row of intention_switch.csv per sample); returns the
// case's result line and adds each switch's delay (< 0: never) and held share.
std::string replay_case(std::size_t c, const std::vector<std::size_t>& idx, const Stitched& st,
                        const std::vector<std::string>& mode, bool labels, const EvalOptions& opt, Iaal& iaal,
                        std::ostream& sc, std::vector<double>& delays, std::vector<double>& held) {
  const auto& model = iaal.model();
  auto mode_of_belief = [&](int ml) -> std::string {
    return labels ? std::string(model.cluster_label(ml)) : "cluster " + std::to_string(ml);
  };
  const std::vector<double>& T = st.T;
  const std::vector<double>& switch_time = st.switch_time;
  char line[512];
  iaal.reset();
  double next_replan = T.front();
  std::string label_at_replan;
  std::vector<double> detect(switch_time.size(), -1.0), detect_replan(switch_time.size(), -1.0);
  std::vector<int> after(switch_time.size(), 0), right(switch_time.size(), 0);
  for (std::size_t k = 0; k < T.size(); ++k) {
    iaal.push(T[k], st.H[k]);
    const auto& rec = iaal.recognizer();
    const int ml = rec.most_likely();
    const std::string cl = mode_of_belief(ml);
    bool replan = false;
    if (T[k] >= next_replan) {
      replan = true;
      label_at_replan = cl;
      next_replan += opt.replan_period;
    }
    const int s = st.seg[k];
    const std::string& want = mode[idx[static_cast<std::size_t>(s)]];
    if (s > 0) {
      const std::size_t w = static_cast<std::size_t>(s - 1);
      if (detect[w] < 0 && cl == want) detect[w] = T[k] - switch_time[w];
      if (detect_replan[w] < 0 && replan && cl == want) detect_replan[w] = T[k] - switch_time[w];
      if (detect[w] >= 0) {
        ++after[w];
        right[w] += cl == want;
      }
    }
    std::snprintf(line, sizeof line, "%zu,%.4f,%d,%s,%d,%s,%.6f,%d", c, T[k] - T.front(), s, csv_field(want).c_str(), ml,
                  csv_field(cl).c_str(),
                  static_cast<double>(rec.confidence()), replan ? 1 : 0);
    sc << line;
    for (int q = 0; q < model.num_clusters; ++q) sc << "," << fmt("%.6f", rec.descriptor()[q]);
    sc << "\n";
  }
  std::string desc;
  for (std::size_t s = 0; s < idx.size(); ++s) desc += (s ? " -> " : "") + mode[idx[s]];
  std::string res = "  case " + std::to_string(c) + " (" + desc + "):";
  for (std::size_t w = 0; w < switch_time.size(); ++w) {
    res += " switch " + std::to_string(w + 1) + " at " + fmt("%.1f", switch_time[w] - T.front()) + " s: recognised after ";
    res += detect[w] >= 0 ? fmt("%.1f s", detect[w]) : std::string("never");
    res += ", first replan with it after ";
    res += detect_replan[w] >= 0 ? fmt("%.1f s", detect_replan[w]) : std::string("never");
    if (detect[w] >= 0) {
      const double share = static_cast<double>(right[w]) / static_cast<double>(after[w]);
      res += ", held " + fmt("%.0f %%", 100 * share) + " of the rest";
      held.push_back(share);
    }
    res += ";";
    delays.push_back(detect[w]);
  }
  return res;
}

}  // namespace

// intention_switch.csv and its table lines; returns the number of cases.
int run_intention_switch(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, Iaal& iaal,
                         EvalSummary& sum) {
  const auto& model = iaal.model();
  const std::vector<std::string> mode = demo_intentions(test, iaal);
  const std::vector<std::vector<std::size_t>> cases = switch_cases(mode);
  const double onset_speed = model.rest_gate > 0 ? static_cast<double>(model.rest_gate) : static_cast<double>(model.dcos_eps);
  std::vector<double> delays;  // every switch's delay (s); < 0: never
  std::vector<double> held;    // every followed switch's share of the rest of its segment with the new belief
  AtomicTextFile sc(opt.out + "/intention_switch.csv");
  sc << "case,t,segment,segment_label,most_likely,cluster_label,confidence,replan";
  for (int k = 0; k < model.num_clusters; ++k) sc << ",p" << k;
  sc << "\n";
  if (cases.empty())
    table << "\nIntention switch: skipped (the test demos show only one intention)\n";
  else
    table << "\nIntention switch (stitched test demos, replanning every " << fmt("%.1f", opt.replan_period)
          << " s of trajectory time):\n";
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const Stitched st = stitch_case(test, cases[c], onset_speed, opt.replan_period);
    const std::string res = replay_case(c, cases[c], st, mode, test.has_labels, opt, iaal, sc, delays, held);
    sum.switch_lines.push_back(res);
    table << res << "\n";
  }
  sc.commit();
  if (!delays.empty()) {
    std::vector<double> seen;
    for (double d : delays)
      if (d >= 0) seen.push_back(d);
    const Stats ds = stats(seen), hs = stats(held);
    char line[512];
    std::snprintf(line, sizeof line,
                  "  switches followed: %zu of %zu; delay median %.1f s, max %.1f s; the new belief held for %.0f %% of the "
                  "rest of its segment (median)\n",
                  seen.size(), delays.size(), ds.median, seen.empty() ? 0.0 : *std::max_element(seen.begin(), seen.end()),
                  100 * hs.median);
    table << line;
    sum.switch_followed = static_cast<int>(seen.size());
    sum.switch_total = static_cast<int>(delays.size());
    sum.switch_delay_median = ds.median;
    sum.switch_delay_max = seen.empty() ? 0.0 : *std::max_element(seen.begin(), seen.end());
  }
  return static_cast<int>(cases.size());
}

void plot_intention_switch(const EvalOptions& opt, const Model<Iaal::Cfg>& model, int switch_cases) {
  const std::string& o = opt.out;
  AtomicTextFile gp(o + "/intention_switch.gp");
  gp << "set terminal pngcairo size 1100," << 350 * switch_cases << " noenhanced\nset output '" << o
     << "/intention_switch.png'\nset datafile separator ','\nset multiplot layout " << switch_cases << ",1\n";
  for (int c = 0; c < switch_cases; ++c) {
    gp << "set title 'Intention switch case " << c << ": cluster probabilities over trajectory time (x: replans)'\n"
       << "set xlabel 't (s)'\nset ylabel 'p'\nset yrange [0:1.05]\nset grid\nplot ";
    for (int k = 0; k < model.num_clusters; ++k)
      gp << (k ? ", " : "") << "'" << o << "/intention_switch.csv' u ($1==" << c << "?$2:1/0):" << 9 + k << " w l lw 2 t 'p"
         << k << " " << model.cluster_label(k) << "'";
    gp << ", '' u (($1==" << c << ")&&($8==1)?$2:1/0):(1.02) w p pt 2 ps 2 t 'replan'\n";
  }
  gp << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/intention_switch.gp", opt);
}

}  // namespace mf::apps::eval_detail
