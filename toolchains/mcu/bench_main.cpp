// mf_mcu_bench: instruction counts of the run-time path on the Cortex-M7 image (QEMU mps2-an500).
//
// A benchmark, not a timed test: it prints figures and fails only if it did not run correctly
// (a call returned an unexpected status) or if the counter's calibration is not exact.
//
// How it counts. QEMU does not model the DWT cycle counter and this machine has no PMU, so the
// image is run with `-icount shift=7` (ctest `mcu_bench`): QEMU's virtual clock then advances
// exactly 2^7 = 128 ns per guest instruction executed, and nothing else moves it (the image never
// sleeps; semihosting calls are single instructions). The MPS2 FPGAIO block's 32-bit COUNTER
// (0x40028018; QEMU's mps2-fpgaio, PRESCALE 0 after reset) counts the virtual clock at the board's
// 25 MHz, one tick per 40 ns, i.e. 3.2 ticks per instruction; an interval of n instructions reads
// as floor-difference ticks within (3.2 n - 1, 3.2 n + 1), so round(ticks x 5 / 16) is n exactly
// (error under 0.32 instruction before rounding): the resolution is one instruction. An interval
// is at most 2^32 ticks = 1.34 G instructions (171.8 s of virtual time); the CLK1HZ register
// (the same virtual clock in seconds) is read around every interval and a longer one fails the
// run. These are QEMU's guest instructions (an IT block's skipped instructions count, an LDM is
// one), not Cortex-M7 cycles (the M7 dual-issues; its memories' wait states are not modelled).
//
// Calibration (printed first, checked, fails the run if wrong): hand-written loops of n = 1,000,
// 100,000 and 1,000,000 iterations of `subs; bne` between two COUNTER loads (mf_mcu_calib_loop
// below: 2n + 4 instructions after the first load up to and including the second one, see
// `arm-none-eabi-objdump -d --disassemble=mf_mcu_calib_loop mf_mcu_bench.elf`) must read back as
// exactly 2n + 4; SysTick (the Cortex-M7's core timer, CLKSOURCE = the 25 MHz CPU clock, 24 bits)
// read inside the same interval must read back as exactly its 2n + 2 (for the loops that fit its
// 24 bits: 5.2 M instructions). The empty interval (two COUNTER reads back to back in C++) is
// measured and subtracted from every figure.
//
// The workload is mf_mcu_demo's (mcu_main.cpp): the Manipulator-X MCU model linked into flash
// (mcu_data.hpp, preset mf::McuFloat), every test demo's hand streamed through mf::Recognizer,
// reset per demo. Per sample, the "update" is Recognizer::push (which computes the descriptor)
// + Recognizer::demo_weights, as motionflow-bench defines it; the stream is run twice: with the
// model's rest gate (what the controller runs) and with the gate off (every sample computed, the
// worst case of the stream). At each plan golden's sample count (60 % observed) one partner
// prediction and one plan from the rest posture with the golden's seed and reward weight (the
// model's and the paper's w = 1), as mcu_demo makes them; their statuses must be the golden's.
// Prints median (lower middle) and maximum over the samples / plans. The counts are deterministic
// (ctest runs the image twice and compares the outputs).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "mcu_data.hpp"
#include "mcu_workspace.hpp"
#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

// The calibration loop: defined in assembly below (its instructions are the ones counted).
extern "C" void mf_mcu_calib_loop(std::uint32_t n, std::uint32_t* out);

// out[0], out[1]: COUNTER before and after; out[2], out[3]: SysTick's current value before and
// after. After the first COUNTER load up to and including the second: ldr, mov, n x (subs, bne),
// ldr, ldr = 2n + 4 instructions (numbered on the right); after the first SysTick load up to and
// including the second: mov, n x (subs, bne), ldr = 2n + 2.
__asm__(
    "  .section .text.mf_mcu_calib_loop,\"ax\",%progbits\n"
    "  .global mf_mcu_calib_loop\n"
    "  .type mf_mcu_calib_loop, %function\n"
    "  .thumb_func\n"
    "mf_mcu_calib_loop:\n"
    "  push {r4, r5, r6, r7}\n"
    "  ldr r2, =0x40028018\n"  // FPGAIO COUNTER
    "  ldr r3, =0xE000E018\n"  // SysTick CVR
    "  ldr r4, [r2]\n"         // COUNTER t0
    "  ldr r6, [r3]\n"         // SysTick s0            1
    "  mov r12, r0\n"          //                       2
    "1:\n"
    "  subs r12, r12, #1\n"    //                       2 + 2n (with bne)
    "  bne 1b\n"
    "  ldr r7, [r3]\n"         // SysTick s1            3 + 2n
    "  ldr r5, [r2]\n"         // COUNTER t1            4 + 2n
    "  str r4, [r1]\n"
    "  str r5, [r1, #4]\n"
    "  str r6, [r1, #8]\n"
    "  str r7, [r1, #12]\n"
    "  pop {r4, r5, r6, r7}\n"
    "  bx lr\n"
    "  .ltorg\n"
    "  .size mf_mcu_calib_loop, .-mf_mcu_calib_loop\n"
    "  .text\n");

