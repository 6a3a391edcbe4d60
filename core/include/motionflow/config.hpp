// Compile-time configuration: scalar type and every capacity of the run-time core.
//
// A Config is a type; all core classes take it as their template parameter, so every array is
// sized at compile time and no core call allocates. A model file records the capacities it was
// built for and only loads into the same Config (see model.hpp).
//
// Capacities are maxima: a model may use fewer clusters, demos, GP points or joints than the
// preset holds (its actual counts are in the file); kSteps and kSamples are exact.
//
// Presets:
//   SbcCapacity  - a Linux single-board computer next to the arm (default).
//   McuCapacity  - a Cortex-M7 class microcontroller (float, a few hundred KB of RAM).
//   FuzzCapacity - the smallest useful model (a few KiB), for fuzzing the loader, recognizer and
//                  planner quickly (tests/fuzz); not meant for a controller.
// A user preset is any struct with the same static members; Config<> checks it at compile time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace mf {

/// Capacities of the default preset for a single-board computer.
struct SbcCapacity {
  static constexpr int kDim = 3;             ///< hand position dimension D
  static constexpr int kWindow = 128;        ///< recognition window L (grid samples)
  static constexpr int kClusters = 16;       ///< max clusters K
  static constexpr int kClusterPoints = 128; ///< max GP points per cluster model N
  static constexpr int kDemos = 128;         ///< max training demos kept for the final-pose estimate
  static constexpr int kDemoPoints = 64;     ///< max GP points per training-demo model
  static constexpr int kVelWindow = 7;       ///< velocity estimator window W (grid samples)
  static constexpr int kSteps = 50;          ///< planned trajectory steps T (exact)
  static constexpr int kSamples = 200;       ///< GRP samples per plan S (exact)
  static constexpr int kJoints = 7;          ///< max arm joints J
  static constexpr int kFrames = 16;         ///< max chain frames (joints + fixed frames)
  static constexpr int kInducing = 256;      ///< max reward inducing points N_U
  static constexpr int kObstacles = 4;       ///< max spherical obstacles
};

/// Capacities of the microcontroller preset.
struct McuCapacity {
  static constexpr int kDim = 3;
  static constexpr int kWindow = 64;
  static constexpr int kClusters = 4;
  static constexpr int kClusterPoints = 32;
  static constexpr int kDemos = 16;
  static constexpr int kDemoPoints = 16;
  static constexpr int kVelWindow = 5;
  static constexpr int kSteps = 20;
  static constexpr int kSamples = 32;
  static constexpr int kJoints = 7;
  static constexpr int kFrames = 12;
  static constexpr int kInducing = 48;
  static constexpr int kObstacles = 2;
  /// Planner steps evaluated side by side (Config::kStepLanes): 1 on a scalar FPU.
  static constexpr int kStepLanes = 1;
};

/// Capacities of the fuzzing preset: a model of 2 clusters and 4 demos on the 7-joint Baxter arm
/// is about 7 KiB (float), so a fuzzer executes it thousands of times a second.
struct FuzzCapacity {
  static constexpr int kDim = 3;
  static constexpr int kWindow = 16;
  static constexpr int kClusters = 2;
  static constexpr int kClusterPoints = 8;
  static constexpr int kDemos = 4;
  static constexpr int kDemoPoints = 8;
  static constexpr int kVelWindow = 3;
  static constexpr int kSteps = 5;
  static constexpr int kSamples = 8;
  static constexpr int kJoints = 7;
  static constexpr int kFrames = 10;  ///< Baxter's chain (the MCU preset's 12 would repeat its Chain type)
  static constexpr int kInducing = 8;
  static constexpr int kObstacles = 1;
};

namespace config_detail {
template <class Cap, class = void>
struct StepLanes {
  static constexpr int value = 4;
};
template <class Cap>
struct StepLanes<Cap, std::void_t<decltype(Cap::kStepLanes)>> {
  static constexpr int value = Cap::kStepLanes;
};
}  // namespace config_detail

/// Number of capacity fields a model file records (order of Config::capacities()).
constexpr int kCapacityFieldCount = 13;

