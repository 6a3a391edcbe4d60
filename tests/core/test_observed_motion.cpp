// ObservedMotion (observed_motion.hpp): onset, the decimating buffer (kept samples, stride,
// positions before and after compactions), the pause rule and restart_at, for float and double
// and capacities whose half is even, odd and the recognizer's own; and the recognizer's
// change-of-intention rule that restarts its motion track (recognizer.hpp, follow_change).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>

#include "motionflow/observed_motion.hpp"
#include "motionflow/recognizer.hpp"
#include "support/synthetic_model.hpp"
#include "support/test_presets.hpp"

namespace {

// Positions at s grid steps after the onset: a linear motion and a curved one.
template <typename T>
void linear(double s, T* x) {
  x[0] = static_cast<T>(0.1 + 0.013 * s);
  x[1] = static_cast<T>(-0.2 - 0.0071 * s);
  x[2] = static_cast<T>(0.05 + 0.0029 * s);
}
template <typename T>
void curved(double s, T* x) {
  x[0] = static_cast<T>(0.3 * std::sin(0.05 * s));
  x[1] = static_cast<T>(0.2 * std::cos(0.031 * s));
  x[2] = static_cast<T>(0.05 * std::sqrt(s + 1.0));
}

template <typename T, int C>
struct Case {
  using Scalar = T;
  static constexpr int kCap = C;
  using Motion = mf::ObservedMotion<T, 3, C>;
  using Ref = void (*)(double, T*);

  // Rounding tolerance for positions of order one interpolated at up to a few thousand steps.
  static double tol() { return std::is_same<T, float>::value ? 2e-5 : 1e-12; }

  // Largest coordinate difference between at(steps) and `want`.
  static double diff_at(const Motion& m, double steps, const T* want) {
    T x[3];
    m.at(steps, x);
    double e = 0;
    for (int c = 0; c < 3; ++c) e = std::fmax(e, std::fabs(static_cast<double>(x[c]) - static_cast<double>(want[c])));
    return e;
  }
  // Largest difference between at(steps) and the motion ref at `steps`.
  static double error_at(const Motion& m, double steps, Ref ref) {
    T want[3];
    ref(steps, want);
    return diff_at(m, steps, want);
  }
  // Adds the sample s steps after an onset at grid index g0 of the motion ref.
  static void add(Motion& m, std::uint64_t g0, std::uint64_t s, bool moving, Ref ref) {
    T x[3];
    ref(static_cast<double>(s), x);
    m.add(g0 + s, x, moving);
  }
  // A motion fed the curved motion one grid sample after the other (g: the next index).
  struct Fed {
    Motion m;
    std::uint64_t g = 0;
    explicit Fed(std::uint64_t pause_limit) { m.reset(pause_limit); }
    void run(std::uint64_t n, bool moving) {
      for (std::uint64_t i = 0; i < n; ++i, ++g) add(m, 0, g, moving, curved<T>);
    }
  };
  // Everything observable of two tracks is the same, at() bit for bit at every half step.
  static bool same(const Motion& a, const Motion& b) {
    if (a.started() != b.started() || a.onset_index() != b.onset_index() || a.steps_since_onset() != b.steps_since_onset() ||
        a.onsets() != b.onsets() || a.stride() != b.stride() || a.kept() != b.kept())
      return false;
    if (!a.started()) return true;
    for (double s = -1; s <= static_cast<double>(a.steps_since_onset()) + 1; s += 0.5) {
      T xa[3], xb[3];
      a.at(s, xa);
      b.at(s, xb);
      for (int c = 0; c < 3; ++c)
        if (!(xa[c] == xb[c])) return false;
    }
    return true;
  }
};
using Float8 = Case<float, 8>;
using Double8 = Case<double, 8>;
using Float6 = Case<float, 6>;    // C / 2 odd
using Double6 = Case<double, 6>;
using DoubleTrack = Case<double, mf::Recognizer<mf::SbcDouble>::kTrack>;  // the recognizer's
#define MF_OBSERVED_CASES Float8, Double8, Float6, Double6, DoubleTrack

}  // namespace