namespace {

using namespace mf_mcu;  // Cfg, T and the static run-time objects (mcu_workspace.hpp)

// QEMU mps2-an500: FPGAIO at 0x40028000 (COUNTER +0x18, CLK1HZ +0x10); SysTick in the SCS.
volatile std::uint32_t* const kCounter = reinterpret_cast<volatile std::uint32_t*>(0x40028018u);
volatile std::uint32_t* const kClk1Hz = reinterpret_cast<volatile std::uint32_t*>(0x40028010u);
volatile std::uint32_t* const kSystCsr = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
volatile std::uint32_t* const kSystRvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
volatile std::uint32_t* const kSystCvr = reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);

constexpr int kIcountShift = 7;  // must match the ctest's -icount shift=7
constexpr std::uint32_t kNsPerTick = 40;  // 25 MHz
constexpr std::uint32_t kNsPerInstruction = 1u << kIcountShift;
constexpr std::uint32_t kMaxIntervalSeconds = 160;  // below the counter's 171.8 s wrap

int g_failures = 0;
void check(bool cond, const char* what) {
  if (!cond) {
    ++g_failures;
    std::printf("  check failed: %s\n", what);
  }
}

// Instructions in `ticks` of COUNTER: round(ticks x 40 / 128).
std::uint32_t ticks_to_instructions(std::uint32_t ticks) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(ticks) * kNsPerTick + kNsPerInstruction / 2) /
                                    kNsPerInstruction);
}

std::uint32_t g_overhead = 0;  // the empty interval, subtracted
bool g_too_long = false;

// Instructions of f() between two COUNTER reads, less the empty interval's.
template <class F>
std::uint32_t count(F&& f) {
  const std::uint32_t s0 = *kClk1Hz;
  __asm__ volatile("" ::: "memory");
  const std::uint32_t a = *kCounter;
  __asm__ volatile("" ::: "memory");
  f();
  __asm__ volatile("" ::: "memory");
  const std::uint32_t b = *kCounter;
  __asm__ volatile("" ::: "memory");
  const std::uint32_t s1 = *kClk1Hz;
  if (s1 - s0 >= kMaxIntervalSeconds) g_too_long = true;
  const std::uint32_t n = ticks_to_instructions(b - a);
  return n >= g_overhead ? n - g_overhead : 0;
}

// "1,234,567" (newlib-nano's printf has no thousands separator nor %llu).
const char* grouped(std::uint32_t v, char (&buf)[16]) {
  char tmp[16];
  int n = 0, digits = 0;
  do {
    if (digits && digits % 3 == 0) tmp[n++] = ',';
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
    ++digits;
  } while (v);
  for (int i = 0; i < n; ++i) buf[i] = tmp[n - 1 - i];
  buf[n] = 0;
  return buf;
}

// Median (lower middle, as motionflow-bench) and maximum of v[0..n); sorts v.
void print_stats(const char* what, std::uint32_t* v, int n) {
  std::sort(v, v + n);
  char a[16], b[16], c[16];
  std::uint64_t sum = 0;
  for (int i = 0; i < n; ++i) sum += v[i];
  std::printf("  %s: %d runs, median %s, max %s, mean %s instructions\n", what, n, grouped(v[(n - 1) / 2], a),
              grouped(v[n - 1], b), grouped(static_cast<std::uint32_t>(sum / static_cast<std::uint64_t>(n)), c));
}

