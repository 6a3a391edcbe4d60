// motionflow-bench: cost of the run-time path at a preset, as figures (not a pass/fail test).
//
//   motionflow-bench [--model FILE] [--float] [--demos FILE] [--pushes N] [--plans N] [--callgrind]
//
// Prints: per-sample recognizer update (push + descriptor + demo weights) in ns (median, p99,
// max), one partner prediction (mf::Predictor, the rest of the motion, duration estimated) and
// one replan on it (GRP sampling + reward + softmax) in ns with and without an obstacle (median,
// p99, worst over the runs), and the memory of the run-time objects. With --callgrind, runs a
// fixed workload between CALLGRIND_TOGGLE_COLLECT marks, for
//   valgrind --tool=callgrind --collect-atstart=no motionflow-bench --callgrind
// which counts instructions (repeatable, unlike time on a shared machine): one dump per region
// (callgrind.out.N.1 recognizer updates, .2 a replan, .3 a replan with an obstacle, .4 a
// prediction); read the totals with callgrind_annotate.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "common/obstacle_on_path.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double median, p99, max, mean;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  const auto at = [&](double q) {
    const auto last = static_cast<double>(v.size() - 1);
    return v[static_cast<std::size_t>(std::min(last, std::floor(q * last)))];
  };
  return Stats{at(0.5), at(0.99), v.back(), s / static_cast<double>(v.size())};
}

template <class Cfg>
int run(const std::string& model_path, const mf::apps::DemoSet& demos, int pushes, int plans, bool callgrind) {
  using T = typename Cfg::Scalar;
  mf::port::ModelFile file;
  auto model = std::make_unique<mf::Model<Cfg>>();
  std::string err;
  if (!mf::port::load_model_file<Cfg>(model_path, &file, model.get(), &err)) {
    std::fprintf(stderr, "motionflow-bench: %s\n", err.c_str());
    return 2;
  }
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  auto planner = std::make_unique<mf::Planner<Cfg>>();
  auto plan = std::make_unique<mf::Plan<Cfg>>();
  auto predictor = std::make_unique<mf::Predictor<Cfg>>();
  auto prediction = std::make_unique<mf::Prediction<Cfg>>();
  // Worst case per sample: the rest gate off, so every grid sample costs its K + M GP predictions
  // (with the gate, samples at rest cost almost nothing; the gated stream is timed too).
  mf::RecognizerOptions worst;
  worst.rest_gate = mf::RestGate::kOff;
  rec->bind(*model, worst);
  const bool can_plan = planner->bind(*model) == mf::Status::kOk && predictor->bind(*model) == mf::Status::kOk;
  const char* scalar = sizeof(T) == 8 ? "double" : "float";
  // The GPs' actual sizes (what the work is proportional to), not the preset's capacities.
  int cmin = 0, cmax = 0, csum = 0, dmin = 0, dmax = 0, dsum = 0;
  const auto span = [](const auto* gp, int n, int& lo, int& hi, int& sum) {
    for (int i = 0; i < n; ++i) {
      lo = i == 0 ? gp[i].n : std::min(lo, gp[i].n);
      hi = i == 0 ? gp[i].n : std::max(hi, gp[i].n);
      sum += gp[i].n;
    }
  };
  span(model->cluster, model->num_clusters, cmin, cmax, csum);
  span(model->demo, model->num_demos, dmin, dmax, dsum);
  std::printf("model %s (%s, %zu bytes): %d cluster GPs of %d-%d points (%d in all, capacity %d each), %d demo GPs "
              "of %d-%d points (%d in all, capacity %d each), window %d, S = %d, T = %d, J = %d\n",
              model_path.c_str(), scalar, file.size(), model->num_clusters, cmin, cmax, csum, Cfg::kClusterPoints,
              model->num_demos, dmin, dmax, dsum, Cfg::kDemoPoints, rec->window(), Cfg::kSamples, Cfg::kSteps,
              Cfg::kJoints);
  std::printf("memory: Model view %zu B, Recognizer %zu B, Predictor %zu B, Prediction %zu B, Planner workspace %zu B, Plan %zu B\n",
              sizeof(mf::Model<Cfg>), sizeof(mf::Recognizer<Cfg>), sizeof(mf::Predictor<Cfg>), sizeof(mf::Prediction<Cfg>),
              sizeof(mf::Planner<Cfg>), sizeof(mf::Plan<Cfg>));

  // A long stream at the model rate: the test demos one after another, time continuing.
  std::vector<double> ts;
  std::vector<Eigen::Vector3d> ps;
  double t = 0;
  while (static_cast<int>(ts.size()) < pushes)
    for (const auto& d : demos.demos)
      for (std::size_t i = 0; i < d.t.size() && static_cast<int>(ts.size()) < pushes; ++i) {
        ts.push_back(t);
        ps.push_back(d.h[i]);
        t += 1.0 / model->rate;
      }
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
  rec->bind(*model);  // the model's own options (rest gate on): the same stream
  const Stats gs = stats(time_updates());
  std::printf("recognizer update with the model's rest gate (same stream): median %.0f ns, p99 %.0f ns, mean %.0f ns\n",
              gs.median, gs.p99, gs.mean);
  if (!can_plan || plans <= 0) return 0;

  // The observation of request k: the first 60 % of test demo k (mid-motion, as when the node
  // replans).
  auto observe = [&](std::size_t k) {
    const auto& d = demos.demos[k % demos.demos.size()];
    rec->reset();
    for (std::size_t i = 0; i < d.t.size() && d.t[i] - d.t.front() <= 0.6 * d.duration(); ++i) rec->push_vec(d.t[i], d.h[i]);
  };
  auto request = [&](std::size_t k) {
    observe(k);
    rec->demo_weights(w);
    predictor->predict(*rec, mf::PredictRequest{}, prediction.get());
    mf::PlanRequest<Cfg> rq;
    rq.descriptor = rec->descriptor();
    rq.demo_weights = w;
    rq.prior_path = prediction->path;
    rq.prior_velocity_end = prediction->velocity_end;
    rq.seed = k + 1;
    const auto rest = planner->chain().rest_posture();
    for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
    return rq;
  };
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string src = MF_SOURCE_DIR;
  std::string model = src + "/fixtures/models/baxter-sbc-double.mfm", demos_path = src + "/fixtures/demos/test.csv";
  int pushes = 20000, plans = 200;
  bool callgrind = false, fl = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "motionflow-bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--model") model = next();
    else if (a == "--demos") demos_path = next();
    else if (a == "--pushes") pushes = std::atoi(next().c_str());
    else if (a == "--plans") plans = std::atoi(next().c_str());
    else if (a == "--callgrind") callgrind = true;
    else if (a == "--float") fl = true;
    else {
      std::fprintf(stderr, "usage: motionflow-bench [--model FILE] [--float] [--demos FILE] [--pushes N] [--plans N] [--callgrind]\n");
      return 2;
    }
  }
  if (pushes < 1 || plans < 0) {
    std::fprintf(stderr, "motionflow-bench: --pushes must be >= 1 and --plans >= 0\n");
    return 2;
  }
  try {
    const auto demos = mf::apps::read_demos_csv(demos_path, mf::apps::ReadOptions{false, 2});  // hand samples only
    if (fl && model == src + "/fixtures/models/baxter-sbc-double.mfm") model = src + "/fixtures/models/baxter-sbc-float.mfm";
    return fl ? run<mf::SbcFloat>(model, demos, pushes, plans, callgrind) : run<mf::SbcDouble>(model, demos, pushes, plans, callgrind);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motionflow-bench: %s\n", e.what());
    return 2;
  }
}