TEMPLATE_TEST_CASE("observed motion: no onset until a moving sample, the onset is the first moving one",
                   "[observed-motion]", MF_OBSERVED_CASES) {
  using Cs = TestType;
  using T = typename Cs::Scalar;
  typename Cs::Motion m;
  m.reset(0);
  CHECK_FALSE(m.started());
  CHECK(m.onsets() == 0);
  // Samples at rest before the onset are not kept.
  for (std::uint64_t g = 0; g < 7; ++g) Cs::add(m, 0, g, false, linear<T>);
  CHECK_FALSE(m.started());
  CHECK(m.kept() == 0);
  CHECK(m.onsets() == 0);
  Cs::add(m, 0, 7, true, linear<T>);
  REQUIRE(m.started());
  CHECK(m.onset_index() == 7);
  CHECK(m.steps_since_onset() == 0);
  CHECK(m.kept() == 1);
  CHECK(m.stride() == 1);
  CHECK(m.onsets() == 1);
  T x7[3];
  linear<T>(7.0, x7);
  for (double s : {-2.0, 0.0, 0.5, 3.0}) CHECK(Cs::diff_at(m, s, x7) == 0.0);  // clamped to the only sample
  // After the onset, samples at rest belong to the motion (a pause inside it).
  Cs::add(m, 0, 8, false, linear<T>);
  CHECK(m.steps_since_onset() == 1);
  CHECK(m.kept() == 2);
  CHECK(m.onset_index() == 7);
  // reset forgets the motion and the count of onsets.
  m.reset(0);
  CHECK_FALSE(m.started());
  CHECK(m.onsets() == 0);
  CHECK(m.kept() == 0);
}

TEMPLATE_TEST_CASE("observed motion: positions are reproduced before and after compactions, kept within [C/2, C]",
                   "[observed-motion]", MF_OBSERVED_CASES) {
  using Cs = TestType;
  using T = typename Cs::Scalar;
  constexpr int C = Cs::kCap;
  typename Cs::Motion lin, cur;
  lin.reset(0);
  cur.reset(0);
  const std::uint64_t g0 = 3;
  std::uint64_t stride = 1;
  int doublings = 0;
  for (std::uint64_t s = 0; s < 10 * C; ++s) {
    Cs::add(lin, g0, s, true, linear<T>);
    Cs::add(cur, g0, s, true, curved<T>);
    INFO("sample " << s << " kept " << lin.kept() << " stride " << lin.stride());
    REQUIRE(lin.steps_since_onset() == s);
    REQUIRE(lin.onset_index() == g0);
    // The stride only ever doubles; the kept samples are every stride-th since the onset.
    if (lin.stride() != stride) {
      CHECK(lin.stride() == 2 * stride);
      stride = lin.stride();
      ++doublings;
    }
    CHECK(lin.kept() == static_cast<int>(s / stride) + 1);
    CHECK(lin.kept() <= C);
    if (doublings > 0) CHECK(lin.kept() >= C / 2);
    CHECK(cur.kept() == lin.kept());
    CHECK(cur.stride() == lin.stride());
    // A linear motion exactly (to rounding) at every grid step and between them, and clamped
    // outside [0, steps_since_onset()].
    double worst = 0;
    for (std::uint64_t q = 0; q <= s; ++q)
      for (double f : {0.0, 0.25, 0.5}) {
        const double at = static_cast<double>(q) + f;
        if (at <= static_cast<double>(s)) worst = std::fmax(worst, Cs::error_at(lin, at, linear<T>));
      }
    CHECK(worst <= Cs::tol());
    T first[3], newest[3];
    linear<T>(0.0, first);
    linear<T>(static_cast<double>(s), newest);
    CHECK(Cs::diff_at(lin, -5.0, first) == 0.0);
    CHECK(Cs::diff_at(lin, static_cast<double>(s) + 7.0, newest) <= Cs::tol());
    // A curved motion: exact at the kept grid steps, to rounding at the newest sample.
    double kept_error = 0;
    for (std::uint64_t q = 0; q <= s; q += stride) kept_error = std::fmax(kept_error, Cs::error_at(cur, static_cast<double>(q), curved<T>));
    CHECK(kept_error == 0.0);
    CHECK(Cs::error_at(cur, static_cast<double>(s), curved<T>) <= Cs::tol());
  }
  // 10 C samples need stride 16 for C <= 10 and fewer doublings for larger capacities.
  CHECK(doublings >= 3);
  CHECK(lin.stride() >= 8);
}