bool calibrate() {
  // SysTick: reload 2^24 - 1, clock source = the processor clock, no interrupt, enabled.
  *kSystRvr = 0x00FFFFFFu;
  *kSystCvr = 0;
  *kSystCsr = 0x5u;
  std::printf("  calibration: -icount shift=%d (%u ns per instruction), FPGAIO COUNTER at 25 MHz (%u ns per tick)\n",
              kIcountShift, static_cast<unsigned>(kNsPerInstruction), static_cast<unsigned>(kNsPerTick));
  bool ok = true;
  const std::uint32_t iterations[] = {1000u, 100000u, 1000000u};
  for (std::uint32_t n : iterations) {
    std::uint32_t r[4];
    mf_mcu_calib_loop(n, r);
    const std::uint32_t ticks = r[1] - r[0];
    const std::uint32_t expect = 2 * n + 4;  // after the first COUNTER load, up to the second
    const std::uint32_t got = ticks_to_instructions(ticks);
    const std::uint32_t systicks = (r[2] - r[3]) & 0x00FFFFFFu;  // a down-counter
    const std::uint32_t sys_expect = 2 * n + 2;                   // after the first SysTick load, up to the second
    const bool sys_fits = sys_expect * static_cast<std::uint64_t>(kNsPerInstruction) / kNsPerTick < 0x00FFFFFFu;
    const std::uint32_t sys_got = ticks_to_instructions(systicks);
    // The raw ticks are 3.2 x the instructions, +-1 by the phase of the virtual clock against the
    // 40 ns tick grid at the first read, which differs from run to run (the start of QEMU's virtual
    // clock is not fixed): checked, not printed, so that two runs print the same.
    const auto near = [](std::uint32_t t, std::uint32_t instr) {
      const std::int64_t d = static_cast<std::int64_t>(t) * kNsPerTick - static_cast<std::int64_t>(instr) * kNsPerInstruction;
      return d > -static_cast<std::int64_t>(kNsPerTick) && d < static_cast<std::int64_t>(kNsPerTick);
    };
    const bool counter_ok = got == expect && near(ticks, expect);
    const bool systick_ok = !sys_fits || (sys_got == sys_expect && near(systicks, sys_expect));
    std::printf("    loop of %lu iterations: %lu instructions from the disassembly, COUNTER read %lu (ticks within 1 of "
                "3.2 x: %s); SysTick: %lu expected, read %lu%s\n",
                static_cast<unsigned long>(n), static_cast<unsigned long>(expect), static_cast<unsigned long>(got),
                near(ticks, expect) ? "yes" : "NO", static_cast<unsigned long>(sys_expect),
                static_cast<unsigned long>(sys_got), sys_fits ? (systick_ok ? "" : " (WRONG)") : " (beyond its 24 bits: not compared)");
    ok = ok && counter_ok && systick_ok;
  }
  // The empty interval: what count() adds to every figure (subtracted below).
  g_overhead = 0;
  g_overhead = count([] {});
  std::printf("    empty interval (two COUNTER reads back to back): %lu instructions, subtracted from every figure\n",
              static_cast<unsigned long>(g_overhead));
  ok = ok && g_overhead > 0 && g_overhead < 16;
  // The same loop as a call measured by count(), as every figure below is: the function's 2n + 14
  // instructions (push .. bx lr) plus the caller's argument setup and bl.
  {
    std::uint32_t r[4];
    const std::uint32_t n = 1000u;
    const std::uint32_t c = count([&] { mf_mcu_calib_loop(n, r); });
    std::printf("    the 1000-iteration loop as a call through count(): %lu instructions (the function's %lu + the "
                "caller's argument setup and bl)\n",
                static_cast<unsigned long>(c), static_cast<unsigned long>(2 * n + 14));
    ok = ok && c >= 2 * n + 15 && c <= 2 * n + 22;
  }
  if (!ok)
    std::printf("  calibration FAILED: the counts are not exact (is the image run with -icount shift=%d? without "
                "-icount the virtual clock follows the host's)\n",
                kIcountShift);
  return ok;
}

constexpr int kMaxSamples = static_cast<int>(sizeof kSamples / sizeof kSamples[0]);
constexpr int kNumDemos = static_cast<int>(sizeof kDemos / sizeof kDemos[0]);
std::uint32_t g_update[kMaxSamples], g_push[kMaxSamples], g_weights[kMaxSamples];
std::uint32_t g_predict[kNumDemos * kPlanGoldens], g_plan_model[kNumDemos], g_plan_w1[kNumDemos];

