// motionflow-bench: cost of the run-time path at a preset, as figures (not a pass/fail test).
//
//   motionflow-bench [--model FILE] [--float | --mcu] [--demos FILE] [--pushes N] [--plans N] [--callgrind]
//   motionflow-bench [--model FILE] [--float | --mcu] [--demos FILE] [--pushes N] [--plans N] --bound
//                    [--margin X] [--check]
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
//
// With --bound (no timing): the worst-case instruction bound of one recognizer update and one
// replan for the model (docs/architecture.md "Cost"): the formula's constants measured on
// calibration calls, its value for the model's sizes, the bound (formula x (1 + margin), margin
// 0.10 unless --margin), next to the measured worst case (a push of a whole window of grid
// samples; a replan with every inducing point, every obstacle slot and every round,
// apps/common/worst_case.hpp) and the median / maximum of --pushes typical updates and --plans
// typical replans. It runs itself under valgrind --tool=callgrind (needs valgrind on PATH: exit
// 77 with the reason when it is missing) and reads each region's count from its dump. --check:
// exit 1 if a measured worst case exceeds its bound or is not the worst case it should be.
// Exit 2 for bad arguments or files.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <dirent.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/demos_csv.hpp"
#include "common/obstacle_on_path.hpp"
#include "common/worst_case.hpp"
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

// The run-time objects over one model file (large: on the heap).
template <class Cfg>
struct Runtime {
  mf::port::ModelFile file;
  std::unique_ptr<mf::Model<Cfg>> model = std::make_unique<mf::Model<Cfg>>();
  std::unique_ptr<mf::Recognizer<Cfg>> rec = std::make_unique<mf::Recognizer<Cfg>>();
  std::unique_ptr<mf::Planner<Cfg>> planner = std::make_unique<mf::Planner<Cfg>>();
  std::unique_ptr<mf::Plan<Cfg>> plan = std::make_unique<mf::Plan<Cfg>>();
  std::unique_ptr<mf::Predictor<Cfg>> predictor = std::make_unique<mf::Predictor<Cfg>>();
  std::unique_ptr<mf::Prediction<Cfg>> prediction = std::make_unique<mf::Prediction<Cfg>>();

  /// Loads the model file (objects not bound yet); false with the reason on stderr.
  bool load(const std::string& path) {
    std::string err;
    if (mf::port::load_model_file<Cfg>(path, &file, model.get(), &err)) return true;
    std::fprintf(stderr, "motionflow-bench: %s\n", err.c_str());
    return false;
  }
};

// The observation of request k: the first 60 % of test demo k (mid-motion, as when the node
// replans).
template <class Cfg>
void observe_demo(mf::Recognizer<Cfg>& rec, const mf::apps::DemoSet& demos, std::size_t k) {
  const auto& d = demos.demos[k % demos.demos.size()];
  rec.reset();
  for (std::size_t i = 0; i < d.t.size() && d.t[i] - d.t.front() <= 0.6 * d.duration(); ++i) rec.push_vec(d.t[i], d.h[i]);
}

// Request k: that observation, its demo weights (into w) and partner prediction, from the rest
// posture, seed k + 1. The request points into rec, w and prediction.
template <class Cfg>
mf::PlanRequest<Cfg> replan_request(mf::Recognizer<Cfg>& rec, mf::Predictor<Cfg>& predictor, mf::Prediction<Cfg>& prediction,
                                    const mf::Planner<Cfg>& planner, const mf::apps::DemoSet& demos, std::size_t k,
                                    typename Cfg::Scalar* w) {
  observe_demo(rec, demos, k);
  rec.demo_weights(w);
  predictor.predict(rec, mf::PredictRequest{}, &prediction);
  mf::PlanRequest<Cfg> rq;
  rq.descriptor = rec.descriptor();
  rq.demo_weights = w;
  rq.prior_path = prediction.path;
  rq.prior_velocity_end = prediction.velocity_end;
  rq.seed = k + 1;
  const auto rest = planner.chain().rest_posture();
  for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
  return rq;
}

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

