// motionflow-count: instruction counts of the run-time path on a target without valgrind or a PMU
// (aarch64 under qemu-user): it runs regions of work between two marker calls, mf_count_begin()
// and mf_count_end() (one `ret` each, in assembly below), and toolchains/count/count-aarch64.sh counts
// the guest instructions executed between them from QEMU's exec log (-singlestep: one
// instruction per translation block; -d exec,nochain: one log line per executed block). A region's
// count is every instruction after mf_count_begin returns, up to the call of mf_count_end (that
// `bl` not counted: an empty region counts 0). Desktop code (heap, exceptions, printf); figures,
// not a pass/fail test.
//
//   motionflow-count calib N          one region: a hand-written loop (mf_count_calib) of
//                                     2 N + 1 instructions (its listing below); then an empty region
//   motionflow-count update [--float] [--model FILE] [--demos FILE] [--pushes N]
//                                     N regions (default 300): one recognizer update each (push +
//                                     descriptor + demo weights), the rest gate off so every sample
//                                     is computed (motionflow-bench --callgrind, dump 1)
//   motionflow-count replan [--float] [--model FILE] [--demos FILE]
//                                     one region: one replan at the paper's reward weight 1 (one
//                                     sampling round), request 0 of motionflow-bench (dump 5)
//
// Natively it runs the same work without counting (the markers are plain functions there). Exit 2
// for bad arguments or files.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "bench/bench_common.hpp"
#include "common/demos_csv.hpp"

extern "C" {
void mf_count_begin();
void mf_count_end();
void mf_count_calib(unsigned long n);  // n >= 1
}

