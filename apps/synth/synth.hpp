// Deterministic generator of interacting human-robot demonstrations (`motionflow synth`).
//
// Four modes from the paper's data section (center hand-over, right hand-over, right swipe, left
// swipe): a human right hand and the robot's end-effector in the Baxter base frame (x forward from
// the robot, y to the robot's left, z up; metres). The generative model, every distribution and
// its parameters are documented in docs/synth.md; the numbers below are the single source.
//
// Same options => byte-identical CSV on every platform: own RNG (splitmix64 + xoshiro256**),
// positions rounded to 1e-6 m, times exactly k / rate.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"

namespace mf::synth {

enum class Mode : int { kCenterHandover = 0, kRightHandover = 1, kRightSwipe = 2, kLeftSwipe = 3 };
constexpr int kNumModes = 4;
constexpr std::array<Mode, kNumModes> kModes = {Mode::kCenterHandover, Mode::kRightHandover, Mode::kRightSwipe,
                                                Mode::kLeftSwipe};
/// "center_handover", "right_handover", "right_swipe", "left_swipe".
const char* mode_label(Mode m);

struct SynthOptions {
  double rate = 10.0;            ///< sample rate (Hz), 1..1000
  int per_mode = 20;             ///< demos per mode, 1..1000
  std::uint64_t seed = 1;        ///< any 64-bit value
  double test_fraction = 0.5;    ///< per mode, round(f * n) demos (the last ones) go to the test set
  double noise_sd = 0.0025;      ///< sensor noise, Gaussian sd per axis (m), 0..0.05
};

/// Throws mf::apps::Error naming the option (as on the command line) and the bad value.
void validate(const SynthOptions& opt);

// ---- scene geometry (Baxter base frame, m) ------------------------------------------------------
struct Geometry {
  /// right_lower_shoulder origin at q = 0 (the s1/e0 axes meet there; fixed for every q).
  static Eigen::Vector3d shoulder() { return {0.1128, -0.3078, 0.4000}; }
  static constexpr double kReach = 0.95;       ///< every robot target within this of shoulder()
  static constexpr double kTableZ = -0.20;     ///< table-top plane z
  static Eigen::Vector3d human_rest() { return {1.10, -0.10, -0.08}; }  ///< human right hand at rest
  /// Robot rest: right_hand at Baxter's neutral pose (s1 = -0.55, e1 = 0.75, w1 = 1.26, rest 0).
  static Eigen::Vector3d robot_rest() { return {0.634, -0.829, 0.219}; }
};

/// Ground truth of one generated demo (what the CSV does not say).
struct DemoTruth {
  Mode mode = Mode::kCenterHandover;
  int index = 0;                ///< 0-based index within its mode
  double duration_factor = 1;   ///< human movement duration / the mode's base duration, in [1, 2)
  double human_start = 0;       ///< s, human starts moving
  double human_duration = 0;    ///< s
  double robot_start = 0;       ///< s, robot starts moving (after a reaction delay)
  double robot_duration = 0;    ///< s
  double total = 0;             ///< s, nominal length (last sample at floor(total * rate) / rate)
  Eigen::Vector3d human_from, human_to, robot_from, robot_to;  ///< noise-free end points
};

struct SynthDemo {
  mf::apps::Demo demo;
  DemoTruth truth;
};

/// All demos, mode by mode (order of kModes), index ascending within a mode.
std::vector<SynthDemo> synthesize_detailed(const SynthOptions& opt);
/// The same demos without the ground truth.
std::vector<mf::apps::Demo> synthesize(const SynthOptions& opt);

struct TrainTest {
  std::vector<mf::apps::Demo> train, test;
};
/// Per mode: the first n - round(test_fraction * n) demos (by index) to train, the rest to test.
TrainTest split_train_test(const std::vector<SynthDemo>& demos, const SynthOptions& opt);
/// Number of demos of one mode that go to the test set: floor(test_fraction * per_mode + 0.5).
int test_count(const SynthOptions& opt);

/// Demo id: "<label>_<index + 1>" with the number zero-padded to max(2, digits(per_mode)).
std::string demo_id(Mode m, int index, int per_mode);

}  // namespace mf::synth
