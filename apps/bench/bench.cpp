// motionflow-bench: cost of the run-time path at a preset, as figures (not a pass/fail test).
//
//   motionflow-bench [--model FILE] [--float | --mcu] [--demos FILE] [--pushes N] [--plans N] [--callgrind]
//   motionflow-bench [--model FILE] [--float | --mcu] [--demos FILE] [--pushes N] [--plans N] --bound
//                    [--margin X] [--check]
//
// Prints: the model's GP sizes (min / median / max points of its cluster and demo GPs: the work
// is proportional to these, not to the preset's capacities), per-sample recognizer update (push +
// descriptor + demo weights) in ns (median, p99, max) beside its arithmetic work
// (bench_common.hpp) and the ns per multiply-add, one partner prediction (mf::Predictor, the rest
// of the motion, duration estimated) and one replan on it (GRP sampling + reward + softmax) in ns
// with and without an obstacle (median, p99, worst over the runs), the replan at the paper's
// w_R = 1 (one sampling round) with the default skipping of negligible inducing points beside the
// exact reference (PlanRequest::every_inducing) with the largest joint difference of the two
// plans, and the memory of the run-time objects. With --callgrind, runs a fixed workload between
// CALLGRIND_TOGGLE_COLLECT marks, for
//   valgrind --tool=callgrind --collect-atstart=no motionflow-bench --callgrind
// which counts instructions (repeatable, unlike time on a shared machine): one dump per region
// (callgrind.out.N.1 recognizer updates, .2 a replan, .3 a replan with an obstacle, .4 a
// prediction, .5 a replan at w_R = 1, .6 the same with every inducing point, .7 a replan at
// w_R = 1 with a sphere on its path); read the totals with callgrind_annotate.
//
// With --bound (no timing; bound.cpp): the worst-case instruction bound of one recognizer update
// and one replan for the model (docs/architecture.md "Cost") next to the measured worst case and
// the median / maximum of --pushes typical updates and --plans typical replans, each beside its
// arithmetic work, and the exact reference's replans. It runs itself under valgrind
// --tool=callgrind (needs valgrind on PATH: exit 77 with the reason when it is missing) and reads
// each region's count from its dump. --check: exit 1 if a measured worst case exceeds its bound
// or is not the worst case it should be.
// Exit 2 for bad arguments or files.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_common.hpp"
#include "bench/bound.hpp"
#include "common/demos_csv.hpp"
#include "common/obstacle_on_path.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace mf::bench;

