// Generator of synthetic interacting demonstrations; the model is documented in docs/synth.md.
// Compiled with -ffp-contract=off (apps/synth/CMakeLists.txt) and written with plain scalar
// arithmetic so that the same seed gives the same bits everywhere; the output is rounded to 1e-6 m.
#include "synth/synth.hpp"
#include "common/error.hpp"
#include "synth/synth_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mf::synth {
namespace {

using namespace detail;

// ---- per-mode parameters (docs/synth.md, "Modes") ----------------------------------------------
struct ModeParams {
  Mode mode;
  const char* label;
  double base_duration;      // s; human movement duration = base_duration * f, f in [1, 2)
  V3 human_to;               // mean human end point
  V3 human_bulge_dir;        // unit; via-point offset direction of the human path
  double human_bulge_lo, human_bulge_hi;
  bool handover;             // robot target = human end + robot_to (+ jitter); else robot_to (+ jitter)
  V3 robot_to;
  double robot_to_sd;
  V3 robot_bulge_dir;        // unit; via-point offset direction of the robot path
  double robot_bulge_lo, robot_bulge_hi;
};

const ModeParams kParams[kNumModes] = {
    {Mode::kCenterHandover, "center_handover", 1.1, {0.82, -0.22, 0.10}, {0.0, 0.0, 1.0}, 0.03, 0.09, true,
     {-0.08, 0.0, 0.02}, 0.01, {0.0, 0.0, 1.0}, 0.12, 0.22},
    {Mode::kRightHandover, "right_handover", 1.2, {0.85, -0.52, 0.10}, {0.0, 0.0, 1.0}, 0.03, 0.09, true,
     {-0.08, 0.0, 0.02}, 0.01, {0.0, 0.0, 1.0}, 0.12, 0.22},
    {Mode::kRightSwipe, "right_swipe", 1.0, {1.02, -0.55, -0.06}, {-0.8, 0.0, 0.6}, 0.04, 0.12, false,
     {0.50, -0.80, 0.60}, 0.03, {-0.8, -0.6, 0.0}, 0.12, 0.22},
    {Mode::kLeftSwipe, "left_swipe", 1.0, {1.02, 0.30, -0.06}, {-0.8, 0.0, 0.6}, 0.04, 0.12, false,
     {0.55, 0.05, 0.55}, 0.03, {0.6, 0.0, 0.8}, 0.12, 0.22},
};

// Shared parameters.
constexpr double kRestLo = 0.5, kRestHi = 1.0;          // rest before / after the motion (s), uniform
constexpr double kHumanStartSd = 0.03;                  // human start jitter per axis (m)
constexpr double kHumanEndSd = 0.03;                    // human end jitter per axis (m)
constexpr double kRobotStartSd = 0.02;                  // robot rest jitter per axis (m)
constexpr double kViaSd = 0.015;                        // via-point jitter per axis (m), both agents
constexpr double kHumanWarp1 = 0.40, kHumanWarp2 = 0.20;  // warp coefficients c1, c2 ~ U(-c, c)
constexpr double kRobotWarp1 = 0.25, kRobotWarp2 = 0.10;
constexpr double kDelayLo = 0.25, kDelayHi = 0.45;      // robot reaction delay (s)
constexpr double kTempoLo = 0.8, kTempoHi = 1.0;        // robot duration / human duration

std::uint64_t stream_id(Mode m, int index_plus_one) {
  return (static_cast<std::uint64_t>(static_cast<int>(m)) << 32) | static_cast<std::uint64_t>(index_plus_one);
}

// Duration factors of one mode: stratified over [1, 2): demo k gets 1 + (perm[k] + U_k) / n.
std::vector<double> duration_factors(std::uint64_t seed, Mode m, int n) {
  Rng rng(seed, stream_id(m, 0));
  return stratified(rng, n, 1.0, 2.0);
}

// A path from -> to whose two via-point offsets are each a U[lo, hi) bulge along dir plus a
// truncated N(0, kViaSd^2) per axis, drawn in the order bulge 1, jitter 1, bulge 2, jitter 2.
Path draw_path(Rng& rng, V3 from, V3 to, double lo, double hi, V3 dir) {
  const double a1 = rng.uniform(lo, hi);
  const V3 e1 = truncated_normal3(rng, kViaSd);
  const double a2 = rng.uniform(lo, hi);
  const V3 e2 = truncated_normal3(rng, kViaSd);
  return make_path(from, to, a1 * dir + e1, a2 * dir + e2);
}

SynthDemo make_demo(const SynthOptions& opt, const ModeParams& mp, int index, double factor) {
  Rng rng(opt.seed, stream_id(mp.mode, index + 1));
  SynthDemo out;
  DemoTruth& tr = out.truth;
  tr.mode = mp.mode;
  tr.index = index;
  tr.duration_factor = factor;

  // 1. rest before the motion
  const double rest0 = rng.uniform(kRestLo, kRestHi);
  // 2-3. human end points
  const V3 h_from = from_eigen(Geometry::human_rest()) + truncated_normal3(rng, kHumanStartSd);
  const V3 h_to = mp.human_to + truncated_normal3(rng, kHumanEndSd);
  // 4. human via-point offsets
  const Path hp = draw_path(rng, h_from, h_to, mp.human_bulge_lo, mp.human_bulge_hi, mp.human_bulge_dir);
  // 5. human time warp
  const double hc1 = rng.uniform(-kHumanWarp1, kHumanWarp1);
  const double hc2 = rng.uniform(-kHumanWarp2, kHumanWarp2);
  const Timing ht{rest0, mp.base_duration * factor, hc1, hc2};
  // 6. robot timing
  const double delay = rng.uniform(kDelayLo, kDelayHi);
  const double tempo = rng.uniform(kTempoLo, kTempoHi);
  // 7-8. robot end points
  const V3 r_from = from_eigen(Geometry::robot_rest()) + truncated_normal3(rng, kRobotStartSd);
  const V3 r_to = (mp.handover ? h_to + mp.robot_to : mp.robot_to) + truncated_normal3(rng, mp.robot_to_sd);
  // 9. robot via-point offsets
  const Path rp = draw_path(rng, r_from, r_to, mp.robot_bulge_lo, mp.robot_bulge_hi, mp.robot_bulge_dir);
  // 10. robot time warp
  const double rc1 = rng.uniform(-kRobotWarp1, kRobotWarp1);
  const double rc2 = rng.uniform(-kRobotWarp2, kRobotWarp2);
  const double r_t0 = ht.t0 + delay;
  const Timing rt{r_t0, tempo * ht.dur, rc1, rc2};
  // 11. rest after the motion
  const double rest1 = rng.uniform(kRestLo, kRestHi);
  const double total = std::max(ht.t0 + ht.dur, rt.t0 + rt.dur) + rest1;

  tr.human_start = ht.t0;
  tr.human_duration = ht.dur;
  tr.robot_start = rt.t0;
  tr.robot_duration = rt.dur;
  tr.total = total;
  tr.human_from = to_eigen(h_from);
  tr.human_to = to_eigen(h_to);
  tr.robot_from = to_eigen(r_from);
  tr.robot_to = to_eigen(r_to);

  // 12. samples t_k = k / rate, k = 0..floor(total * rate), with sensor noise (h then r, x y z)
  mf::apps::Demo& d = out.demo;
  d.id = demo_id(mp.mode, index, opt.per_mode);
  d.label = mp.label;
  const long last = static_cast<long>(std::floor(total * opt.rate + 1e-9));
  d.t.reserve(static_cast<std::size_t>(last + 1));
  for (long k = 0; k <= last; ++k) {
    const double t = static_cast<double>(k) / opt.rate;
    const V3 h = hp.at(ht.phase(t));
    const V3 r = rp.at(rt.phase(t));
    double n[6];
    for (double& v : n) v = opt.noise_sd > 0.0 ? opt.noise_sd * rng.normal() : 0.0;
    d.t.push_back(t);
    d.h.emplace_back(round_um(h.x + n[0]), round_um(h.y + n[1]), round_um(h.z + n[2]));
    d.r.emplace_back(round_um(r.x + n[3]), round_um(r.y + n[4]), round_um(r.z + n[5]));
  }
  return out;
}

}  // namespace