TEMPLATE_TEST_CASE("observed motion: a pause longer than the limit starts a new onset, a shorter one does not",
                   "[observed-motion][pause]", MF_OBSERVED_CASES) {
  using Cs = TestType;
  using T = typename Cs::Scalar;
  const std::uint64_t limit = 4;
  typename Cs::Fed fed(limit);
  auto& m = fed.m;
  auto& g = fed.g;
  auto run = [&](std::uint64_t n, bool moving) { fed.run(n, moving); };
  run(3, false);
  run(6, true);
  REQUIRE(m.onsets() == 1);
  CHECK(m.onset_index() == 3);
  // A pause of exactly the limit: the same motion goes on (the pause is part of it).
  run(limit, false);
  run(2, true);
  CHECK(m.onsets() == 1);
  CHECK(m.onset_index() == 3);
  CHECK(m.steps_since_onset() == g - 1 - 3);
  // One sample longer: the next moving sample is a new onset, with only itself kept.
  run(limit + 1, false);
  CHECK(m.onsets() == 1);  // the pause alone starts nothing
  CHECK(m.onset_index() == 3);
  const std::uint64_t onset2 = g;
  run(1, true);
  CHECK(m.onsets() == 2);
  CHECK(m.onset_index() == onset2);
  CHECK(m.steps_since_onset() == 0);
  CHECK(m.kept() == 1);
  T want[3];
  curved<T>(static_cast<double>(onset2), want);
  CHECK(Cs::diff_at(m, 0.0, want) == 0.0);
  // A long pause then rest only: still the second motion.
  run(10 * limit, false);
  CHECK(m.onsets() == 2);
  CHECK(m.onset_index() == onset2);

  SECTION("pause limit 0: a pause never starts a new motion") {
    m.reset(0);
    g = 0;
    run(2, true);
    run(100 * Cs::kCap, false);
    run(3, true);
    CHECK(m.onsets() == 1);
    CHECK(m.onset_index() == 0);
    CHECK(m.steps_since_onset() == g - 1);
  }
}