// ---- --bound: the worst-case instruction bound (docs/architecture.md "Cost") ----

// Instruction counts of code regions, in a process under callgrind started with
// --collect-atstart=no --callgrind-out-file=BASE: each region is collected alone, dumped to
// BASE.<n>, and its total read back from the dump's "summary:" line (the dump is then removed).
class RegionCounter {
 public:
  explicit RegionCounter(std::string base) : base_(std::move(base)) {}
  template <class F>
  std::uint64_t count(F&& region) {
    CALLGRIND_TOGGLE_COLLECT;
    region();
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS;
    const std::string path = base_ + "." + std::to_string(++dumps_);
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("summary:", 0) == 0) {
        in.close();
        std::remove(path.c_str());
        return std::stoull(line.substr(8));
      }
    throw std::runtime_error("no instruction count in callgrind dump " + path +
                             " (is this process running under valgrind --tool=callgrind?)");
  }

 private:
  std::string base_;
  int dumps_ = 0;
};

struct BoundOptions {
  double margin = 0.10;  // bound = formula x (1 + margin)
  bool check = false;
  std::string callgrind_base;  // set in the process under callgrind
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

template <class Cfg>
int bound(const std::string& model_path, const mf::apps::DemoSet& demos, int pushes, int plans, const BoundOptions& opt) {
  using T = typename Cfg::Scalar;
  constexpr int S = Cfg::kSamples, NT = Cfg::kSteps, NO = Cfg::kObstacles;
  Runtime<Cfg> rt;
  if (!rt.load(model_path)) return 2;
  auto& [file, model, rec, planner, plan, predictor, prediction] = rt;
  mf::RecognizerOptions worst;  // every grid sample computed (the rest gate off)
  worst.rest_gate = mf::RestGate::kOff;
  if (rec->bind(*model, worst) != mf::Status::kOk || planner->bind(*model) != mf::Status::kOk ||
      predictor->bind(*model) != mf::Status::kOk) {
    std::fprintf(stderr, "motionflow-bench: %s: the bound needs a model with planning sections\n", model_path.c_str());
    return 2;
  }
  RegionCounter counter(opt.callgrind_base);
  const double f = 1.0 + opt.margin;
  bool ok = true;
  const auto fail = [&ok](const char* what) {
    std::printf("CHECK FAILED: %s\n", what);
    ok = false;
  };
  const mf::Model<Cfg>& m = *model;
  long sum_c2 = 0, sum_d2 = 0;
  for (int k = 0; k < m.num_clusters; ++k) sum_c2 += static_cast<long>(m.cluster[k].n) * m.cluster[k].n;
  for (int i = 0; i < m.num_demos; ++i) sum_d2 += static_cast<long>(m.demo[i].n) * m.demo[i].n;
  std::printf("model %s (%s): window %d of kWindow %d, K = %d clusters (sum of n^2 %ld), M = %d demos (sum of n^2 %ld), "
              "N_U = %d inducing points, S = %d, T = %d, J = %d, %d obstacle slots\n",
              model_path.c_str(), sizeof(T) == 8 ? "double" : "float", rec->window(), Cfg::kWindow, m.num_clusters, sum_c2, m.num_demos,
              sum_d2, m.num_inducing, S, NT, planner->chain().joints(), NO);

  // ---- One recognizer update = push + demo weights; a push emits n grid samples (n <= L). ----
  std::vector<Eigen::Vector3d> pos;
  for (const auto& d : demos.demos)
    for (const auto& h : d.h) pos.push_back(h);
  if (pos.empty()) {
    std::fprintf(stderr, "motionflow-bench: no hand samples in the demos\n");
    return 2;
  }
  // The window in use fills first (the most work per grid sample); one push may emit up to
  // kWindow grid samples (a longer gap restarts the motion: Recognizer::push).
  const int L = Cfg::kWindow;
  std::size_t next = 0;
  T w[Cfg::kDemos];
  rec->reset();
  // A push that emits exactly n grid samples: its time is n grid steps after the newest one.
  const auto push_steps = [&](int n) {
    const double t = static_cast<double>(rec->grid_samples() - 1 + static_cast<std::uint64_t>(n)) * m.dt;
    const std::uint64_t before = rec->grid_samples();
    rec->push_vec(t, pos[next++ % pos.size()]);
    rec->demo_weights(w);
    return static_cast<int>(rec->grid_samples() - before);
  };
  rec->push_vec(0.0, pos[next++]);
  for (int i = 0; rec->window_count() < rec->window(); ++i)
    if (push_steps(1) != 1 || i > 100 * L) {
      std::fprintf(stderr, "motionflow-bench: the demos' hand samples do not fill the recognition window (%d of %d)\n",
                   rec->window_count(), rec->window());
      return 2;
    }
  std::vector<double> typical;
  int emitted = 0;
  for (int i = 0; i < pushes; ++i) {
    const double c = static_cast<double>(counter.count([&] { emitted = push_steps(1); }));
    if (emitted != 1) fail("a typical push did not emit exactly one grid sample");
    typical.push_back(c);
  }
  const int n2 = L / 2 > 1 ? L / 2 : 2;
  double u1 = 0, u2 = 0, uw = 0;
  int e1 = 0, e2 = 0, ew = 0;
  u1 = static_cast<double>(counter.count([&] { e1 = push_steps(1); }));
  u2 = static_cast<double>(counter.count([&] { e2 = push_steps(n2); }));
  uw = static_cast<double>(counter.count([&] { ew = push_steps(L); }));
  if (e1 != 1 || e2 != n2 || ew != L || rec->restarted()) fail("the calibration or worst-case pushes did not emit 1, L/2 and L grid samples");
  const double G = (u2 - u1) / (n2 - 1), A = u1 - G;
  const double update_formula = A + L * G, update_bound = f * update_formula;
  std::printf("\nrecognizer update (push + demo weights), worst case: a push of n = kWindow = %d grid samples, "
              "window of %d full, rest gate off\n", L, rec->window());
  std::printf("  formula a + n G: G = %.0f instructions per grid sample (K + M GP predictions: %.1f per point^2), "
              "a = %.0f per push; measured from n = 1 (%.0f) and n = %d (%.0f)\n",
              G, G / static_cast<double>(sum_c2 + sum_d2), A, u1, n2, u2);
  std::printf("  formula at n = %d: %.0f; bound (x %.2f): %.0f\n", L, update_formula, f, update_bound);
  std::printf("  measured worst: %.0f (%.2f %% of the formula; the bound is %.1f %% above it)\n", uw,
              100.0 * uw / update_formula, 100.0 * (update_bound - uw) / uw);
  std::printf("  typical (%d pushes at the model rate, 1 grid sample each): median %.0f, max %.0f\n", pushes,
              median_of(typical), *std::max_element(typical.begin(), typical.end()));
  if (uw > update_bound) fail("the worst-case update exceeds its bound");

  if (plans <= 0) return ok || !opt.check ? 0 : 1;
  // ---- One replan: F + R V + E T (u N_A + o O), E = [w_R = 0] + R (S + 1) + [O > 0]. ----
  auto request = [&](std::size_t k) { return replan_request(*rec, *predictor, *prediction, *planner, demos, k, w); };
  const auto count_plan = [&](const mf::PlanRequest<Cfg>& rq) {
    return static_cast<double>(counter.count([&] { planner->plan(rq, plan.get()); }));
  };
  const int NU = m.num_inducing;
  // Typical replans: the model's reward weight (as the node runs), and the paper's w_R = 1
  // (one sampling round).
  std::vector<double> typ, typ1;
  int na_min = NU + 1, na_max = 0, k_min = 0, typ_not_ok = 0, typ_rounds = 0;
  for (int k = 0; k < plans; ++k) {
    auto tq = request(static_cast<std::size_t>(k));
    typ.push_back(count_plan(tq));
    typ_not_ok += plan->status != mf::Status::kOk;
    typ_rounds = std::max(typ_rounds, plan->rounds);
    tq.reward_weight = T(1);
    typ1.push_back(count_plan(tq));
    typ_not_ok += plan->status != mf::Status::kOk;
    const int na = planner->num_active();
    na_max = std::max(na_max, na);
    if (na < na_min) na_min = na, k_min = k;
  }
  // Calibration on the request with the fewest active points, rounds and evaluations set by the
  // reward weight and the obstacles: a (its own active set, w_R = 1: 1 round), b (every point,
  // w_R = 1), c (every point, w_R = 0, no obstacle: the prior's evaluation only), d (every
  // point, w_R = 0, enclosing obstacles, 1 round: prior + S + 1 + fallback evaluations).
  auto rq = request(static_cast<std::size_t>(k_min));
  rq.reward_weight = T(1);
  const double ca = count_plan(rq);
  rq.every_inducing = true;
  const double cb = count_plan(rq);
  rq.reward_weight = T(0);
  const double cc = count_plan(rq);
  mf::apps::make_worst_case(rq);
  const int R = rq.max_rounds;  // the default request's (PlanRequest::max_rounds)
  rq.max_rounds = 1;
  const double cd = count_plan(rq);
  const double u = na_min < NU ? (cb - ca) / (static_cast<double>(S + 1) * NT * (NU - na_min)) : 0.0;
  const double F = cc - NT * u * NU;
  const double V = cb - cc - static_cast<double>(S) * NT * u * NU;
  const double o = (cd - F - V - static_cast<double>(S + 3) * NT * u * NU) / (static_cast<double>(S + 3) * NT * NO);
  const auto formula = [&](int na, int obstacles, int rounds, bool zero_weight) {
    const double E = (zero_weight ? 1.0 : 0.0) + static_cast<double>(rounds) * (S + 1) + (obstacles > 0 ? 1.0 : 0.0);
    return F + rounds * V + E * NT * (u * na + o * obstacles);
  };
  const double plan_formula = formula(NU, NO, R, true), plan_bound = f * plan_formula;
  // The worst case on the first few requests (its cost still varies a little with the data).
  double cw = 0;
  bool worst_ok = true;
  const int nw = std::min(plans, 3) > 1 ? std::min(plans, 3) : 1;
  for (int k = 0; k < nw; ++k) {
    auto wq = request(static_cast<std::size_t>(k));
    mf::apps::make_worst_case(wq);
    cw = std::max(cw, count_plan(wq));
    worst_ok = worst_ok && planner->num_active() == NU && plan->rounds == R && plan->status == mf::Status::kObstacleNotCleared;
  }
  std::printf("\nreplan, worst case: every inducing point (N_A = N_U = %d), w_R = 0, %d enclosing obstacles, %d rounds, "
              "fallback hold\n", NU, NO, R);
  std::printf("  formula F + R V + E T (u N_A + o O), E = [w_R = 0] + R (S + 1) + [O > 0] path evaluations of T steps:\n");
  std::printf("    u = %.1f per active inducing point per evaluated step (replan %d: N_A %d vs %d)\n", u, k_min, na_min, NU);
  std::printf("    o = %.1f per obstacle per evaluated step (4 arm points), V = %.0f per round (S sample paths drawn, FK of "
              "S x T steps, weights), F = %.0f fixed (IK of the target and the prior path)\n", o, V, F);
  std::printf("    measured from replan %d: own active set, w_R = 1: %.0f; every point, w_R = 1: %.0f; w_R = 0: %.0f; "
              "w_R = 0 with %d enclosing obstacles, 1 round: %.0f\n", k_min, ca, cb, cc, NO, cd);
  std::printf("  formula at N_A = %d, O = %d, R = %d, w_R = 0: %.0f; bound (x %.2f): %.0f\n", NU, NO, R, plan_formula, f,
              plan_bound);
  std::printf("  measured worst (max over %d requests): %.0f (%.2f %% of the formula; the bound is %.1f %% above it)\n", nw, cw,
              100.0 * cw / plan_formula, 100.0 * (plan_bound - cw) / cw);
  std::printf("  typical (%d requests, 60 %% of a test demo observed, no obstacle, N_A %d to %d, %d of %d not kOk):\n", plans,
              na_min, na_max, typ_not_ok, 2 * plans);
  std::printf("    model's w_R = %g (up to %d rounds): median %.0f, max %.0f\n", static_cast<double>(m.reward_weight), typ_rounds,
              median_of(typ), *std::max_element(typ.begin(), typ.end()));
  std::printf("    the paper's w_R = 1 (1 round): median %.0f, max %.0f\n", median_of(typ1),
              *std::max_element(typ1.begin(), typ1.end()));
  typ.insert(typ.end(), typ1.begin(), typ1.end());
  if (!worst_ok) fail("the worst-case replan did not evaluate every inducing point and take every round");
  if (cw > plan_bound) fail("the worst-case replan exceeds its bound");
  if (cw < *std::max_element(typ.begin(), typ.end())) fail("a typical replan cost more than the worst case");
  if (uw < *std::max_element(typical.begin(), typical.end())) fail("a typical update cost more than the worst case");
  return ok || !opt.check ? 0 : 1;
}

// Runs this program again under callgrind with the same arguments (the --bound regions need
// it); returns its exit code, 77 if valgrind cannot be started.
int rerun_under_callgrind(int argc, char** argv) {
  char dir[] = "/tmp/motionflow-bench-XXXXXX";
  if (mkdtemp(dir) == nullptr) {
    std::fprintf(stderr, "motionflow-bench: cannot create a directory for the callgrind dumps in /tmp: %s\n", std::strerror(errno));
    return 2;
  }
  const std::string base = std::string(dir) + "/cg";
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) {
    std::fprintf(stderr, "motionflow-bench: cannot read /proc/self/exe: %s\n", std::strerror(errno));
    return 2;
  }
  self[len] = '\0';
  std::vector<std::string> args = {"valgrind", "--tool=callgrind", "--collect-atstart=no", "-q", "--callgrind-out-file=" + base, self};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  args.emplace_back("--callgrind-base");
  args.push_back(base);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  std::fflush(stdout);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "valgrind", nullptr, nullptr, cargs.data(), environ);
  int code = 77;
  if (rc != 0) {
    std::printf("motionflow-bench: --bound needs valgrind (callgrind) to count instructions: cannot start valgrind: %s\n",
                std::strerror(rc));
  } else {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    code = WIFEXITED(status) ? WEXITSTATUS(status) : 2;
    // valgrind itself missing from a wrapper script, or the tool missing: also a skip.
    if (code == 127 || code == 126) code = 77;
  }
  // The final dump, and any region dump a failed run left behind.
  if (DIR* d = opendir(dir)) {
    while (const dirent* e = readdir(d))
      if (std::strncmp(e->d_name, "cg", 2) == 0) std::remove((std::string(dir) + "/" + e->d_name).c_str());
    closedir(d);
  }
  rmdir(dir);
  return code;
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
    if (bound_mode) {
      return mcu ? bound<mf::McuFloat>(model, demos, pushes, plans, bopt)
                 : fl ? bound<mf::SbcFloat>(model, demos, pushes, plans, bopt) : bound<mf::SbcDouble>(model, demos, pushes, plans, bopt);
    }
    return mcu ? run<mf::McuFloat>(model, demos, pushes, plans, callgrind)
               : fl ? run<mf::SbcFloat>(model, demos, pushes, plans, callgrind) : run<mf::SbcDouble>(model, demos, pushes, plans, callgrind);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motionflow-bench: %s\n", e.what());
    return 2;
  }
}