const char* mode_label(Mode m) { return kParams[static_cast<int>(m)].label; }

void validate(const SynthOptions& opt) {
  if (!(opt.rate > 0.0) || !std::isfinite(opt.rate))
    throw apps::Error("--rate must be a positive sample rate in Hz, got " + apps::fmt("%g", opt.rate));
  if (opt.rate < 1.0 || opt.rate > 1000.0)
    throw apps::Error("--rate must be between 1 and 1000 Hz, got " + apps::fmt("%g", opt.rate));
  if (opt.per_mode < 1)
    throw apps::Error("--per-mode must be at least 1, got " + std::to_string(opt.per_mode));
  if (opt.per_mode > 1000)
    throw apps::Error("--per-mode must be at most 1000, got " + std::to_string(opt.per_mode));
  if (!(opt.test_fraction >= 0.0 && opt.test_fraction <= 1.0))
    throw apps::Error("--test-fraction must be in [0, 1], got " + apps::fmt("%g", opt.test_fraction));
  if (!(opt.noise_sd >= 0.0 && opt.noise_sd <= 0.05))
    throw apps::Error("--noise must be in [0, 0.05] m, got " + apps::fmt("%g", opt.noise_sd));
}

std::string demo_id(Mode m, int index, int per_mode) { return padded_id(mode_label(m), index, per_mode); }

std::vector<SynthDemo> synthesize_detailed(const SynthOptions& opt) {
  validate(opt);
  std::vector<SynthDemo> out;
  out.reserve(static_cast<std::size_t>(kNumModes * opt.per_mode));
  for (const ModeParams& mp : kParams) {
    const std::vector<double> f = duration_factors(opt.seed, mp.mode, opt.per_mode);
    for (int i = 0; i < opt.per_mode; ++i) out.push_back(make_demo(opt, mp, i, f[static_cast<std::size_t>(i)]));
  }
  return out;
}

std::vector<mf::apps::Demo> synthesize(const SynthOptions& opt) {
  std::vector<SynthDemo> all = synthesize_detailed(opt);
  std::vector<mf::apps::Demo> out;
  out.reserve(all.size());
  for (SynthDemo& s : all) out.push_back(std::move(s.demo));
  return out;
}

int test_count(const SynthOptions& opt) {
  return static_cast<int>(std::floor(opt.test_fraction * static_cast<double>(opt.per_mode) + 0.5));
}

TrainTest split_train_test(const std::vector<SynthDemo>& demos, const SynthOptions& opt) {
  const int n_train = opt.per_mode - test_count(opt);
  TrainTest tt;
  for (const SynthDemo& s : demos) (s.truth.index < n_train ? tt.train : tt.test).push_back(s.demo);
  return tt;
}

}  // namespace mf::synth
