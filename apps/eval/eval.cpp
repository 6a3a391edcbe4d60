#include "eval/eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "eval/iaal.hpp"
#include "mip/mip.hpp"
#include "motionflow/gp.hpp"
#include "robots/robots.hpp"
#include "train/model_writer.hpp"
#include "train/trainer.hpp"

namespace mf::apps {

namespace {

struct Stats {
  double mean = 0, stddev = 0, median = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double q = 0;
  for (double x : v) q += (x - s.mean) * (x - s.mean);
  s.stddev = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : 0.0;
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}


// The observed prefix of a demo for ratio r: samples with t - t0 <= r * duration (at least one),
// the same definition for every method (mip::observe_prefix).
struct Prefix {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> h;
};
Prefix prefix_of(const Demo& d, double r) {
  const mip::Observation o = mip::observe_prefix(d, r);
  return Prefix{o.t, o.h};
}

std::uint64_t seed_for(std::uint64_t base, std::size_t demo, double ratio) {
  return base * 1000003ull + demo * 101ull + static_cast<std::uint64_t>(std::lround(ratio * 100));
}

// Arc-length midpoint of a path (rows).
Eigen::Vector3d arc_midpoint(const Eigen::MatrixXd& p) {
  std::vector<double> s(static_cast<std::size_t>(p.rows()), 0.0);
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    s[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(i - 1)] + (p.row(i) - p.row(i - 1)).norm();
  const double half = 0.5 * s.back();
  for (Eigen::Index i = 1; i < p.rows(); ++i)
    if (s[static_cast<std::size_t>(i)] >= half) {
      const double seg = s[static_cast<std::size_t>(i)] - s[static_cast<std::size_t>(i - 1)];
      const double f = seg > 0 ? (half - s[static_cast<std::size_t>(i - 1)]) / seg : 0.0;
      return ((1 - f) * p.row(i - 1) + f * p.row(i)).transpose();
    }
  return p.row(p.rows() - 1).transpose();
}

// A path whose rows are evenly spaced over [start, start + span] at n times evenly spaced over
// [from, to]: linear between its rows, held at its first row before and at its last after.
Eigen::MatrixXd resample_in_time(const Eigen::MatrixXd& path, double start, double span, double from, double to, int n) {
  Eigen::MatrixXd out(n, 3);
  const Eigen::Index m = path.rows();
  for (int k = 0; k < n; ++k) {
    const double tq = from + (to - from) * k / (n - 1.0);
    const double pos = span > 0 ? (tq - start) / span * static_cast<double>(m - 1) : static_cast<double>(m - 1);
    if (!(pos > 0)) {
      out.row(k) = path.row(0);
    } else if (pos >= static_cast<double>(m - 1)) {
      out.row(k) = path.row(m - 1);
    } else {
      const auto lo = static_cast<Eigen::Index>(std::floor(pos));
      const double f = pos - static_cast<double>(lo);
      out.row(k) = (1 - f) * path.row(lo) + f * path.row(lo + 1);
    }
  }
  return out;
}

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

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void run_gnuplot(const std::string& script_path, const EvalOptions& opt) {
  // gnuplot opens the PNG itself (following links): refuse what write_file_atomic would refuse.
  if (const std::string err = output_target_error(script_path.substr(0, script_path.size() - 3) + ".png"); !err.empty())
    throw std::runtime_error(err);
  const std::string cmd = "gnuplot '" + script_path + "' 2>&1";
  if (std::system(cmd.c_str()) != 0 && opt.log) opt.log("warning: gnuplot failed on " + script_path);
}

void say(const EvalOptions& opt, const std::string& s) {
  if (opt.log) opt.log(s);
}

// ---- model (trained here, or loaded) ----------------------------------------------------------

std::vector<unsigned char> model_bytes(const EvalOptions& opt, const DemoSet& train) {
  const Capacities caps = preset_capacities("sbc");
  std::vector<unsigned char> bytes;
  if (!opt.model.empty()) {
    bytes = read_file(opt.model);
    say(opt, "model: " + opt.model);
    return bytes;
  }
  TrainOptions to;
  to.clusters = opt.clusters;
  to.arm = opt.arm;
  to.seed = opt.seed;
  to.robot = bundled_robot(opt.arm);
  to.log = [&](const std::string& s) { say(opt, "  train: " + s); };
  const TrainResult tr = train_model(train, to, caps);
  if (train.has_labels)
    say(opt, "  train: clusters vs labels: ARI " + fmt("%.3f", tr.report.ari) + ", purity " + fmt("%.3f", tr.report.purity));
  bytes = serialize_model(tr.model, caps, 8);
  write_file(opt.out + "/model.mfm", bytes);
  return bytes;
}

// ---- MIP, tuned on the training data only -----------------------------------------------------

mip::Model train_mip(const EvalOptions& opt, const DemoSet& train) {
  mip::MipOptions mo;
  mo.n_components = std::max(1, std::min(opt.clusters, static_cast<int>(train.demos.size()) / 2));
  mo.seed = opt.seed;
  if (opt.mip_tune) {
    mip::TuneGrid grid;
    grid.folds = opt.mip_folds;
    say(opt, "MIP: tuning basis count, ridge, observation noise and GMM regularisation by " + std::to_string(grid.folds) +
                 "-fold cross-validation on the training demos");
    const mip::TuneResult tr = mip::tune(train.demos, mo, grid);
    mo = tr.best;
    say(opt, "MIP: chose B = " + std::to_string(mo.n_basis) + ", ridge " + fmt("%.3g", mo.ridge) + ", observation noise " +
                 fmt("%.3g", mo.obs_noise) + ", GMM reg " + fmt("%.3g", mo.gmm_reg) + " (CV RMS " + fmt("%.4f", tr.best_rms) +
                 ", " + fmt("%.1f", tr.seconds) + " s)");
  }
  return mip::train(train.demos, mo);
}

// ---- RMS and recognition per test demo and ratio, in both protocols ---------------------------
// Protocol 1 (the paper's): every method is told the test demo's duration and predicts the
// whole partner trajectory; RMS over T phases of it. Protocol 2 (the controller's): no method
// is told the duration; each predicts the rest of the partner's motion from the newest observed
// sample; RMS over T times of the true remaining motion (a prediction held at its end when it
// is shorter, and at its start before it begins).

// The default with one of its choices undone at a time (the ablation table).
std::vector<IaalVariant> ablation_variants() {
  auto with = [](const char* name, auto&& change) {
    IaalVariant a = IaalVariant::ours();
    a.name = name;
    change(a);
    return a;
  };
  std::vector<IaalVariant> ablations;
  ablations.push_back(with("ours+no_conditioning", [](IaalVariant& a) { a.no_conditioning = true; }));
  ablations.push_back(with("ours+paper_prior", [](IaalVariant& a) { a.prior = PriorMean::kPaper; }));
  ablations.push_back(with("ours+paper_weights", [](IaalVariant& a) {
    a.prior = PriorMean::kDemo;
    a.paper_demo_weights = true;
  }));
  ablations.push_back(with("ours+paper_tau", [](IaalVariant& a) { a.temperature = Temperature::kFixed; }));
  ablations.push_back(with("ours+full_window", [](IaalVariant& a) { a.full_window = true; }));
  ablations.push_back(with("ours+no_rest_gate", [](IaalVariant& a) { a.no_rest_gate = true; }));
  return ablations;
}

// Mean robot target path (NT normalised times) per training label (`label_mean_oracle`).
std::map<std::string, Eigen::MatrixXd> label_mean_paths(const DemoSet& train, int NT) {
  std::map<std::string, Eigen::MatrixXd> label_mean;
  std::map<std::string, int> count;
  for (const Demo& d : train.demos)
    if (!d.label.empty() && !d.r.empty()) {
      auto it = label_mean.try_emplace(d.label, Eigen::MatrixXd::Zero(NT, 3)).first;
      it->second += robot_target(d, NT);
      ++count[d.label];
    }
  for (auto& [label, mean] : label_mean) mean /= static_cast<double>(count[label]);
  return label_mean;
}

// rms[{protocol, method}][ratio] -> per-demo values; protocol 1 or 2.
using RmsTable = std::map<std::pair<int, std::string>, std::map<double, std::vector<double>>>;

struct TestResults {
  RmsTable rms;
  std::map<std::pair<std::string, double>, int> correct_by;  // per variant (ablation table)
  std::vector<double> plan_ms;
  std::map<std::size_t, std::map<std::string, Eigen::MatrixXd>> kept;  // paths at the plot ratio
};

// One test demo at one observation ratio: what every method sees and is scored against.
struct Trial {
  std::size_t index = 0;  // of the test demo
  const Demo* d = nullptr;
  double r = 0;
  Prefix px;
  std::uint64_t seed = 0;
  double now = 0;          // s from the first to the newest observed sample
  Eigen::MatrixXd target;  // the whole robot trajectory (protocol 1)
  Eigen::MatrixXd rest;    // the true remaining motion (protocol 2)
};

// What the scoring of every trial shares: the methods, the output files, the results.
struct Scoring {
  const EvalOptions& opt;
  Iaal& iaal;
  const mip::Model& mipm;
  int NT;
  double plot_ratio;
  std::vector<double> phases;
  std::vector<IaalVariant> variants, ablations;
  // Diagnostics (ablation table): where the default's error comes from. `iaal_prior_mean`: the
  // plan's prior mean path before GRP sampling and reward weighting; `label_mean_oracle`: the
  // mean normalised-time robot path of the training demos with the test demo's label (a
  // recogniser that is always right and a prior without per-demo weights); `hold_start`: the
  // partner keeps its start position.
  std::map<std::string, Eigen::MatrixXd> label_mean;
  AtomicTextFile rms_csv, rec_csv, abl_csv;
  TestResults res;