TEMPLATE_TEST_CASE("observed motion: restart_at moves the onset and keeps the positions", "[observed-motion][restart]",
                   MF_OBSERVED_CASES) {
  using Cs = TestType;
  using T = typename Cs::Scalar;
  constexpr int C = Cs::kCap;
  typename Cs::Motion m;
  m.reset(0);
  const std::uint64_t g0 = 5;

  SECTION("the rest of the motion fits the buffer: every step is kept, positions are exact") {
    const std::uint64_t n = 3 * C;  // compacted before the restart
    for (std::uint64_t s = 0; s < n; ++s) Cs::add(m, g0, s, true, curved<T>);
    REQUIRE(m.stride() > 1);
    const typename Cs::Motion before = m;
    const std::uint64_t g = g0 + n - static_cast<std::uint64_t>(C);  // C samples from g to the newest
    m.restart_at(g);
    CHECK(m.started());
    CHECK(m.onset_index() == g);
    CHECK(m.steps_since_onset() == static_cast<std::uint64_t>(C) - 1);
    CHECK(m.stride() == 1);
    CHECK(m.kept() == C);
    CHECK(m.onsets() == before.onsets());
    const double shift = static_cast<double>(g - g0);
    for (double s = 0; s <= static_cast<double>(m.steps_since_onset()); s += 1.0) {
      T want[3];
      before.at(s + shift, want);
      CHECK(Cs::diff_at(m, s, want) == 0.0);
    }
  }

  SECTION("a long rest of the motion is decimated again: a linear motion stays exact to rounding") {
    const std::uint64_t n = 10 * C;
    for (std::uint64_t s = 0; s < n; ++s) Cs::add(m, g0, s, true, linear<T>);
    const typename Cs::Motion before = m;
    for (std::uint64_t g : {g0, g0 + 1, g0 + 3, g0 + n / 3}) {
      m = before;
      m.restart_at(g);
      INFO("restart at " << g);
      CHECK(m.onset_index() == g);
      CHECK(m.steps_since_onset() == g0 + n - 1 - g);
      CHECK(m.kept() <= C);
      CHECK(m.kept() >= C / 2);
      CHECK(m.kept() == static_cast<int>(m.steps_since_onset() / m.stride()) + 1);
      const double shift = static_cast<double>(g - g0);
      double worst = 0;
      for (double s = 0; s <= static_cast<double>(m.steps_since_onset()); s += 0.5) {
        T want[3];
        before.at(s + shift, want);
        worst = std::fmax(worst, Cs::diff_at(m, s, want));
      }
      CHECK(worst <= Cs::tol());
      // The track goes on as any other after the restart.
      Cs::add(m, g0, n, true, linear<T>);
      CHECK(m.steps_since_onset() == g0 + n - g);
      T newest[3];
      linear<T>(static_cast<double>(n), newest);
      CHECK(Cs::diff_at(m, static_cast<double>(m.steps_since_onset()), newest) <= Cs::tol());
    }
  }

  SECTION("restart at the onset or at the newest sample") {
    for (std::uint64_t s = 0; s < 2 * C; ++s) Cs::add(m, g0, s, true, curved<T>);
    const typename Cs::Motion before = m;
    m.restart_at(g0 + 2 * C - 1);
    CHECK(m.onset_index() == g0 + 2 * C - 1);
    CHECK(m.steps_since_onset() == 0);
    CHECK(m.kept() == 1);
    T newest[3];
    curved<T>(static_cast<double>(2 * C - 1), newest);
    CHECK(Cs::diff_at(m, 0.0, newest) == 0.0);
    m = before;
    m.restart_at(g0);
    CHECK(m.onset_index() == g0);
    CHECK(m.steps_since_onset() == before.steps_since_onset());
    for (double s = 0; s <= static_cast<double>(m.steps_since_onset()); s += 1.0) {
      T want[3];
      before.at(s, want);
      CHECK(Cs::diff_at(m, s, want) <= Cs::tol());
    }
  }

  SECTION("outside [onset, newest] or before any onset: nothing happens") {
    typename Cs::Motion idle;
    idle.reset(3);
    Cs::add(idle, 0, 0, false, curved<T>);
    const typename Cs::Motion idle0 = idle;
    idle.restart_at(0);
    CHECK(Cs::same(idle, idle0));
    for (std::uint64_t s = 0; s < 3 * C; ++s) Cs::add(m, g0, s, true, curved<T>);
    const typename Cs::Motion before = m;
    for (std::uint64_t g : {std::uint64_t{0}, g0 - 1, g0 + 3 * C, g0 + 100 * C}) {
      m.restart_at(g);
      INFO("restart at " << g);
      CHECK(Cs::same(m, before));
    }
  }
}

TEMPLATE_TEST_CASE("observed motion: restart_at keeps the pause run of the samples after the new onset",
                   "[observed-motion][restart][pause]", MF_OBSERVED_CASES) {
  using Cs = TestType;
  typename Cs::Fed fed(3);
  auto& m = fed.m;
  auto& g = fed.g;
  auto run = [&](std::uint64_t n, bool moving) { fed.run(n, moving); };
  run(5, true);
  run(3, false);  // a pause of 3 so far (the limit)
  const typename Cs::Motion before = m;
  // Restarted at the second rest sample: one rest sample after the new onset; two more rest
  // samples make a run of 3 (not a new motion); without the restart it would be 5.
  m.restart_at(g - 2);
  const std::uint64_t onset = g - 2;
  run(2, false);
  run(1, true);
  CHECK(m.onsets() == 1);
  CHECK(m.onset_index() == onset);
  m = before;
  g -= 3;
  run(2, false);
  run(1, true);
  CHECK(m.onsets() == 2);  // the control: the same samples without the restart start a new motion
  // Restarted before the pause: the whole pause is kept, one more rest sample exceeds the limit.
  m = before;
  g = 8;
  m.restart_at(2);
  run(1, false);
  run(1, true);
  CHECK(m.onsets() == 2);
  CHECK(m.onset_index() == g - 1);
}

TEST_CASE("observed motion: copies are independent values", "[observed-motion]") {
  using Cs = Double8;
  Cs::Motion a;
  a.reset(2);
  for (std::uint64_t s = 0; s < 20; ++s) Cs::add(a, 1, s, true, curved<double>);
  const Cs::Motion b = a;
  CHECK(Cs::same(a, b));
  for (std::uint64_t s = 20; s < 40; ++s) Cs::add(a, 1, s, s % 3 != 0, linear<double>);
  CHECK_FALSE(Cs::same(a, b));
  CHECK(b.steps_since_onset() == 19);
  CHECK(Cs::error_at(b, 19.0, curved<double>) <= Cs::tol());
}

