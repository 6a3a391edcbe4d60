// motionflow-bench --bound: the worst-case instruction bound of one recognizer update and one
// replan for the model (docs/architecture.md "Cost"): the formula's constants measured on
// calibration calls, its value for the model's sizes, the bound (formula x (1 + margin), margin
// 0.10 unless --margin), next to the measured worst case (a push of a whole window of grid
// samples; a replan with every inducing point, every obstacle slot and every round,
// apps/common/worst_case.hpp) and the median / maximum of --pushes typical updates and --plans
// typical replans. Beside them: the arithmetic work of each (bench_common.hpp) and the measured
// instructions per unit of it, and the typical replans at the paper's w_R = 1 with the planner's
// skipping of negligible inducing points (the default) and with every inducing point (the exact
// reference, PlanRequest::every_inducing), with the largest joint difference of the two plans.
// Counts come from callgrind (this process runs under it: rerun_under_callgrind) and are read
// from each region's dump.
#include "bench/bound.hpp"

#include <valgrind/callgrind.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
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

#include "common/error.hpp"
#include "common/worst_case.hpp"

namespace mf::bench {

namespace {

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
    throw apps::Error("no instruction count in callgrind dump " + path +
                             " (is this process running under valgrind --tool=callgrind?)");
  }

 private:
  std::string base_;
  int dumps_ = 0;
};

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
  const UpdateWork uwork = update_work(m);
  const int nj = planner->chain().joints();
  constexpr int lanes = lanes128<Cfg>();
  std::printf("model %s (%s): window %d of kWindow %d, K = %d clusters (sum of n^2 %ld), M = %d demos (sum of n^2 %ld), "
              "N_U = %d inducing points, S = %d, T = %d, J = %d, %d obstacle slots\n",
              model_path.c_str(), sizeof(T) == 8 ? "double" : "float", rec->window(), Cfg::kWindow, m.num_clusters, sum_c2, m.num_demos,
              sum_d2, m.num_inducing, S, NT, nj, NO);
  std::printf("GP sizes: %s; %s\n", describe(uwork.clusters, "cluster GPs", Cfg::kClusterPoints).c_str(),
              describe(uwork.demos, "demo GPs", Cfg::kDemoPoints).c_str());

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
  // The arithmetic work next to the measured figures (bench_common.hpp).
  std::printf("  arithmetic work per grid sample: %.0f multiply-adds (sum over the K + M GPs of n (n + 1) / 2 + n (2 D + 1)) "
              "+ %.0f exponentials; at %d lanes (128-bit vectors): %.0f instructions\n",
              uwork.madds, uwork.exps, lanes, uwork.madds / lanes);
  const auto update_ratio = [&](const char* what, double measured, int samples) {
    const double madds = uwork.madds * samples;
    std::printf("  %-32s %10.0f instructions = %6.2f per multiply-add, %6.1f x the %d-lane bound\n", what, measured,
                measured / madds, measured * lanes / madds, lanes);
  };
  update_ratio("typical, median (1 grid sample):", median_of(typical), 1);
  update_ratio("typical, worst (1 grid sample):", max_of(typical), 1);
  char wl[64];
  std::snprintf(wl, sizeof wl, "worst case (%d grid samples):", L);
  update_ratio(wl, uw, L);
  if (uw > update_bound) fail("the worst-case update exceeds its bound");

  if (plans <= 0) return ok || !opt.check ? 0 : 1;
  // ---- One replan: F + R V + E T (u N_A + o O), E = R (S + 1) + [O > 0] (w_R > 0). ----
  auto request = [&](std::size_t k) { return replan_request(*rec, *predictor, *prediction, *planner, demos, k, w); };
  const auto count_plan = [&](const mf::PlanRequest<Cfg>& rq) {
    return static_cast<double>(counter.count([&] { planner->plan(rq, plan.get()); }));
  };
  const int NU = m.num_inducing;
  // Typical replans: the model's reward weight (as the node runs), and the paper's w_R = 1
  // (one sampling round).
  // Each w_R = 1 replan again with every inducing point (the exact reference): its cost and the
  // largest joint difference of the two plans.
  std::vector<double> typ, typ1, typ1x, nas;
  int na_min = NU + 1, na_max = 0, k_min = 0, typ_not_ok = 0, typ_rounds = 0, exact_not_ok = 0;
  double qdiff = 0;
  auto kept = std::make_unique<mf::Plan<Cfg>>();
  for (int k = 0; k < plans; ++k) {
    auto tq = request(static_cast<std::size_t>(k));
    typ.push_back(count_plan(tq));
    typ_not_ok += plan->status != mf::Status::kOk;
    typ_rounds = std::max(typ_rounds, plan->rounds);
    tq.reward_weight = T(1);
    typ1.push_back(count_plan(tq));
    typ_not_ok += plan->status != mf::Status::kOk;
    const int na = planner->num_active();
    nas.push_back(na);
    na_max = std::max(na_max, na);
    if (na < na_min) na_min = na, k_min = k;
    *kept = *plan;
    tq.every_inducing = true;
    typ1x.push_back(count_plan(tq));
    exact_not_ok += plan->status != mf::Status::kOk;
    qdiff = std::max(qdiff, plan_difference(*kept, *plan, nj));
  }
  // Calibration on the request with the fewest active points, rounds and evaluations set by the
  // reward weight and the obstacles: a (its own active set, w_R = 1: 1 round), b (every point,
  // w_R = 1), c (every point, w_R = 0, no obstacle: the prior's evaluation only), d (the worst
  // case, w_R = 1, with 1 round: S + 1 + fallback evaluations).
  auto rq = request(static_cast<std::size_t>(k_min));
  rq.full_grp_factor = true;  // the worst case's sampling cost in every calibration call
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
  const double o = (cd - F - V - static_cast<double>(S + 2) * NT * u * NU) / (static_cast<double>(S + 2) * NT * NO);
  const auto formula = [&](int na, int obstacles, int rounds) {
    const double E = static_cast<double>(rounds) * (S + 1) + (obstacles > 0 ? 1.0 : 0.0);
    return F + rounds * V + E * NT * (u * na + o * obstacles);
  };
  const double plan_formula = formula(NU, NO, R), plan_bound = f * plan_formula;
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
  std::printf("\nreplan, worst case: every inducing point (N_A = N_U = %d), w_R = 1, %d enclosing obstacles, %d rounds, "
              "fallback hold\n", NU, NO, R);
  std::printf("  formula F + R V + E T (u N_A + o O), E = R (S + 1) + [O > 0] path evaluations of T steps:\n");
  std::printf("    u = %.1f per active inducing point per evaluated step (replan %d: N_A %d vs %d)\n", u, k_min, na_min, NU);
  std::printf("    o = %.1f per obstacle per evaluated step (4 arm points), V = %.0f per round (S sample paths drawn, FK of "
              "S x T steps, weights), F = %.0f fixed (IK of the target and the prior path)\n", o, V, F);
  std::printf("    measured from replan %d: own active set, w_R = 1: %.0f; every point, w_R = 1: %.0f; w_R = 0: %.0f; "
              "w_R = 1 with %d enclosing obstacles, 1 round: %.0f\n", k_min, ca, cb, cc, NO, cd);
  std::printf("  formula at N_A = %d, O = %d, R = %d: %.0f; bound (x %.2f): %.0f\n", NU, NO, R, plan_formula, f,
              plan_bound);
  std::printf("  measured worst (max over %d requests): %.0f (%.2f %% of the formula; the bound is %.1f %% above it)\n", nw, cw,
              100.0 * cw / plan_formula, 100.0 * (plan_bound - cw) / cw);
  std::printf("  typical (%d requests, 60 %% of a test demo observed, no obstacle, N_A %d to %d, %d of %d not kOk):\n", plans,
              na_min, na_max, typ_not_ok, 2 * plans);
  std::printf("    model's w_R = %g (up to %d rounds): median %.0f, max %.0f\n", static_cast<double>(m.reward_weight), typ_rounds,
              median_of(typ), *std::max_element(typ.begin(), typ.end()));
  std::printf("    the paper's w_R = 1 (1 round): median %.0f, max %.0f\n", median_of(typ1),
              *std::max_element(typ1.begin(), typ1.end()));
  // The w_R = 1 replans (one sampling round) against their arithmetic work, default and exact.
  const ReplanWork one = replan_work<Cfg>(1, nj), all = replan_work<Cfg>(NU, nj);
  std::printf("\nreplan at w_R = 1 (one sampling round, no obstacle), %d requests: the default (negligible inducing points "
              "skipped) beside the exact reference (every_inducing, N_A = N_U = %d)\n", plans, NU);
  std::printf("  arithmetic work per round: S T N_A = %.0f x N_A reward exponentials (N_A %.0f / %.0f / %.0f, min / median / "
              "max), S J T^2 / 2 = %.0f multiply-adds (GRP samples), S T = %.0f forward kinematics\n",
              one.exps, *std::min_element(nas.begin(), nas.end()), median_of(nas), max_of(nas), one.madds, one.fk);
  const auto per = [](const std::vector<double>& instr, const std::vector<double>& count) {
    std::vector<double> r;
    for (std::size_t i = 0; i < instr.size(); ++i) r.push_back(instr[i] / count[i]);
    return r;
  };
  std::vector<double> exps_default, exps_exact, madds(typ1.size(), one.madds), fks(typ1.size(), one.fk);
  for (double na : nas) exps_default.push_back(one.exps * na);
  exps_exact.assign(typ1.size(), all.exps);
  const auto row = [](const char* what, const std::vector<double>& a, const std::vector<double>& b, int digits) {
    std::printf("  %-28s default: median %12.*f, worst %12.*f | exact: median %12.*f, worst %12.*f\n", what, digits,
                median_of(a), digits, max_of(a), digits, median_of(b), digits, max_of(b));
  };
  row("instructions", typ1, typ1x, 0);
  row("per reward exponential", per(typ1, exps_default), per(typ1x, exps_exact), 1);
  row("per GRP multiply-add", per(typ1, madds), per(typ1x, madds), 1);
  row("per forward kinematics", per(typ1, fks), per(typ1x, fks), 1);
  std::printf("  plans: max |q_default - q_exact| = %.3g (rad or m, every step and joint of %d requests; %d exact not kOk)\n",
              qdiff, plans, exact_not_ok);
  typ.insert(typ.end(), typ1x.begin(), typ1x.end());
  typ.insert(typ.end(), typ1.begin(), typ1.end());
  if (!worst_ok) fail("the worst-case replan did not evaluate every inducing point and take every round");
  if (cw > plan_bound) fail("the worst-case replan exceeds its bound");
  if (cw < *std::max_element(typ.begin(), typ.end())) fail("a typical replan cost more than the worst case");
  if (uw < *std::max_element(typical.begin(), typical.end())) fail("a typical update cost more than the worst case");
  return ok || !opt.check ? 0 : 1;
}

}  // namespace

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


int run_bound(Preset preset, const std::string& model_path, const mf::apps::DemoSet& demos, int pushes, int plans,
              const BoundOptions& opt) {
  switch (preset) {
    case Preset::kMcuFloat: return bound<mf::McuFloat>(model_path, demos, pushes, plans, opt);
    case Preset::kSbcFloat: return bound<mf::SbcFloat>(model_path, demos, pushes, plans, opt);
    case Preset::kSbcDouble: break;
  }
  return bound<mf::SbcDouble>(model_path, demos, pushes, plans, opt);
}

}  // namespace mf::bench