  void record(std::ostream& csv, int protocol, const std::string& method, double r, const Demo& d, double e) {
    char line[512];
    std::snprintf(line, sizeof line, "%d,%s,%.2f,%s,%s,%.6f\n", protocol, method.c_str(), r, csv_field(d.id).c_str(),
                  csv_field(d.label).c_str(), e);
    csv << line;
    res.rms[{protocol, method}][r].push_back(e);
  }
};

// The diagnostics of the default's protocol-1 prediction (just made: iaal.last_plan()).
void score_diagnostics(Scoring& sc, const Trial& tr) {
  const Demo& d = *tr.d;
  const int NT = sc.NT;
  const Plan<Iaal::Cfg>& pl = sc.iaal.last_plan();
  Eigen::MatrixXd prior(NT, 3);
  for (int k = 0; k < NT; ++k)
    prior.row(k) = sc.iaal.to_data(Eigen::Vector3d(pl.prior_ee[k][0], pl.prior_ee[k][1], pl.prior_ee[k][2])).transpose();
  sc.record(sc.abl_csv, 1, "iaal_prior_mean", tr.r, d, path_rms(prior, tr.target));
  const auto it = sc.label_mean.find(d.label);
  if (it != sc.label_mean.end()) sc.record(sc.abl_csv, 1, "label_mean_oracle", tr.r, d, path_rms(it->second, tr.target));
  sc.record(sc.abl_csv, 1, "hold_start", tr.r, d, path_rms(tr.target.rowwise() - tr.target.row(0), Eigen::MatrixXd::Zero(NT, 3)));
}

// Every IAAL variant (main table) and ablation on one trial, protocols 1 and 2.
void score_iaal(Scoring& sc, const Trial& tr) {
  const Demo& d = *tr.d;
  const double r = tr.r;
  for (const auto* list : {&sc.variants, &sc.ablations})
    for (const IaalVariant& v : *list) {
      const bool main = list == &sc.variants;
      std::ostream& csv = main ? sc.rms_csv : sc.abl_csv;
      const IaalPrediction p = sc.iaal.predict(tr.px.t, tr.px.h, d.r.front(), v, tr.seed, d.duration());
      sc.record(csv, 1, v.name, r, d, path_rms(p.path, tr.target));
      if (!d.label.empty() && d.label == sc.iaal.model().cluster_label(p.cluster)) ++sc.res.correct_by[{v.name, r}];
      if (main) sc.res.plan_ms.push_back(p.plan_ms);
      if (main && r == sc.plot_ratio) sc.res.kept[tr.index][v.name] = p.path;
      if (v.name == "iaal") {
        const char* cl = sc.iaal.model().cluster_label(p.cluster);
        char line[512];
        std::snprintf(line, sizeof line, "%.2f,%s,%s,%d,%s,%.6f\n", r, csv_field(d.id).c_str(), csv_field(d.label).c_str(),
                      p.cluster, csv_field(cl).c_str(), p.confidence);
        sc.rec_csv << line;
        if (sc.opt.ablation) score_diagnostics(sc, tr);
      }
      if (main || v.name == "ours+no_conditioning") {  // protocol 2: the rest of the motion, duration unknown
        const IaalPrediction q = sc.iaal.predict(tr.px.t, tr.px.h, d.r.front(), v, tr.seed, 0.0);
        sc.record(csv, 2, v.name, r, d,
                  path_rms(resample_in_time(q.path, q.start_s, q.span_s, tr.now, d.duration(), sc.NT), tr.rest));
      }
    }
}

// MIP on one trial: protocol 1 at the NT phases, protocol 2 placed by its own MAP duration.
void score_mip(Scoring& sc, const Trial& tr) {
  const Demo& d = *tr.d;
  const int NT = sc.NT;
  mip::Observation obs = mip::observe_prefix(d, tr.r);
  const mip::Prediction mp = mip::predict(sc.mipm, obs, sc.phases);
  Eigen::MatrixXd mpath(NT, 3);
  for (int k = 0; k < NT; ++k) mpath.row(k) = mp.r[static_cast<std::size_t>(k)].transpose();
  sc.record(sc.rms_csv, 1, "mip", tr.r, d, path_rms(mpath, tr.target));
  if (tr.r == sc.plot_ratio) sc.res.kept[tr.index]["mip"] = mpath;
  std::vector<double> fine(201);
  for (std::size_t k = 0; k < fine.size(); ++k) fine[k] = static_cast<double>(k) / 200.0;
  const mip::Prediction mq = mip::predict(sc.mipm, obs, fine);
  Eigen::MatrixXd mfine(201, 3);
  for (int k = 0; k < 201; ++k) mfine.row(k) = mq.r[static_cast<std::size_t>(k)].transpose();
  sc.record(sc.rms_csv, 2, "mip", tr.r, d, path_rms(resample_in_time(mfine, 0.0, mq.duration, tr.now, d.duration(), NT), tr.rest));
}

// rms.csv, recognition.csv and ablation.csv over every test demo and ratio.
TestResults evaluate_test_demos(const EvalOptions& opt, const DemoSet& train, const DemoSet& test, Iaal& iaal,
                                const mip::Model& mipm) {
  const int NT = iaal.steps();
  Scoring sc{opt, iaal, mipm, NT, opt.ratios[opt.ratios.size() / 2], {}, {}, {}, {}, {}, {}, {}, {}};
  sc.phases.resize(static_cast<std::size_t>(NT));
  for (int k = 0; k < NT; ++k) sc.phases[static_cast<std::size_t>(k)] = k / (NT - 1.0);
  sc.variants = {IaalVariant::ours(), IaalVariant::paper(), IaalVariant::demo_mean()};
  if (opt.ablation) sc.ablations = ablation_variants();
  sc.rms_csv = AtomicTextFile(opt.out + "/rms.csv");
  sc.rms_csv << "protocol,method,ratio,demo,label,rms\n";
  sc.rec_csv = AtomicTextFile(opt.out + "/recognition.csv");
  sc.rec_csv << "ratio,demo,label,cluster,cluster_label,confidence\n";
  sc.abl_csv = AtomicTextFile(opt.out + "/ablation.csv");
  sc.abl_csv << "protocol,method,ratio,demo,label,rms\n";
  sc.label_mean = label_mean_paths(train, NT);
  for (std::size_t i = 0; i < test.demos.size(); ++i) {
    const Demo& d = test.demos[i];
    if (d.r.empty()) throw DataError(opt.test + ": demo '" + d.id + "' has no robot samples");
    const Eigen::MatrixXd target = robot_target(d, NT);
    for (double r : opt.ratios) {
      Trial tr;
      tr.index = i;
      tr.d = &d;
      tr.r = r;
      tr.px = prefix_of(d, r);
      tr.seed = seed_for(opt.seed, i, r);
      tr.now = tr.px.t.back() - tr.px.t.front();
      tr.target = target;
      tr.rest = robot_target(d, NT, tr.now);
      score_iaal(sc, tr);
      score_mip(sc, tr);
      if (opt.ablation)
        sc.record(sc.abl_csv, 2, "hold_start", r, d, path_rms(tr.rest.rowwise() - target.row(0), Eigen::MatrixXd::Zero(NT, 3)));
    }
    if ((i + 1) % 10 == 0 || i + 1 == test.demos.size())
      say(opt, "evaluated " + std::to_string(i + 1) + " / " + std::to_string(test.demos.size()) + " test demos");
  }
  for (AtomicTextFile* f : {&sc.rms_csv, &sc.rec_csv, &sc.abl_csv}) f->commit();
  return std::move(sc.res);
}

// ---- tables ------------------------------------------------------------------------------------

const std::vector<std::string> kMainMethods = {"iaal", "iaal_paper", "iaal_demo_mean", "mip"};

// Mean +- std per ratio of every listed method that has results in this protocol.
void print_rms_table(std::ostringstream& table, RmsTable& rms, const std::vector<double>& ratios, int protocol,
                     const std::vector<std::string>& methods, const std::string& title) {
  char line[512];
  table << title << "\n";
  std::snprintf(line, sizeof line, "%-22s", "method");
  table << line;
  for (double r : ratios) {
    std::snprintf(line, sizeof line, "   r=%.1f          ", r);
    table << line;
  }
  table << "\n";
  for (const auto& m : methods) {
    const auto it = rms.find({protocol, m});
    if (it == rms.end()) continue;
    std::snprintf(line, sizeof line, "%-22s", m.c_str());
    table << line;
    for (double r : ratios) {
      const Stats s = stats(it->second[r]);
      std::snprintf(line, sizeof line, "  %.4f +- %.4f ", s.mean, s.stddev);
      table << line;
    }
    table << "\n";
  }
}

void print_rms_tables(std::ostringstream& table, const EvalOptions& opt, RmsTable& rms) {
  const std::vector<double>& ratios = opt.ratios;
  print_rms_table(table, rms, ratios, 1, kMainMethods,
                  "Protocol 1 (told the duration, the whole partner trajectory): RMS error (data units, mean +- std over "
                  "test demos)");
  table << "\n";
  print_rms_table(table, rms, ratios, 2, kMainMethods,
                  "Protocol 2 (not told the duration, the rest of the partner's motion from the newest sample, as the "
                  "controller): RMS error");
  if (!opt.ablation) return;
  table << "\n";
  print_rms_table(table, rms, ratios, 1,
                  {"iaal", "ours+no_conditioning", "iaal_demo_mean", "ours+no_rest_gate", "ours+full_window", "ours+paper_weights",
                   "ours+paper_prior", "ours+paper_tau", "iaal_paper"},
                  "Ablation (protocol 1): the default (iaal) with one of its choices undone at a time");
  table << "\n";
  print_rms_table(table, rms, ratios, 2, {"iaal", "ours+no_conditioning", "iaal_demo_mean", "hold_start", "mip"},
                  "Ablation (protocol 2): without conditioning on the observed human, the previous default, the partner held "
                  "at its start");
  table << "\n";
  print_rms_table(table, rms, ratios, 1, {"iaal", "iaal_prior_mean", "label_mean_oracle", "hold_start", "mip"},
                  "Where the error comes from (protocol 1): the default, its prior mean before sampling, the mean robot path "
                  "of the test demo's own label (an always-right recogniser), the partner held at its start, MIP");
}

// Recognition accuracy per variant (with --ablation) and of the default (into sum.accuracy).
void print_accuracy(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, TestResults& res,
                    EvalSummary& sum) {
  if (!test.has_labels) return;
  char line[512];
  const double n = static_cast<double>(test.demos.size());
  if (opt.ablation) {
    table << "\nRecognition accuracy per variant (most likely cluster's label = the demo's label):\n";
    for (const std::string m : {"iaal", "ours+no_rest_gate", "ours+full_window", "iaal_paper"}) {
      std::snprintf(line, sizeof line, "%-22s", m.c_str());
      table << line;
      for (double r : opt.ratios) {
        std::snprintf(line, sizeof line, "  r=%.1f: %.3f", r, static_cast<double>(res.correct_by[{m, r}]) / n);
        table << line;
      }
      table << "\n";
    }
  }
  table << "\nRecognition accuracy of the most likely cluster's label (iaal):";
  for (double r : opt.ratios) {
    const double acc = static_cast<double>(res.correct_by[{"iaal", r}]) / n;
    sum.accuracy.push_back(acc);
    std::snprintf(line, sizeof line, "  r=%.1f: %.3f", r, acc);
    table << line;
  }
  table << "\n";
}

// The RMS tables, recognition accuracy and planning time; sum.rms and sum.accuracy.
void print_tables(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, int NT, TestResults& res,
                  EvalSummary& sum) {
  print_rms_tables(table, opt, res.rms);
  print_accuracy(table, opt, test, res, sum);
  const Stats pst = stats(res.plan_ms);
  char line[512];
  std::snprintf(line, sizeof line, "Planning time per prediction: median %.1f ms, mean %.1f ms (S = %d, T = %d)\n", pst.median,
                pst.mean, SbcDouble::kSamples, NT);
  table << line;
  for (const auto& [key, by_ratio] : res.rms)
    for (double r : opt.ratios) {
      const auto it = by_ratio.find(r);
      if (it == by_ratio.end()) continue;
      const Stats s = stats(it->second);
      sum.rms.push_back(MethodRatio{key.second, key.first, r, s.mean, s.stddev, s.median, static_cast<int>(it->second.size())});
    }
}

// ---- obstacle experiment -----------------------------------------------------------------------

void run_obstacle_experiment(std::ostringstream& table, const EvalOptions& opt, const DemoSet& test, Iaal& iaal,
                             EvalSummary& sum) {
  const int NT = iaal.steps();
  char line[512];
  AtomicTextFile oc(opt.out + "/obstacle.csv");
  oc << "run,demo,label,min_distance_m,clearance_m,rms_free,rms_obstacle,rms_increase,rounds,hand_m,wrist_m,elbow_m,shoulder_m,status,"
        "chosen_sample\n";
  int avoided = 0, held = 0, single = 0;
  double min_d = 1e300, min_c = 1e300, inc = 0;
  const int runs = std::min<int>(opt.obstacle_runs, static_cast<int>(test.demos.size()) > 0 ? opt.obstacle_runs : 0);
  for (int k = 0; k < runs; ++k) {
    const std::size_t i = static_cast<std::size_t>(k) % test.demos.size();
    const Demo& d = test.demos[i];
    const Eigen::MatrixXd target = robot_target(d, NT);
    Obstacle ob;
    ob.center = arc_midpoint(target);
    ob.radius = opt.obstacle_radius;
    const Prefix px = prefix_of(d, 1.0);
    const std::uint64_t seed = seed_for(opt.seed, i, 7.0 + k);
    const IaalPrediction free = iaal.predict(px.t, px.h, d.r.front(), IaalVariant::ours(), seed, d.duration());
    const IaalPrediction p = iaal.predict(px.t, px.h, d.r.front(), IaalVariant::ours(), seed, d.duration(), &ob);
    double per[4];
    for (int a = 0; a < 4; ++a) {
      per[a] = 1e300;
      for (int t = 0; t < NT; ++t)
        per[a] = std::min(per[a], (p.points[static_cast<std::size_t>(a)].row(t).transpose() - ob.center).norm());
    }
    const double ef = path_rms(free.path, target), eo = path_rms(p.path, target);
    std::snprintf(line, sizeof line, "%d,%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.6f,%.6f,%.6f,%.6f,%s,%d\n", k, csv_field(d.id).c_str(),
                  csv_field(d.label).c_str(), p.min_distance, p.min_distance - ob.radius, ef, eo, eo - ef, p.rounds, per[0], per[1],
                  per[2], per[3], status_name(p.status), p.chosen_sample);
    oc << line;
    if (p.status == Status::kObstacleNotCleared) {
      ++held;
    } else {
      avoided += p.min_distance > ob.radius;
      single += p.chosen_sample >= 0;
    }
    min_d = std::min(min_d, p.min_distance);
    min_c = std::min(min_c, p.min_distance - ob.radius);
    inc += eo - ef;
  }
  oc.commit();
  sum.obstacle_runs = runs;
  sum.obstacle_avoided = avoided;
  sum.obstacle_held = held;
  sum.obstacle_min_distance_min = runs ? min_d : 0;
  sum.obstacle_min_clearance_min = runs ? min_c : 0;
  sum.obstacle_rms_increase_mean = runs ? inc / runs : 0;
  std::snprintf(line, sizeof line,
                "\nObstacle experiment (%d runs, sphere of radius %.3f at the middle of the target path, full "
                "observation):\n  %d of %d plans keep hand, wrist, elbow and shoulder outside the sphere (%d of them "
                "the best clearing sample, the weighted plan touching it); %d held the start pose (no sample "
                "cleared it); minimum centre distance over runs %.1f mm (clearance %.1f mm); mean RMS increase %.4f\n",
                runs, opt.obstacle_radius, avoided, runs, single, held, 1000 * sum.obstacle_min_distance_min,
                1000 * sum.obstacle_min_clearance_min, sum.obstacle_rms_increase_mean);
  table << line;
}

// ---- intention switch: stitched trajectories, replanning every replan_period -------------------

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

// ---- flow fields and predictions for the plots -------------------------------------------------

// Each cluster's GP mean direction and variance on a grid over the training hand positions.
void write_flow_field(const EvalOptions& opt, const DemoSet& train, const Model<Iaal::Cfg>& model) {
  char line[512];
  AtomicTextFile ff(opt.out + "/flow_field.csv");
  ff << "cluster,x,y,z,vx,vy,vz,var\n";
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo, mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const Demo& d : train.demos)
    for (const auto& p : d.h) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      mean += p;
      ++n;
    }
  mean /= static_cast<double>(n);
  const int G = 15;
  std::vector<double> scratch(gp_scratch_size(SbcDouble::kClusterPoints));
  for (int k = 0; k < model.num_clusters; ++k)
    for (int a = 0; a < G; ++a)
      for (int b = 0; b < G; ++b) {
        const double x[3] = {lo.x() + (hi.x() - lo.x()) * a / (G - 1.0), lo.y() + (hi.y() - lo.y()) * b / (G - 1.0), mean.z()};
        double m[3], var;
        gp_predict(model.cluster[k], x, m, &var, scratch.data());
        const double nm = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        const double s = nm > 0 ? 1.0 / nm : 0.0;
        std::snprintf(line, sizeof line, "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", k, x[0], x[1], x[2], m[0] * s, m[1] * s,
                      m[2] * s, var);
        ff << line;
      }
  ff.commit();
}