// One pass over every test demo (reset per demo); with plans at the goldens' sample counts.
void stream(const mf::RecognizerOptions& opt, bool plans, const char* what) {
  check(g_rec.bind(g_model, opt) == mf::Status::kOk, "recognizer binds");
  int n = 0, n_predict = 0, n_model = 0, n_w1 = 0, ess_same = 0;
  T w[Cfg::kDemos];
  for (int d = 0; d < kNumDemos; ++d) {
    const McuDemo& demo = kDemos[d];
    g_rec.reset();
    for (int i = 0; i < demo.count; ++i) {
      const McuSample& s = kSamples[demo.first + i];
      const T x[3] = {s.x, s.y, s.z};
      mf::Status ps = mf::Status::kNotReady, ws = mf::Status::kNotReady;
      g_push[n] = count([&] { ps = g_rec.push(s.t, x); });
      g_weights[n] = count([&] { ws = g_rec.demo_weights(w); });
      g_update[n] = g_push[n] + g_weights[n];  // each interval less the empty one
      ++n;
      check(ps == mf::Status::kOk, "every sample accepted");
      (void)ws;  // kNotReady before the first window: counted as it is
      if (!plans) continue;
      for (const McuPlanGolden& g : demo.plans) {
        if (g.samples != i + 1) continue;
        mf::Status pr = mf::Status::kNotReady;
        g_predict[n_predict++] = count([&] { pr = g_predictor.predict(g_rec, mf::PredictRequest{}, &g_prediction); });
        check(std::strcmp(mf::status_name(pr), g.predict_status) == 0, "prediction status as the golden's");
        check(g_rec.demo_weights(w) == mf::Status::kOk, "final-pose weights");
        mf::PlanRequest<Cfg> rq;
        rq.descriptor = g_rec.descriptor();
        rq.demo_weights = w;
        rq.prior = mf::PriorMean::kPredicted;
        rq.prior_path = g_prediction.path;
        rq.prior_velocity_end = g_prediction.velocity_end;
        rq.seed = g.seed;
        rq.reward_weight = g.reward_weight;
        const auto rest = g_planner.chain().rest_posture();
        for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
        g_plan = mf::Plan<Cfg>{};
        mf::Status st = mf::Status::kNotReady;
        const std::uint32_t c = count([&] { st = g_planner.plan(rq, &g_plan); });
        if (g.reward_weight == 1.0f)
          g_plan_w1[n_w1++] = c;
        else
          g_plan_model[n_model++] = c;
        check(std::strcmp(mf::status_name(st), g.plan_status) == 0, "plan status as the golden's");
        ess_same += g_plan.ess == g.ess;
      }
    }
  }
  std::printf("  %s, %d demos, %d samples:\n", what, kNumDemos, n);
  print_stats("recognizer update (push + descriptor + demo weights)", g_update, n);
  print_stats("  of it Recognizer::push (window, GP predictions, descriptor)", g_push, n);
  print_stats("  of it Recognizer::demo_weights", g_weights, n);
  if (!plans) return;
  print_stats("partner prediction (Predictor::predict)", g_predict, n_predict);
  print_stats("plan, the model's reward weight (Planner::plan)", g_plan_model, n_model);
  print_stats("plan, reward weight 1", g_plan_w1, n_w1);
  std::printf("  plans: %d of %d with the hosted golden's ESS (bit for bit; mcu_demo checks every value)\n", ess_same,
              n_model + n_w1);
  check(n_model == kNumDemos && n_w1 == kNumDemos, "one plan of each reward weight per demo");
}

int run() {
  std::printf("motionflow MCU bench: instructions on the Cortex-M7 image (QEMU -icount), preset window=%d clusters=%d "
              "cluster_points=%d demos=%d S=%d T=%d, float\n",
              Cfg::kWindow, Cfg::kClusters, Cfg::kClusterPoints, Cfg::kDemos, Cfg::kSamples, Cfg::kSteps);
  if (!calibrate()) return 1;
  mf::LoadDiagnostics diag;
  mf::Status ls = mf::Status::kNotReady;
  const std::uint32_t load = count([&] { ls = mf::load_model<Cfg>(kModelBytes, kModelSize, &g_model, &diag); });
  char buf[16];
  std::printf("  mf::load_model (validate the %u bytes in flash, CRC): %s instructions, %s\n",
              static_cast<unsigned>(kModelSize), grouped(load, buf), mf::status_name(ls));
  check(ls == mf::Status::kOk, "the linked-in model validates");
  if (ls != mf::Status::kOk) return g_failures;
  check(g_planner.bind(g_model) == mf::Status::kOk, "planner binds");
  check(g_predictor.bind(g_model) == mf::Status::kOk, "predictor binds");
  stream(mf::RecognizerOptions{}, true, "the model's rest gate (the controller's stream, with mcu_demo's plans)");
  mf::RecognizerOptions off;
  off.rest_gate = mf::RestGate::kOff;
  stream(off, false, "rest gate off (every sample computed)");
  check(!g_too_long, "every interval under the counter's wrap (160 s of virtual time)");
  return g_failures;
}

}  // namespace

int main() {
  const int failures = run();
  if (failures == 0) {
    std::printf("mf_mcu_bench: OK\n");
    return 0;
  }
  std::printf("mf_mcu_bench: FAIL (%d checks failed)\n", failures);
  return 1;
}
