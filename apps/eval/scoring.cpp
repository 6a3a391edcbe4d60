// Every method on every test demo and ratio, in both protocols: rms.csv, recognition.csv,
// ablation.csv and the results the tables are made of (docs/evaluation.md).
//
// Protocol 1 (the paper's): every method is told the test demo's duration and predicts the
// whole partner trajectory; RMS over T phases of it. Protocol 2 (the controller's): no method
// is told the duration; each predicts the rest of the partner's motion from the newest observed
// sample; RMS over T times of the true remaining motion (a prediction held at its end when it
// is shorter, and at its start before it begins).
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"
#include "eval/iaal.hpp"
#include "mip/mip.hpp"
#include "train/trainer.hpp"

namespace mf::apps::eval_detail {

namespace {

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

}  // namespace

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

}  // namespace mf::apps::eval_detail