// The kept predictions (plot ratio) of one test demo per label, with its true and human paths.
void write_predictions(const EvalOptions& opt, const DemoSet& test, const Model<Iaal::Cfg>& model, int NT,
                       const std::map<std::size_t, std::map<std::string, Eigen::MatrixXd>>& kept) {
  char line[512];
  AtomicTextFile pp(opt.out + "/predictions.csv");
  pp << "demo,label,cluster_of_label,method,k,x,y,z\n";
  std::map<std::string, bool> shown;
  for (const auto& e : kept) {
    const Demo& d = test.demos[e.first];
    if (shown[d.label] && !d.label.empty()) continue;
    shown[d.label] = true;
    int cl = -1;
    for (int k = 0; k < model.num_clusters; ++k)
      if (d.label == model.cluster_label(k)) cl = k;
    auto put = [&](const std::string& m, const Eigen::MatrixXd& p) {
      for (Eigen::Index k = 0; k < p.rows(); ++k) {
        std::snprintf(line, sizeof line, "%s,%s,%d,%s,%ld,%.6f,%.6f,%.6f\n", csv_field(d.id).c_str(),
                      csv_field(d.label).c_str(), cl, m.c_str(),
                      static_cast<long>(k), p(k, 0), p(k, 1), p(k, 2));
        pp << line;
      }
    };
    put("true_robot", robot_target(d, NT));
    Eigen::MatrixXd hp(static_cast<Eigen::Index>(d.h.size()), 3);
    for (std::size_t k = 0; k < d.h.size(); ++k) hp.row(static_cast<Eigen::Index>(k)) = d.h[k].transpose();
    put("human", hp);
    for (const auto& m : e.second) put(m.first, m.second);
    if (shown.size() >= 4) break;
  }
  pp.commit();
}