template <class Cfg>
int run(const std::string& model_path, const mf::apps::DemoSet& demos, int pushes, int plans, bool callgrind) {
  using T = typename Cfg::Scalar;
  Runtime<Cfg> rt;
  if (!rt.load(model_path)) return 2;
  auto& [file, model, rec, planner, plan, predictor, prediction] = rt;
  // Worst case per sample: the rest gate off, so every grid sample costs its K + M GP predictions
  // (with the gate, samples at rest cost almost nothing; the gated stream is timed too).
  mf::RecognizerOptions worst;
  worst.rest_gate = mf::RestGate::kOff;
  rec->bind(*model, worst);
  const bool can_plan = planner->bind(*model) == mf::Status::kOk && predictor->bind(*model) == mf::Status::kOk;
  const char* scalar = sizeof(T) == 8 ? "double" : "float";
  // The GPs' actual sizes (what the work is proportional to), not the preset's capacities.
  const UpdateWork uwork = update_work(*model);
  const int nj = can_plan ? planner->chain().joints() : 0;
  std::printf("model %s (%s, %zu bytes): window %d, S = %d, T = %d, J = %d joints (capacity %d)\n", model_path.c_str(), scalar,
              file.size(), rec->window(), Cfg::kSamples, Cfg::kSteps, nj, Cfg::kJoints);
  std::printf("GP sizes: %s; %s\n", describe(uwork.clusters, "cluster GPs", Cfg::kClusterPoints).c_str(),
              describe(uwork.demos, "demo GPs", Cfg::kDemoPoints).c_str());
  std::printf("memory: Model view %zu B, Recognizer %zu B, Predictor %zu B, Prediction %zu B, Planner workspace %zu B, Plan %zu B\n",
              sizeof(mf::Model<Cfg>), sizeof(mf::Recognizer<Cfg>), sizeof(mf::Predictor<Cfg>), sizeof(mf::Prediction<Cfg>),
              sizeof(mf::Planner<Cfg>), sizeof(mf::Plan<Cfg>));

  // A long stream at the model rate: the test demos one after another, time continuing.
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps;
  mf::bench::model_rate_stream(demos, model->rate, pushes, &ts, &ps);
  T w[Cfg::kDemos];
  if (callgrind) {
    rec->reset();  // gate off (worst case)
    const int n = std::min(pushes, 1000);
    CALLGRIND_TOGGLE_COLLECT;
    for (int i = 0; i < n; ++i) {
      rec->push_vec(ts[static_cast<std::size_t>(i)], ps[static_cast<std::size_t>(i)]);
      rec->demo_weights(w);
    }
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("recognizer updates");
    std::printf("callgrind dump 1: %d recognizer updates (push + descriptor + demo weights), every sample computed\n", n);
  }
  // One recognizer update (push + demo weights) per sample of the stream: its time in ns.
  auto time_updates = [&] {
    std::vector<double> ns;
    ns.reserve(ts.size());
    for (std::size_t i = 0; i < ts.size(); ++i) {
      const auto a = Clock::now();
      rec->push_vec(ts[i], ps[i]);
      rec->demo_weights(w);
      ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
    }
    return ns;
  };
  rec->reset();
  const Stats rs = stats(time_updates());
  std::printf("recognizer update, every sample computed (%zu samples at %g Hz): median %.0f ns, p99 %.0f ns, max %.0f ns, "
              "mean %.0f ns\n",
              ts.size(), model->rate, rs.median, rs.p99, rs.max, rs.mean);
  std::printf("  arithmetic work per grid sample: %.0f multiply-adds (sum over the K + M GPs of n (n + 1) / 2 + n (2 D + 1)) + "
              "%.0f exponentials: median %.3f ns, p99 %.3f ns, max %.3f ns per multiply-add\n",
              uwork.madds, uwork.exps, rs.median / uwork.madds, rs.p99 / uwork.madds, rs.max / uwork.madds);
  rec->bind(*model);  // the model's own options (rest gate on): the same stream
  const Stats gs = stats(time_updates());
  std::printf("recognizer update with the model's rest gate (same stream): median %.0f ns, p99 %.0f ns, mean %.0f ns\n",
              gs.median, gs.p99, gs.mean);
  if (!can_plan || plans <= 0) return 0;

  auto observe = [&](std::size_t k) { observe_demo(*rec, demos, k); };
  auto request = [&](std::size_t k) { return replan_request(*rec, *predictor, *prediction, *planner, demos, k, w); };
  if (callgrind) {
    auto rq = request(0);
    CALLGRIND_TOGGLE_COLLECT;
    planner->plan(rq, plan.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("replan");
    mf::apps::obstacle_on_path(*plan, rq, static_cast<T>(0.05));
    CALLGRIND_TOGGLE_COLLECT;
    planner->plan(rq, plan.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("replan with obstacle");
    std::printf("callgrind dumps 2, 3: one replan without obstacles, one with a sphere on the path (%d rounds)\n",
                plan->rounds);
    observe(0);
    CALLGRIND_TOGGLE_COLLECT;
    predictor->predict(*rec, mf::PredictRequest{}, prediction.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("prediction");
    std::printf("callgrind dump 4: one partner prediction (60 %% of a test demo observed, duration estimated)\n");
    rq = request(0);
    rq.reward_weight = T(1);
    CALLGRIND_TOGGLE_COLLECT;
    planner->plan(rq, plan.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("replan w_R = 1");
    const int na = planner->num_active();
    rq.every_inducing = true;
    CALLGRIND_TOGGLE_COLLECT;
    planner->plan(rq, plan.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("replan w_R = 1, every inducing point");
    std::printf("callgrind dumps 5, 6: one replan at w_R = 1 (N_A = %d of %d inducing points), the same with every inducing "
                "point (the exact reference)\n", na, model->num_inducing);
    rq.every_inducing = false;
    planner->plan(rq, plan.get());  // uncounted: the w_R = 1 plan, to place the sphere on its path
    mf::apps::obstacle_on_path(*plan, rq, static_cast<T>(0.05));
    CALLGRIND_TOGGLE_COLLECT;
    planner->plan(rq, plan.get());
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS_AT("replan w_R = 1 with obstacle");
    std::printf("callgrind dump 7: one replan at w_R = 1 with a sphere on its path (%d rounds)\n", plan->rounds);
    return 0;
  }
  {
    std::vector<double> pr_ns;
    for (int k = 0; k < plans; ++k) {
      observe(static_cast<std::size_t>(k));
      const auto a = Clock::now();
      predictor->predict(*rec, mf::PredictRequest{}, prediction.get());
      pr_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
    }
    const Stats s = stats(pr_ns);
    std::printf("partner prediction (%d runs, 60 %% of a test demo observed, duration estimated): median %.1f us, p99 %.1f us, "
                "worst %.1f us\n",
                plans, s.median * 1e-3, s.p99 * 1e-3, s.max * 1e-3);
  }
  for (int with_obstacle = 0; with_obstacle < 2; ++with_obstacle) {
    std::vector<double> ps_ns;
    int rounds_max = 0, not_ok = 0;
    for (int k = 0; k < plans; ++k) {
      auto rq = request(static_cast<std::size_t>(k));
      if (with_obstacle) {
        planner->plan(rq, plan.get());
        mf::apps::obstacle_on_path(*plan, rq, static_cast<T>(0.05));
      }
      const auto a = Clock::now();
      if (planner->plan(rq, plan.get()) != mf::Status::kOk) ++not_ok;
      ps_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
      rounds_max = std::max(rounds_max, plan->rounds);
    }
    const Stats s = stats(ps_ns);
    std::printf("replan %s (%d runs, %d not kOk): median %.2f ms, p99 %.2f ms, worst %.2f ms, mean %.2f ms%s\n",
                with_obstacle ? "with a sphere on the path" : "without obstacles", plans, not_ok, s.median * 1e-6,
                s.p99 * 1e-6, s.max * 1e-6, s.mean * 1e-6,
                with_obstacle ? (" (up to " + std::to_string(rounds_max) + " rounds)").c_str() : "");
  }
  // The paper's w_R = 1 (one sampling round): the default, which skips inducing points whose
  // descriptor factor is negligible, beside the exact reference (every inducing point), request by
  // request, with the largest joint difference of the two plans.
  {
    std::vector<double> def_ns, exact_ns, nas;
    double qdiff = 0;
    int not_ok = 0;
    auto kept = std::make_unique<mf::Plan<Cfg>>();
    for (int k = 0; k < plans; ++k) {
      auto rq = request(static_cast<std::size_t>(k));
      rq.reward_weight = T(1);
      auto a = Clock::now();
      not_ok += planner->plan(rq, plan.get()) != mf::Status::kOk;
      def_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
      nas.push_back(planner->num_active());
      *kept = *plan;
      rq.every_inducing = true;
      a = Clock::now();
      not_ok += planner->plan(rq, plan.get()) != mf::Status::kOk;
      exact_ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
      qdiff = std::max(qdiff, plan_difference(*kept, *plan, nj));
    }
    const Stats d = stats(def_ns), e = stats(exact_ns);
    const int NU = model->num_inducing;
    const ReplanWork one = replan_work<Cfg>(1, nj), all = replan_work<Cfg>(NU, nj);
    std::printf("replan at w_R = 1 (%d runs, one sampling round, %d not kOk): default (N_A %.0f / %.0f / %.0f of %d, min / "
                "median / max) median %.2f ms, worst %.2f ms; exact (every inducing point) median %.2f ms, worst %.2f ms; "
                "max |q_default - q_exact| = %.3g\n",
                plans, not_ok, *std::min_element(nas.begin(), nas.end()), median_of(nas), max_of(nas), NU, d.median * 1e-6,
                d.max * 1e-6, e.median * 1e-6, e.max * 1e-6, qdiff);
    const double na_med = median_of(nas);
    std::printf("  arithmetic work per round: S T N_A = %.0f reward exponentials at the median N_A (exact: %.0f), S J T^2 / 2 = "
                "%.0f multiply-adds, S T = %.0f forward kinematics; median ns per reward exponential %.2f (exact %.2f)\n",
                one.exps * na_med, all.exps, one.madds, one.fk, d.median / (one.exps * na_med), e.median / all.exps);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string src = MF_SOURCE_DIR;
  std::string model, demos_path = src + "/fixtures/demos/test.csv";
  int pushes = -1, plans = -1;
  bool callgrind = false, fl = false, mcu = false, bound_mode = false;
  BoundOptions bopt;
  const char* usage =
      "usage: motionflow-bench [--model FILE] [--float | --mcu] [--demos FILE] [--pushes N] [--plans N] "
      "[--callgrind | --bound [--margin X] [--check]]\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "motionflow-bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    // A whole number (or, for --margin, a decimal): anything else names the option and exits 2.
    auto number = [&](bool decimal) {
      const std::string v = next();
      char* end = nullptr;
      errno = 0;
      const double x = decimal ? std::strtod(v.c_str(), &end) : static_cast<double>(std::strtol(v.c_str(), &end, 10));
      if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(x)) {
        std::fprintf(stderr, "motionflow-bench: %s: not a %s: '%s'\n", a.c_str(), decimal ? "number" : "whole number", v.c_str());
        std::exit(2);
      }
      if (!decimal && (x < 0 || x > 1e9)) {
        std::fprintf(stderr, "motionflow-bench: %s: %s is outside 0 to 1000000000\n", a.c_str(), v.c_str());
        std::exit(2);
      }
      return x;
    };
    if (a == "--model") model = next();
    else if (a == "--demos") demos_path = next();
    else if (a == "--pushes") pushes = static_cast<int>(number(false));
    else if (a == "--plans") plans = static_cast<int>(number(false));
    else if (a == "--callgrind") callgrind = true;
    else if (a == "--float") fl = true;
    else if (a == "--mcu") mcu = true;
    else if (a == "--bound") bound_mode = true;
    else if (a == "--check") bopt.check = true;
    else if (a == "--margin") bopt.margin = number(true);
    else if (a == "--callgrind-base") bopt.callgrind_base = next();  // internal: set by the --bound rerun
    else {
      std::fprintf(stderr, "%s", usage);
      return 2;
    }
  }
  if (pushes < 0) pushes = bound_mode ? 100 : 20000;
  if (plans < 0) plans = bound_mode ? 10 : 200;
  if (pushes < 1 || plans < 0 || !(bopt.margin > -0.5 && bopt.margin < 10.0) || (fl && mcu) || (callgrind && bound_mode)) {
    std::fprintf(stderr, "motionflow-bench: --pushes must be >= 1, --plans >= 0, --margin in (-0.5, 10); --float and --mcu, "
                 "--callgrind and --bound exclude each other\n%s", usage);
    return 2;
  }
  if (model.empty())
    model = src + "/fixtures/models/" + (mcu ? "manipulator-x-mcu-float.mfm" : fl ? "baxter-sbc-float.mfm" : "baxter-sbc-double.mfm");
  if (bound_mode && bopt.callgrind_base.empty()) {
    if (RUNNING_ON_VALGRIND) {
      std::fprintf(stderr, "motionflow-bench: --bound starts callgrind itself: run it without valgrind\n");
      return 2;
    }
    return rerun_under_callgrind(argc, argv);
  }
  try {
    const auto demos = mf::apps::read_demos_csv(demos_path, mf::apps::ReadOptions{false, 2});  // hand samples only
    if (bound_mode)
      return run_bound(mcu ? Preset::kMcuFloat : fl ? Preset::kSbcFloat : Preset::kSbcDouble, model, demos, pushes, plans, bopt);
    return mcu ? run<mf::McuFloat>(model, demos, pushes, plans, callgrind)
               : fl ? run<mf::SbcFloat>(model, demos, pushes, plans, callgrind) : run<mf::SbcDouble>(model, demos, pushes, plans, callgrind);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motionflow-bench: %s\n", e.what());
    return 2;
  }
}