// ---- the recognizer's change-of-intention rule ----------------------------------------------

namespace {

using RecCfg = mf::test::TestDouble;

// The synthetic model (three families, switch_window as given) in its bytes.
struct SwitchModel {
  mf::test::SyntheticModel syn = mf::test::make_synthetic_model(3, RecCfg::kClusterPoints, RecCfg::kDemoPoints, RecCfg::kSteps);
  std::unique_ptr<mf::test::AlignedBytes> bytes;
  mf::Model<RecCfg> model;
  explicit SwitchModel(int switch_window = 0) {
    syn.model.switch_window = switch_window;
    bytes = std::make_unique<mf::test::AlignedBytes>(
        mf::apps::serialize_model(syn.model, mf::apps::Capacities::of<RecCfg>("test"), 8));
    REQUIRE(mf::load_model<RecCfg>(bytes->data(), bytes->size, &model) == mf::Status::kOk);
  }
};

// Family a's track, then family b's starting right after it (a jump to b's start).
mf::test::Track stitched(int a, int b, double dur_a, double dur_b) {
  mf::test::Track s = mf::test::family_track(a, dur_a, 10.0, 0.0, 0.0);
  const mf::test::Track second = mf::test::family_track(b, dur_b, 10.0, 0.0, 0.0, s.t.back() + 0.1);
  s.t.insert(s.t.end(), second.t.begin(), second.t.end());
  s.p.insert(s.p.end(), second.p.begin(), second.p.end());
  return s;
}

// Everything a recognizer reports after a sample, bit for bit.
bool same_state(const mf::Recognizer<RecCfg>& a, const mf::Recognizer<RecCfg>& b) {
  const int k = a.clusters(), m = a.demos();
  double wa[RecCfg::kDemos], wb[RecCfg::kDemos];
  a.demo_weights(wa);
  b.demo_weights(wb);
  return k == b.clusters() && m == b.demos() && std::memcmp(a.descriptor(), b.descriptor(), sizeof(double) * k) == 0 &&
         std::memcmp(a.distances(), b.distances(), sizeof(double) * k) == 0 &&
         std::memcmp(a.demo_distances(), b.demo_distances(), sizeof(double) * m) == 0 &&
         std::memcmp(wa, wb, sizeof(double) * m) == 0 && a.most_likely() == b.most_likely() &&
         a.window_count() == b.window_count() && a.switches() == b.switches() &&
         a.motion().onset_index() == b.motion().onset_index() && a.motion().started() == b.motion().started() &&
         a.motion().steps_since_onset() == b.motion().steps_since_onset();
}

}  // namespace

TEST_CASE("change of intention off (switch_window 0): the recognizer is the same as without the rule",
          "[recognizer][switch]") {
  const SwitchModel off(0), on(6);
  REQUIRE(off.model.switch_window == 0);
  REQUIRE(on.model.switch_window == 6);
  auto dflt = std::make_unique<mf::Recognizer<RecCfg>>();
  auto zero = std::make_unique<mf::Recognizer<RecCfg>>();
  auto forced_off = std::make_unique<mf::Recognizer<RecCfg>>();
  auto active = std::make_unique<mf::Recognizer<RecCfg>>();
  mf::RecognizerOptions ro;
  REQUIRE(dflt->bind(off.model, ro) == mf::Status::kOk);  // the model's (0)
  CHECK(dflt->switch_window() == 0);
  ro.switch_window = 0;
  REQUIRE(zero->bind(off.model, ro) == mf::Status::kOk);
  REQUIRE(forced_off->bind(on.model, ro) == mf::Status::kOk);  // the model's 6, switched off by the option
  CHECK(forced_off->switch_window() == 0);
  ro.switch_window = -1;
  REQUIRE(active->bind(on.model, ro) == mf::Status::kOk);
  CHECK(active->switch_window() == 6);
  const mf::test::Track tr = stitched(0, 1, 3.0, 2.0);
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    for (auto* r : {dflt.get(), zero.get(), forced_off.get(), active.get()}) REQUIRE(r->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
    INFO("sample " << i);
    CHECK(same_state(*dflt, *zero));
    CHECK(same_state(*dflt, *forced_off));
    CHECK(dflt->switches() == 0);
  }
  CHECK(active->switches() >= 1);  // the control: the same stream with the rule on does switch
  CHECK_FALSE(same_state(*dflt, *active));
}