// ---- plots (gnuplot) ---------------------------------------------------------------------------

// rms_vs_ratio: per protocol and method, mean and std per ratio (columns 2.. in the order of
// kMainMethods, protocol 1 then 2).
void plot_rms_vs_ratio(const EvalOptions& opt, RmsTable& rms) {
  const std::string& o = opt.out;
  AtomicTextFile dat(o + "/rms_vs_ratio.dat");
  dat << "# ratio";
  for (int pr = 1; pr <= 2; ++pr)
    for (const auto& m : kMainMethods) dat << " p" << pr << "_" << m << "_mean p" << pr << "_" << m << "_std";
  dat << "\n";
  for (double r : opt.ratios) {
    dat << r;
    for (int pr = 1; pr <= 2; ++pr)
      for (const auto& m : kMainMethods) {
        const Stats st = stats(rms[{pr, m}][r]);
        dat << " " << st.mean << " " << st.stddev;
      }
    dat << "\n";
  }
  dat.commit();
  AtomicTextFile gp(o + "/rms_vs_ratio.gp");
  gp << "set terminal pngcairo size 1500,600 noenhanced\nset output '" << o << "/rms_vs_ratio.png'\n"
     << "set multiplot layout 1,2\nset xlabel 'observation ratio'\nset ylabel 'RMS error (m)'\nset key top right\n"
     << "set grid\nset xrange [0.1:1.1]\nset yrange [0:*]\n";
  const char* titles[2] = {"protocol 1: told the duration, whole trajectory",
                           "protocol 2: not told the duration, the rest of the motion"};
  const char* names[4] = {"IAAL (default: conditional prior)", "IAAL (paper)", "IAAL (demo-mean prior)", "MIP"};
  for (int pr = 0; pr < 2; ++pr) {
    gp << "set title '" << titles[pr] << "'\nplot ";
    for (int k = 0; k < 4; ++k) {
      const int col = 2 + 2 * (4 * pr + k);
      gp << (k ? ", " : "") << "'" << o << "/rms_vs_ratio.dat' u ($1+" << 0.01 * (k - 1.5) << "):" << col << ":" << col + 1
         << " w yerrorlines lw 2 t '" << names[k] << "'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/rms_vs_ratio.gp", opt);
}

void plot_flow_fields(const EvalOptions& opt, const Model<Iaal::Cfg>& model, double plot_ratio) {
  const std::string& o = opt.out;
  AtomicTextFile gp(o + "/flow_fields.gp");
  const int K = model.num_clusters;
  const int cols = K <= 2 ? K : 2, rows = (K + cols - 1) / cols;
  gp << "set terminal pngcairo size " << 700 * cols << "," << 600 * rows << " noenhanced\nset output '" << o
     << "/flow_fields.png'\nset datafile separator ','\nset multiplot layout " << rows << "," << cols
     << " title 'Motion flow models (top-down x-y): GP mean direction (arrows), variance (circles); one test "
        "demo per cluster: human, true robot and predicted robot paths (ratio "
     << plot_ratio << ")'\n";
  for (int k = 0; k < K; ++k) {
    gp << "set title 'cluster " << k << " (" << model.cluster_label(k) << ")'\nset size ratio -1\nset key bottom left font ',8'\n"
       << "plot '" << o << "/flow_field.csv' u ($1==" << k << "?$2:1/0):3:($8*0.02) w circles lc rgb '#cccccc' notitle, "
       << "'' u ($1==" << k << "?$2:1/0):3:($5*0.03):($6*0.03) w vectors lc rgb '#4477aa' notitle";
    for (const std::string m : {"human", "true_robot", "iaal", "iaal_paper", "mip"})
      gp << ", '" << o << "/predictions.csv' u (($3==" << k << ")&&(strcol(4) eq '" << m << "')?$6:1/0):7 w l lw 2 t '" << m << "'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/flow_fields.gp", opt);
}

void plot_obstacle(const EvalOptions& opt) {
  const std::string& o = opt.out;
  AtomicTextFile gp(o + "/obstacle.gp");
  gp << "set terminal pngcairo size 1200,500 noenhanced\nset output '" << o << "/obstacle.png'\nset datafile separator ','\n"
     << "set multiplot layout 1,2\nset title 'Minimum distance of hand, wrist, elbow, shoulder to the obstacle centre'\n"
     << "set xlabel 'run'\nset ylabel 'mm'\nset style fill solid 0.6\nset grid\n"
     << "plot '" << o << "/obstacle.csv' u 1:($4*1000) every ::1 w boxes t 'min distance', " << 1000 * opt.obstacle_radius
     << " w l lw 2 t 'sphere radius'\n"
     << "set title 'RMS error with and without the obstacle'\nset ylabel 'RMS (m)'\n"
     << "plot '" << o << "/obstacle.csv' u 1:6 every ::1 w lp t 'free', '' u 1:7 every ::1 w lp t 'with obstacle'\n"
     << "unset multiplot\n";
  gp.commit();
  run_gnuplot(o + "/obstacle.gp", opt);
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

void write_plots(const EvalOptions& opt, const Model<Iaal::Cfg>& model, RmsTable& rms, int switch_cases) {
  if (!have_gnuplot()) {
    say(opt, "warning: gnuplot not found: plots skipped (CSV files written)");
    return;
  }
  plot_rms_vs_ratio(opt, rms);
  plot_flow_fields(opt, model, opt.ratios[opt.ratios.size() / 2]);
  plot_obstacle(opt);
  if (switch_cases > 0) plot_intention_switch(opt, model, switch_cases);
}

// Every output name in --out must be absent or a regular file (common/atomic_file.hpp); checked
// before the work starts so that a refused one costs no run and leaves every file as it was.
void check_outputs(const EvalOptions& opt) {
  std::vector<std::string> names = {"rms.csv",       "recognition.csv", "ablation.csv",    "obstacle.csv",
                                    "intention_switch.csv", "flow_field.csv", "predictions.csv", "summary.txt"};
  if (opt.model.empty()) names.push_back("model.mfm");
  if (opt.plots)
    for (const char* n : {"rms_vs_ratio.dat", "rms_vs_ratio.gp", "rms_vs_ratio.png", "flow_fields.gp", "flow_fields.png",
                          "obstacle.gp", "obstacle.png", "intention_switch.gp", "intention_switch.png"})
      names.push_back(n);
  for (const std::string& n : names)
    if (const std::string err = output_target_error(opt.out + "/" + n); !err.empty()) throw std::runtime_error(err);
}

}  // namespace

EvalSummary run_eval(const EvalOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  EvalSummary sum;
  if (opt.out.empty()) throw std::invalid_argument("--out is required");
  std::filesystem::create_directories(opt.out);
  check_outputs(opt);
  const DemoSet train = read_demos_csv(opt.train);
  const DemoSet test = read_demos_csv(opt.test);
  say(opt, "train: " + std::to_string(train.demos.size()) + " demos from " + opt.train + "; test: " +
               std::to_string(test.demos.size()) + " demos from " + opt.test);
  Iaal iaal(model_bytes(opt, train));
  const mip::Model mipm = train_mip(opt, train);
  TestResults res = evaluate_test_demos(opt, train, test, iaal, mipm);
  std::ostringstream table;
  print_tables(table, opt, test, iaal.steps(), res, sum);
  run_obstacle_experiment(table, opt, test, iaal, sum);
  const int switch_cases = run_intention_switch(table, opt, test, iaal, sum);
  write_flow_field(opt, train, iaal.model());
  write_predictions(opt, test, iaal.model(), iaal.steps(), res.kept);
  if (opt.plots) write_plots(opt, iaal.model(), res.rms, switch_cases);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  table << "\nOutputs in " << opt.out << ": rms.csv, recognition.csv, ablation.csv, obstacle.csv, intention_switch.csv"
        << (opt.plots ? std::string(", rms_vs_ratio.png, flow_fields.png, obstacle.png") +
                            (switch_cases > 0 ? ", intention_switch.png" : "")
                      : std::string())
        << " ("
        << fmt("%.1f", sum.seconds) << " s)\n";
  const std::string text = table.str();
  if (const std::string err = write_file_atomic(opt.out + "/summary.txt", text.data(), text.size()); !err.empty())
    throw std::runtime_error(err);
  std::fputs(text.c_str(), stdout);
  return sum;
}

}  // namespace mf::apps
