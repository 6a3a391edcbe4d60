// run_eval: the order of `motionflow eval`'s work (eval_internal.hpp names the files of its parts),
// the model (trained here, or loaded), MIP tuned on the training data, the outputs' check, and
// the helpers every part shares.
#include "eval/eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/demos_csv.hpp"
#include "common/error.hpp"
#include "common/text.hpp"
#include "eval/eval_internal.hpp"
#include "eval/iaal.hpp"
#include "mip/mip.hpp"
#include "robots/robots.hpp"
#include "train/model_writer.hpp"
#include "train/trainer.hpp"

namespace mf::apps::eval_detail {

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

Prefix prefix_of(const Demo& d, double r) {
  const mip::Observation o = mip::observe_prefix(d, r);
  return Prefix{o.t, o.h};
}

std::uint64_t seed_for(std::uint64_t base, std::size_t demo, double ratio) {
  return base * 1000003ull + demo * 101ull + static_cast<std::uint64_t>(std::lround(ratio * 100));
}

void say(const EvalOptions& opt, const std::string& s) {
  if (opt.log) opt.log(s);
}

}  // namespace mf::apps::eval_detail

namespace mf::apps {

using namespace eval_detail;

namespace {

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

// Every output name in --out must be absent or a regular file (common/atomic_file.hpp); checked
// before the work starts so that a refused one costs no run and leaves every file as it was.
void check_outputs(const EvalOptions& opt) {
  std::vector<std::string> names = {"rms.csv",       "recognition.csv", "ablation.csv",    "obstacle.csv",
                                    "intention_switch.csv", "flow_field.csv", "predictions.csv", "summary.txt",
                                    "hull.csv"};
  if (opt.model.empty()) names.push_back("model.mfm");
  if (opt.plots)
    for (const char* n : {"rms_vs_ratio.dat", "rms_vs_ratio.gp", "rms_vs_ratio.png", "flow_fields.gp", "flow_fields.png",
                          "obstacle.gp", "obstacle.png", "intention_switch.gp", "intention_switch.png"})
      names.push_back(n);
  for (const std::string& n : names)
    if (const std::string err = output_target_error(opt.out + "/" + n); !err.empty()) throw Error(err);
}

}  // namespace

EvalSummary run_eval(const EvalOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  EvalSummary sum;
  if (opt.out.empty()) throw Error("--out is required");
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
  run_hull_experiment(table, opt, train, test, res);
  run_obstacle_experiment(table, opt, test, iaal, sum);
  const int switch_cases = run_intention_switch(table, opt, test, iaal, sum);
  write_flow_field(opt, train, iaal.model());
  write_predictions(opt, test, iaal.model(), iaal.steps(), res.kept);
  if (opt.plots) write_plots(opt, iaal.model(), res.rms, switch_cases);
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  table << "\nOutputs in " << opt.out << ": rms.csv, recognition.csv, ablation.csv, hull.csv, obstacle.csv, intention_switch.csv"
        << (opt.plots ? std::string(", rms_vs_ratio.png, flow_fields.png, obstacle.png") +
                            (switch_cases > 0 ? ", intention_switch.png" : "")
                      : std::string())
        << " ("
        << fmt("%.1f", sum.seconds) << " s)\n";
  const std::string text = table.str();
  if (const std::string err = write_file_atomic(opt.out + "/summary.txt", text.data(), text.size()); !err.empty())
    throw Error(err);
  std::fputs(text.c_str(), stdout);
  return sum;
}

}  // namespace mf::apps