#if defined(__aarch64__)
// mf_count_calib(n): saves x19/x30, calls mf_count_begin, then inside the region: mov (1) and
// subs + b.ne n times (2 n) = 2 n + 1 instructions before the bl of mf_count_end.
asm(R"(
  .text
  .p2align 4
  .globl mf_count_begin
  .type mf_count_begin, %function
mf_count_begin:
  ret
  .size mf_count_begin, .-mf_count_begin
  .p2align 4
  .globl mf_count_end
  .type mf_count_end, %function
mf_count_end:
  ret
  .size mf_count_end, .-mf_count_end
  .p2align 4
  .globl mf_count_calib
  .type mf_count_calib, %function
mf_count_calib:
  stp x19, x30, [sp, #-16]!
  mov x19, x0
  bl mf_count_begin
  mov x0, x19
1:
  subs x0, x0, #1
  b.ne 1b
  bl mf_count_end
  ldp x19, x30, [sp], #16
  ret
  .size mf_count_calib, .-mf_count_calib
)");
#else
extern "C" {
__attribute__((noinline)) void mf_count_begin() { asm volatile(""); }
__attribute__((noinline)) void mf_count_end() { asm volatile(""); }
__attribute__((noinline)) void mf_count_calib(unsigned long n) {
  mf_count_begin();
  for (volatile unsigned long i = n; i > 0; i = i - 1) {
  }
  mf_count_end();
}
}
#endif

namespace {

using namespace mf::bench;

template <class Cfg>
int run(const std::string& what, const std::string& model_path, const mf::apps::DemoSet& demos, int pushes) {
  using T = typename Cfg::Scalar;
  Runtime<Cfg> rt;
  if (!rt.load(model_path)) return 2;
  auto& [file, model, rec, planner, plan, predictor, prediction] = rt;
  T w[Cfg::kDemos];
  if (what == "update") {
    // The stream of motionflow-bench: the test demos one after another at the model rate.
    std::vector<double> ts;
    std::vector<Eigen::Vector3d> ps;
    mf::bench::model_rate_stream(demos, model->rate, pushes, &ts, &ps);
    mf::RecognizerOptions worst;
    worst.rest_gate = mf::RestGate::kOff;
    rec->bind(*model, worst);
    rec->reset();
    for (int i = 0; i < pushes; ++i) {
      mf_count_begin();
      rec->push_vec(ts[static_cast<std::size_t>(i)], ps[static_cast<std::size_t>(i)]);
      rec->demo_weights(w);
      mf_count_end();
    }
    std::printf("motionflow-count: %d recognizer updates (%s, rest gate off), descriptor[0] %.17g\n", pushes,
                sizeof(T) == 8 ? "double" : "float", static_cast<double>(rec->descriptor()[0]));
    return 0;
  }
  rec->bind(*model);
  if (planner->bind(*model) != mf::Status::kOk || predictor->bind(*model) != mf::Status::kOk) {
    std::fprintf(stderr, "motionflow-count: %s: the model has no planner or predictor\n", model_path.c_str());
    return 2;
  }
  auto rq = replan_request(*rec, *predictor, *prediction, *planner, demos, 0, w);
  rq.reward_weight = T(1);
  mf_count_begin();
  const mf::Status s = planner->plan(rq, plan.get());
  mf_count_end();
  std::printf("motionflow-count: one replan at w_R = 1 (%s, S = %d, T = %d): status %d, %d rounds, N_A = %d of %d, q[T-1][0] %.17g\n",
              sizeof(T) == 8 ? "double" : "float", Cfg::kSamples, Cfg::kSteps, static_cast<int>(s), plan->rounds,
              planner->num_active(), model->num_inducing, static_cast<double>(plan->q[Cfg::kSteps - 1][0]));
  return s == mf::Status::kOk ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage =
      "usage: motionflow-count calib N | motionflow-count update|replan [--float] [--model FILE] [--demos FILE] [--pushes N]\n";
  if (argc < 2) {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  const std::string what = argv[1];
  if (what == "calib") {
    char* end = nullptr;
    const long n = argc == 3 ? std::strtol(argv[2], &end, 10) : 0;
    if (argc != 3 || *end != '\0' || n < 1 || n > 100000000) {
      std::fprintf(stderr, "motionflow-count: calib needs N in 1 to 100000000\n%s", usage);
      return 2;
    }
    mf_count_calib(static_cast<unsigned long>(n));
    mf_count_begin();
    mf_count_end();
#if defined(__aarch64__)
    std::printf("motionflow-count: calibration loop, expected %ld instructions, then an empty region (0)\n", 2 * n + 1);
#else
    std::printf("motionflow-count: calibration loop (a C loop here: the 2 N + 1 holds for the aarch64 listing only)\n");
#endif
    return 0;
  }
  if (what != "update" && what != "replan") {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  std::string model, demos_path;
  bool fl = false;
  int pushes = 300;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--float") {
      fl = true;
    } else if ((a == "--model" || a == "--demos" || a == "--pushes") && i + 1 < argc) {
      const std::string v = argv[++i];
      if (a == "--model") model = v;
      else if (a == "--demos") demos_path = v;
      else {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || n < 1 || n > 1000000) {
          std::fprintf(stderr, "motionflow-count: --pushes: not a whole number in 1 to 1000000: '%s'\n", v.c_str());
          return 2;
        }
        pushes = static_cast<int>(n);
      }
    } else {
      std::fprintf(stderr, "%s", usage);
      return 2;
    }
  }
  const std::string src = MF_SOURCE_DIR;
  if (model.empty()) model = src + "/fixtures/models/" + (fl ? "baxter-sbc-float.mfm" : "baxter-sbc-double.mfm");
  if (demos_path.empty()) demos_path = src + "/fixtures/demos/test.csv";
  try {
    const auto demos = mf::apps::read_demos_csv(demos_path, mf::apps::ReadOptions{false, 2});  // hand samples only
    return fl ? run<mf::SbcFloat>(what, model, demos, pushes) : run<mf::SbcDouble>(what, model, demos, pushes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "motionflow-count: %s\n", e.what());
    return 2;
  }
}