template <typename Scalar_, typename Cap>
struct Config {
  using Scalar = Scalar_;
  using Capacity = Cap;
  static constexpr int kDim = Cap::kDim;
  static constexpr int kWindow = Cap::kWindow;
  static constexpr int kClusters = Cap::kClusters;
  static constexpr int kClusterPoints = Cap::kClusterPoints;
  static constexpr int kDemos = Cap::kDemos;
  static constexpr int kDemoPoints = Cap::kDemoPoints;
  static constexpr int kVelWindow = Cap::kVelWindow;
  static constexpr int kSteps = Cap::kSteps;
  static constexpr int kSamples = Cap::kSamples;
  static constexpr int kJoints = Cap::kJoints;
  static constexpr int kFrames = Cap::kFrames;
  static constexpr int kInducing = Cap::kInducing;
  static constexpr int kObstacles = Cap::kObstacles;
  /// Reward feature dimension: descriptor (K) + robot end-effector position (3).
  static constexpr int kFeatures = kClusters + 3;
  /// Steps of a path the planner evaluates side by side (forward kinematics and reward, one lane
  /// each: planner.hpp): the preset's kStepLanes if it has one, else 4 (one AVX2 vector of
  /// doubles, one SSE2 or NEON vector of floats). Not a capacity (no model file records it), but
  /// a result's bits depend on it: the same preset gives the same bits on every target.
  static constexpr int kStepLanes = config_detail::StepLanes<Cap>::value;

  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "motionflow: Scalar must be float or double");
  static_assert(kDim == 3, "motionflow: hand positions are 3-D (kDim == 3)");
  static_assert(kWindow >= 2 && kWindow <= 4096, "motionflow: kWindow must be in [2, 4096]");
  static_assert(kClusters >= 1 && kClusters <= 64, "motionflow: kClusters must be in [1, 64]");
  static_assert(kClusterPoints >= 2 && kClusterPoints <= 1024, "motionflow: kClusterPoints must be in [2, 1024]");
  static_assert(kDemos >= 1 && kDemos <= 1024, "motionflow: kDemos must be in [1, 1024]");
  static_assert(kDemoPoints >= 2 && kDemoPoints <= 1024, "motionflow: kDemoPoints must be in [2, 1024]");
  static_assert(kVelWindow >= 2 && kVelWindow <= kWindow && kVelWindow <= 32,
                "motionflow: kVelWindow must be in [2, min(kWindow, 32)]");
  static_assert(kSteps >= 3 && kSteps <= 1024, "motionflow: kSteps must be in [3, 1024]");
  static_assert(kSamples >= 1 && kSamples <= 100000, "motionflow: kSamples must be in [1, 100000]");
  static_assert(kJoints >= 3 && kJoints <= 32, "motionflow: kJoints must be in [3, 32] (3 = Cartesian mode)");
  static_assert(kFrames >= kJoints + 1 && kFrames <= 64, "motionflow: kFrames must be in [kJoints + 1, 64]");
  static_assert(kInducing >= 1 && kInducing <= 8192, "motionflow: kInducing must be in [1, 8192]");
  static_assert(kObstacles >= 0 && kObstacles <= 64, "motionflow: kObstacles must be in [0, 64]");
  static_assert(kStepLanes == 1 || kStepLanes == 2 || kStepLanes == 4 || kStepLanes == 8,
                "motionflow: kStepLanes must be 1, 2, 4 or 8");

  /// The capacities in the order a model file records them.
  static constexpr std::uint32_t capacity(int i) {
    const int v[kCapacityFieldCount] = {kDim,  kWindow, kClusters, kClusterPoints, kDemos,    kDemoPoints, kVelWindow,
                                        kSteps, kSamples, kJoints,  kFrames,        kInducing, kObstacles};
    return static_cast<std::uint32_t>(v[i]);
  }
};

using SbcDouble = Config<double, SbcCapacity>;  ///< default preset
using SbcFloat = Config<float, SbcCapacity>;
using McuFloat = Config<float, McuCapacity>;
using McuDouble = Config<double, McuCapacity>;
using FuzzFloat = Config<float, FuzzCapacity>;
using FuzzDouble = Config<double, FuzzCapacity>;

/// Names of the capacity fields, for messages (index as in Config::capacity).
inline const char* capacity_name(int i) {
  static const char* const kNames[kCapacityFieldCount] = {
      "dim",   "window",  "clusters", "cluster_points", "demos",    "demo_points", "vel_window",
      "steps", "samples", "joints",   "frames",         "inducing", "obstacles"};
  return (i >= 0 && i < kCapacityFieldCount) ? kNames[i] : "?";
}

}  // namespace mf