TEST_CASE("change of intention: bind validates the switch window, one as long as the window is off",
          "[recognizer][switch][bad-input]") {
  const SwitchModel sm(0);
  auto rec = std::make_unique<mf::Recognizer<RecCfg>>();
  mf::RecognizerOptions ro;
  ro.switch_window = -2;
  CHECK(rec->bind(sm.model, ro) == mf::Status::kInvalidArgument);
  ro.window = 12;
  ro.switch_window = 12;
  REQUIRE(rec->bind(sm.model, ro) == mf::Status::kOk);
  CHECK(rec->switch_window() == 0);
  ro.switch_window = 11;
  REQUIRE(rec->bind(sm.model, ro) == mf::Status::kOk);
  CHECK(rec->switch_window() == 11);
}

TEST_CASE("change of intention: a stitched stream of two motions is followed, a single motion is not cut",
          "[recognizer][switch]") {
  const int sw = 8;
  const SwitchModel sm(sw);
  auto rec = std::make_unique<mf::Recognizer<RecCfg>>();
  auto plain = std::make_unique<mf::Recognizer<RecCfg>>();
  REQUIRE(rec->bind(sm.model) == mf::Status::kOk);
  mf::RecognizerOptions off;
  off.switch_window = 0;
  REQUIRE(plain->bind(sm.model, off) == mf::Status::kOk);
  REQUIRE(rec->switch_window() == sw);

  SECTION("two motions: the second is followed, the window and the motion track restart") {
    int changed = 0;  // pairs whose outcome the rule changed
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (a == b) continue;
        const mf::test::Track tr = stitched(a, b, 3.0, 2.5);
        rec->reset();
        plain->reset();
        std::uint64_t seen = 0;
        int checked = 0;
        for (std::size_t i = 0; i < tr.t.size(); ++i) {
          const std::uint64_t onset_before = rec->motion().onset_index();
          REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
          REQUIRE(plain->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
          if (rec->switches() == seen) continue;
          INFO("families " << a << " -> " << b << ", switch at sample " << i);
          CHECK(rec->switches() == seen + 1);
          seen = rec->switches();
          // Right after a switch the window holds the recent samples only, and the motion track
          // restarts at the first of them (every sample is windowed: the model has no gate).
          CHECK(rec->window_count() <= rec->switch_window());
          CHECK(rec->window_count() == sw);
          CHECK(rec->motion().onset_index() == rec->grid_samples() - static_cast<std::uint64_t>(sw));
          CHECK(rec->motion().onset_index() > onset_before);
          CHECK(rec->motion().steps_since_onset() == static_cast<std::uint64_t>(sw) - 1);
          CHECK(rec->motion().onsets() == 1);  // a restart, not a new onset
          ++checked;
        }
        INFO("families " << a << " -> " << b);
        CHECK(rec->switches() >= 1);
        CHECK(checked == static_cast<int>(rec->switches()));
        CHECK(rec->most_likely() == b);
        changed += plain->most_likely() != b;
        // The track restarted inside the second motion (or within a switch window before it).
        CHECK(rec->motion().onset_index() + static_cast<std::uint64_t>(sw) >= static_cast<std::uint64_t>(31));
      }
    CHECK(changed >= 3);  // without the rule the longer first motion keeps the belief in most pairs
  }
  SECTION("a single motion of any family, speed profile or length does not switch") {
    for (int f = 0; f < 3; ++f)
      for (double warp : {0.0, 0.3, 0.6})
        for (double dur : {1.5, 3.0, 6.0}) {
          const mf::test::Track tr = mf::test::family_track(f, dur, 10.0, warp, 0.01);
          rec->reset();
          for (std::size_t i = 0; i < tr.t.size(); ++i) REQUIRE(rec->push_vec(tr.t[i], tr.p[i]) == mf::Status::kOk);
          INFO("family " << f << " warp " << warp << " duration " << dur);
          CHECK(rec->switches() == 0);
          CHECK(rec->most_likely() == f);
          CHECK(rec->motion().onset_index() <= 2);
        }
  }
}
