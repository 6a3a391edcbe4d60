// The binary model file: its layout, described once. The writer (apps/train/model_writer.cpp)
// and the loader (model.hpp) both walk kSections, the table of sections below; the full
// description is docs/model-format.md; keep the two in step.
//
//   [0, 128)            header (little-endian)
//   [128, 128 + 24 n)   section table: n entries {u32 id, u32 elem_bytes, u64 offset, u64 size}
//   sections            in the order of kSections, each at an offset that is a multiple of its
//                       alignment (64), in increasing offset order
//
// Header fields (byte offset: type name):
//   0: char[8] magic "MFLOWMDL"    8: u32 format_version      12: u32 scalar_bytes (4 | 8)
//  16: u32 header_size (128)       20: u32 section_count      24: u64 file_size
//  32: u32 crc32 (IEEE, over the whole file with these 4 bytes read as zero)
//  36: u32 flags (0)               40: u32 capacities[16] (Config::capacity order, rest 0)
// 104: u64 model_id                112: 16 bytes zero
//
// Adding a section (one entry here; the compiler then names what else must follow):
//   1. a SectionId and a kSections entry: name, element type, group, shape from the
//      capacities (SectionDims), checks; the loader checks its presence, size and values and the
//      writer lays it out from this entry alone;
//   2. apps/train/model_writer.cpp, SectionWriter::write: a case that writes its values (-Wswitch
//      names the missing case), from a TrainedModel field (model_writer.hpp);
//   3. model.hpp: a Model field, bound at the end of load_model, and any check between its values
//      and the rest of the model.
// tests/model_format/test_model_section.cpp does exactly this with a dummy section in a test build
// (MF_MODEL_TEST_SECTION). A new section changes every model file: kVersion and the fixtures
// (bash toolchains/regenerate-fixtures.sh) follow.
#pragma once

#include <cstddef>
#include <cstdint>

#include "motionflow/gp.hpp"

namespace mf::format {

constexpr char kMagic[8] = {'M', 'F', 'L', 'O', 'W', 'M', 'D', 'L'};
constexpr std::uint32_t kVersion = 3;  ///< 2: the partner-prediction sections (19-21) and parameters (40-42);
                                       ///< 3: GP blocks in the padded, column-pair layout (gp.hpp)
constexpr std::uint32_t kHeaderSize = 128;
constexpr std::uint32_t kEntrySize = 24;
constexpr std::uint32_t kAlign = 64;
constexpr std::uint32_t kMaxSections = 32;
constexpr int kCapacitySlots = 16;

enum HeaderOffset : std::uint32_t {
  kOffMagic = 0,
  kOffVersion = 8,
  kOffScalarBytes = 12,
  kOffHeaderSize = 16,
  kOffSectionCount = 20,
  kOffFileSize = 24,
  kOffCrc = 32,
  kOffFlags = 36,
  kOffCapacities = 40,
  kOffModelId = 104,
};



/// Fields of the counts section (u32).
enum CountField : int {
  kNumClusters = 0,
  kNumDemos = 1,
  kVelWindowUsed = 2,
  kNumInducing = 3,
  kNumFrames = 4,
  kNumJoints = 5,
  kArmKind = 6,        ///< ArmKind
  kFrameHand = 7,      ///< frame indices of the four arm points (obstacle test)
  kFrameWrist = 8,
  kFrameElbow = 9,
  kFrameShoulder = 10,
  kIkIterations = 11,
  kHasPlanning = 12,   ///< 1 when the planning sections are present
  kCountFields = 32,
};

/// Fields of the params section (f64).
enum ParamField : int {
  kRate = 0,               ///< model rate (Hz)
  kGpLengthscale = 1,      ///< shared by every cluster model
  kGpSignalVar = 2,
  kGpNoiseVar = 3,
  kDemoGpLengthscale = 4,  ///< shared by every per-demo model
  kDemoGpSignalVar = 5,
  kDemoGpNoiseVar = 6,
  kDcosEps = 7,            ///< velocity scale (units/s) of the dcos zero-velocity guard
  kVelLengthscale = 8,     ///< GP-derivative estimator: time lengthscale (s), informational
  kVelNoiseVar = 9,        ///< informational
  kRewardLenPhi = 10,      ///< reward kernel lengthscales on scaled features
  kRewardLenX = 11,
  kRewardLambda = 12,
  kRewardBeta = 13,
  kGrpEps = 14,
  kGrpLengthscale = 15,    ///< informational (weights are precomputed)
  kGrpNoiseVar = 16,       ///< informational
  kObsAlpha = 17,          ///< barrier constants (mm)
  kObsBeta = 18,
  kObsGamma = 19,
  kObsEpsilon = 20,
  kEssFraction = 21,       ///< target effective sample size / S for the softmax temperature
  kIkDamping = 22,
  kDataToRobotScale = 23,  ///< p_robot = s R p_data + t
  kDataToRobotR = 24,      ///< 9 values, row-major, [24, 33)
  kDataToRobotT = 33,      ///< 3 values, [33, 36)
  kMeanDuration = 36,      ///< mean training demo duration (s)
  kDemoWeightTemp = 37,    ///< final-pose weights softmax(-d^2 / temp); the paper's is 1
  kWindowDefault = 38,     ///< default recognition window (grid samples, <= kWindow), trained
  kRestGate = 39,          ///< speed below which a grid sample is "at rest" and not windowed; 0 = off (paper)
  kPredictRidge = 40,      ///< partner prediction: observation noise / mean human variance (trained)
  kPredictTemp = 41,       ///< partner prediction: cluster responsibilities softmax(-d^2 / temp) (trained)
  kMotionPause = 42,       ///< a pause longer than this (grid samples) after the onset starts a new motion; 0 never
  kPredictShape = 43,      ///< partner prediction: weight of the per-sample shape log-likelihood in the responsibilities
  kSwitchWindow = 45,      ///< recent windowed samples that may displace the rest (change of intention); 0 off
  kRewardWeight = 44,      ///< weight of the reward in the sample scores (trained; 1 = the paper's; 0: the prior mean when free)
  kParamFields = 64,
};

/// Valid range of one params entry, checked by load_model (kModelBadParameter naming the entry,
/// its value and this range; LoadDiagnostics::param). Closed ranges [lo, hi]; `integer` entries
/// must also be whole numbers; `planning` entries are checked only in a model with the planning
/// sections (a recognition-only model never reads them). Entries 46..63 are reserved and must be
/// 0. Derivation (docs/model-format.md, "Parameter ranges"): every value the trainer writes from
/// recordings in metres or millimetres at 1 Hz .. 10 kHz (recorded rates are 29-325 Hz), with at
/// least a factor 100 of margin on each side of the trainer's own choices; lengths are in data
/// units (m or mm), speeds in data units/s.
struct ParamRange {
  int field;
  const char* name;  ///< for messages ("rate", "gp_lengthscale", ...)
  double lo, hi;
  bool integer;
  bool planning;
};

constexpr ParamRange kParamRanges[] = {
    {kRate, "rate", 1.0, 1e4, false, false},                          // Hz; trainer --rate (default 10)
    {kGpLengthscale, "gp_lengthscale", 1e-6, 1e6, false, false},      // 0.02..0.5 x the data's RMS radius, or --lengthscale
    {kGpSignalVar, "gp_signal_var", 1e-3, 1e3, false, false},         // trainer: 1
    {kGpNoiseVar, "gp_noise_var", 1e-6, 1e3, false, false},           // trainer: 1e-3..0.3
    {kDemoGpLengthscale, "demo_gp_lengthscale", 1e-6, 1e6, false, false},
    {kDemoGpSignalVar, "demo_gp_signal_var", 1e-3, 1e3, false, false},
    {kDemoGpNoiseVar, "demo_gp_noise_var", 1e-6, 1e3, false, false},
    {kDcosEps, "dcos_eps", 1e-9, 1e9, false, false},                  // 0.25 x the p90 hand speed
    {kVelLengthscale, "vel_lengthscale", 0.0, 1e6, false, false},     // s, informational
    {kVelNoiseVar, "vel_noise_var", 0.0, 1e6, false, false},          // informational
    {kRewardLenPhi, "reward_len_phi", 1e-6, 1e3, false, true},        // on features scaled to [0, 1]
    {kRewardLenX, "reward_len_x", 1e-6, 1e3, false, true},
    {kRewardLambda, "reward_lambda", 0.0, 1e6, false, true},          // informational (alpha is precomputed)
    {kRewardBeta, "reward_beta", 0.0, 1e6, false, true},              // informational
    {kGrpEps, "grp_eps", 1e-9, 0.499, false, true},                   // trainer: 0.01
    {kGrpLengthscale, "grp_lengthscale", 0.0, 1e6, false, true},      // informational
    {kGrpNoiseVar, "grp_noise_var", 0.0, 1e6, false, true},           // informational
    {kObsAlpha, "obs_alpha", 0.0, 1e6, false, true},                  // mm; the paper's 100
    {kObsBeta, "obs_beta", -1e6, 1e6, false, true},                   // the paper's -12.8
    {kObsGamma, "obs_gamma", 1e-30, 1e6, false, true},                // the paper's 5.73e-9
    {kObsEpsilon, "obs_epsilon", 1e-30, 1e6, false, true},            // the paper's 1e-6
    {kEssFraction, "ess_fraction", 1e-6, 1.0, false, true},           // trainer --ess-fraction (default 0.1)
    {kIkDamping, "ik_damping", 1e-9, 1e3, false, true},
    {kDataToRobotScale, "data_to_robot_scale", 1e-6, 1e6, false, true},  // 1e-3 for data in mm
    {kDataToRobotR + 0, "data_to_robot_R[0]", -1.0001, 1.0001, false, true},  // a rotation (also checked orthonormal)
    {kDataToRobotR + 1, "data_to_robot_R[1]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 2, "data_to_robot_R[2]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 3, "data_to_robot_R[3]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 4, "data_to_robot_R[4]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 5, "data_to_robot_R[5]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 6, "data_to_robot_R[6]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 7, "data_to_robot_R[7]", -1.0001, 1.0001, false, true},
    {kDataToRobotR + 8, "data_to_robot_R[8]", -1.0001, 1.0001, false, true},
    {kDataToRobotT + 0, "data_to_robot_t[0]", -1e6, 1e6, false, true},  // robot units (m)
    {kDataToRobotT + 1, "data_to_robot_t[1]", -1e6, 1e6, false, true},
    {kDataToRobotT + 2, "data_to_robot_t[2]", -1e6, 1e6, false, true},
    {kMeanDuration, "mean_duration", 0.0, 1e6, false, false},         // s
    {kDemoWeightTemp, "demo_weight_temp", 1e-6, 1e6, false, false},   // trainer: 1e-3..10
    {kWindowDefault, "window", 2.0, 4096.0, true, false},             // grid samples, also <= the preset's kWindow
    {kRestGate, "rest_gate", 0.0, 1e9, false, false},                 // 0 or dcos_eps
    {kPredictRidge, "predict_ridge", 1e-6, 1e6, false, true},         // trainer: 0.1..100
    {kPredictTemp, "predict_temp", 1e-6, 1e6, false, true},           // trainer: 1e-3..1
    {kMotionPause, "motion_pause", 0.0, 1e9, true, false},            // grid samples
    {kPredictShape, "predict_shape", 0.0, 1e6, false, true},
    {kRewardWeight, "reward_weight", 0.0, 1.0, false, true},          // trainer: 0 or 1
    {kSwitchWindow, "switch_window", 0.0, 4095.0, true, false},       // grid samples, also < window
};
constexpr int kParamRangeCount = static_cast<int>(sizeof kParamRanges / sizeof kParamRanges[0]);
constexpr bool param_ranges_in_order() {
  for (int i = 0; i < kParamRangeCount; ++i)
    if (kParamRanges[i].field != i || !(kParamRanges[i].lo <= kParamRanges[i].hi)) return false;
  return true;
}
static_assert(param_ranges_in_order(), "kParamRanges: one entry per params field, in field order");

/// Bound on the magnitude of every value of the scalar (S) sections, checked by load_model
/// (kModelValueOutOfRange naming the section and the element). The trainer's largest values are
/// GP weights: alpha = (K + sw2 I)^-1 y with |alpha| <= sqrt(n) max|y| / sw2, at most ~4e8 for
/// hand speeds up to 1e4 data units/s (10 m/s in mm), n <= 1024 and sw2 >= 1e-3 (the trainer's
/// smallest noise); coordinates (data units, robot metres) are far below. With |value| <= 1e9 a
/// GP mean of n <= 1024 terms stays below 1e12 and its square below 1e24, finite in float.
constexpr double kMaxValue = 1e9;
/// Bound on the durations of the demo timing section (s): onset in [0, kMaxDuration], motion
/// duration in (0, kMaxDuration], recording duration in [onset, kMaxDuration].
constexpr double kMaxDuration = 1e6;
/// Bound on the joint limits of the chain data (rad or m): -kMaxJointLimit <= lower < upper <=
/// kMaxJointLimit (the bundled arms: within +-pi rad; a URDF's continuous joint: +-pi).
constexpr double kMaxJointLimit = 1e3;

enum class ArmKind : std::uint32_t { kCartesian = 0, kBaxter = 1, kManipulatorX = 2, kUrdf = 3 };

enum class FrameType : std::uint32_t { kFixed = 0, kRevolute = 1, kPrismatic = 2 };

/// Per-frame chain data: origin rotation (9, row-major), origin translation (3), joint axis (3),
/// lower, upper, rest, sampling gain (4), pad (1).
constexpr int kChainStride = 20;
enum ChainField : int { kChainR = 0, kChainP = 9, kChainAxis = 12, kChainLower = 15, kChainUpper = 16, kChainRest = 17, kChainGain = 18 };

constexpr int kLabelBytes = 32;

/// Section ids (the kSections entry of each says its element type and size).
enum class SectionId : std::uint32_t {
  kCounts = 1,
  kParams = 2,
  kVelocityFir = 3,
  kClusterSizes = 4,
  kClusterGp = 5,
  kDemoSizes = 6,
  kDemoGp = 7,
  kDemoRobot = 8,
  kDemoCluster = 9,
  kClusterLabels = 10,
  // Planning (optional as a group):
  kRewardScale = 11,
  kRewardInducing = 12,
  kRewardAlpha = 13,
  kGrpMeanWeights = 14,
  kGrpCovFactor = 15,
  kChainTypes = 16,
  kChainData = 17,
  kJointNames = 18,
  // Partner prediction (planning group; predictor.hpp), each demo from its human onset to its end:
  kDemoHumanMotion = 19,
  kDemoRobotMotion = 20,
  kDemoTiming = 21,
#ifdef MF_MODEL_TEST_SECTION
  kTestSection = 22,  ///< test builds only (tests/model_format/test_model_section.cpp)
#endif
};

/// Element type of a section: bytes per element, or the file's scalar (4: float, 8: double).
enum class Elem : std::uint32_t { kU8 = 1, kU32 = 4, kF64 = 8, kScalar = 0 };
constexpr std::uint32_t elem_bytes(Elem e, std::uint32_t scalar_bytes) noexcept {
  return e == Elem::kScalar ? scalar_bytes : static_cast<std::uint32_t>(e);
}

/// The capacities (Config::capacity order) a section's shape is made of, by name.
struct SectionDims {
  std::uint64_t dim, clusters, cluster_points, demos, demo_points, vel_window, steps, joints, frames, inducing;
  std::uint64_t features;  ///< reward features: clusters + 3 (Config::kFeatures)
};
constexpr SectionDims section_dims(const std::uint32_t* capacities) noexcept {
  const std::uint32_t* c = capacities;
  return SectionDims{c[0], c[2], c[3], c[4], c[5], c[6], c[7], c[9], c[10], c[11], std::uint64_t{c[2]} + 3};
}
/// Elements of one GP block of capacity n (gp.hpp).
constexpr std::uint64_t gp_block(std::uint64_t n, std::uint64_t dim) noexcept {
  return gp_block_size(static_cast<int>(n), static_cast<int>(dim));
}

/// Value checks of a section (besides its presence and size). kValues: every element, read as
/// the file's scalar, finite and of magnitude at most kMaxValue; applied where the element size
/// is the scalar size. So the u32 sections marked kValues are checked in float files only (as
/// floats: a u32 at or above 0x7F800000 is refused there as non-finite), as the loader always
/// has. params has ranges instead (kParamRanges), the u8 sections a NUL check (load_model).
enum SectionCheck : std::uint32_t { kNoValueCheck = 0, kValues = 1 };

/// One section of the file: everything the writer needs to lay it out and the loader needs to
/// find it, size it and check its values. Sections beyond these checks (counts within
/// capacity, Cholesky factors, chains, ...) are checked by load_model (model.hpp).
struct SectionSpec {
  SectionId id;
  const char* name;  ///< for messages ("cluster_gp", ...)
  Elem elem;
  bool planning;     ///< planning group: required when counts[kHasPlanning] is 1 (else optional)
  std::uint64_t (*count)(const SectionDims&);  ///< elements, from the capacities
  std::uint32_t align;  ///< byte alignment of its offset in the file
  std::uint32_t checks;  ///< SectionCheck
};

/// Every section, in file order (the writer's order; the loader's order of checks).
// clang-format off
constexpr SectionSpec kSections[] = {
    {SectionId::kCounts, "counts", Elem::kU32, false,
     [](const SectionDims&) -> std::uint64_t { return kCountFields; }, kAlign, kValues},          // CountField
    {SectionId::kParams, "params", Elem::kF64, false,
     [](const SectionDims&) -> std::uint64_t { return kParamFields; }, kAlign, kNoValueCheck},    // ParamField (kParamRanges)
    {SectionId::kVelocityFir, "velocity_fir", Elem::kScalar, false,                                // FIR table, row n-1 = n weights
     [](const SectionDims& d) { return d.vel_window * d.vel_window; }, kAlign, kValues},
    {SectionId::kClusterSizes, "cluster_sizes", Elem::kU32, false,                                // points used per cluster model
     [](const SectionDims& d) { return d.clusters; }, kAlign, kValues},
    {SectionId::kClusterGp, "cluster_gp", Elem::kScalar, false,                                   // one GP block per cluster (gp.hpp)
     [](const SectionDims& d) { return d.clusters * gp_block(d.cluster_points, d.dim); }, kAlign, kValues},
    {SectionId::kDemoSizes, "demo_sizes", Elem::kU32, false,
     [](const SectionDims& d) { return d.demos; }, kAlign, kValues},
    {SectionId::kDemoGp, "demo_gp", Elem::kScalar, false,
     [](const SectionDims& d) { return d.demos * gp_block(d.demo_points, d.dim); }, kAlign, kValues},
    {SectionId::kDemoRobot, "demo_robot", Elem::kScalar, false,                                   // robot path at T normalised times, final pos, final vel
     [](const SectionDims& d) { return d.demos * (3 * d.steps + 6); }, kAlign, kValues},
    {SectionId::kDemoCluster, "demo_cluster", Elem::kU32, false,                                  // cluster of each training demo
     [](const SectionDims& d) { return d.demos; }, kAlign, kValues},
    {SectionId::kClusterLabels, "cluster_labels", Elem::kU8, false,                               // NUL-padded majority label per cluster (may be empty)
     [](const SectionDims& d) { return d.clusters * kLabelBytes; }, kAlign, kNoValueCheck},
    {SectionId::kRewardScale, "reward_scale", Elem::kScalar, true,                                // feature min[F], max[F]
     [](const SectionDims& d) { return 2 * d.features; }, kAlign, kValues},
    {SectionId::kRewardInducing, "reward_inducing", Elem::kScalar, true,                          // scaled inducing features
     [](const SectionDims& d) { return d.inducing * d.features; }, kAlign, kValues},
    {SectionId::kRewardAlpha, "reward_alpha", Elem::kScalar, true,
     [](const SectionDims& d) { return d.inducing; }, kAlign, kValues},
    {SectionId::kGrpMeanWeights, "grp_mean_weights", Elem::kScalar, true,                         // GRP posterior-mean weights on the 3 anchors
     [](const SectionDims& d) { return d.steps * 3; }, kAlign, kValues},
    {SectionId::kGrpCovFactor, "grp_cov_factor", Elem::kScalar, true,                             // packed lower Cholesky of the GRP covariance
     [](const SectionDims& d) { return d.steps * (d.steps + 1) / 2; }, kAlign, kValues},
    {SectionId::kChainTypes, "chain_types", Elem::kU32, true,                                     // FrameType per frame
     [](const SectionDims& d) { return d.frames; }, kAlign, kValues},
    {SectionId::kChainData, "chain_data", Elem::kScalar, true,                                    // ChainField per frame
     [](const SectionDims& d) { return d.frames * kChainStride; }, kAlign, kValues},
    {SectionId::kJointNames, "joint_names", Elem::kU8, true,                                      // NUL-padded joint names (for the plan message)
     [](const SectionDims& d) { return d.joints * kLabelBytes; }, kAlign, kNoValueCheck},
    {SectionId::kDemoHumanMotion, "demo_human_motion", Elem::kScalar, true,                       // human path at T normalised phases (data frame)
     [](const SectionDims& d) { return d.demos * 3 * d.steps; }, kAlign, kValues},
    {SectionId::kDemoRobotMotion, "demo_robot_motion", Elem::kScalar, true,                       // robot path at the same phases (robot frame)
     [](const SectionDims& d) { return d.demos * 3 * d.steps; }, kAlign, kValues},
    {SectionId::kDemoTiming, "demo_timing", Elem::kScalar, true,                                  // onset (s after the demo's first sample), motion duration, recording duration (s)
     [](const SectionDims& d) { return d.demos * 3; }, kAlign, kValues},
#ifdef MF_MODEL_TEST_SECTION
    {SectionId::kTestSection, "test_section", Elem::kScalar, false,
     [](const SectionDims& d) { return d.clusters * 2; }, kAlign, kValues},
#endif
};
// clang-format on
constexpr int kSectionCount = static_cast<int>(sizeof kSections / sizeof kSections[0]);

constexpr int section_id_max() {
  int m = 0;
  for (const SectionSpec& s : kSections) m = static_cast<int>(s.id) > m ? static_cast<int>(s.id) : m;
  return m;
}
/// The largest section id (ids are 1..kSectionIdMax, each once).
constexpr int kSectionIdMax = section_id_max();
constexpr bool sections_well_formed() {
  for (int i = 0; i < kSectionCount; ++i) {
    if (static_cast<int>(kSections[i].id) != i + 1 || kSections[i].align == 0 || kSections[i].align % 8 != 0 ||
        kAlign % kSections[i].align != 0)
      return false;
  }
  return kSectionCount <= static_cast<int>(kMaxSections);
}
static_assert(sections_well_formed(), "kSections: ids 1, 2, ... in order, alignments dividing kAlign");

/// The entry of a section id (null for an id no section has).
constexpr const SectionSpec* section_spec(std::uint32_t id) noexcept {
  return id >= 1 && id <= static_cast<std::uint32_t>(kSectionIdMax) ? &kSections[id - 1] : nullptr;
}
constexpr const SectionSpec& section_spec(SectionId id) noexcept { return kSections[static_cast<std::uint32_t>(id) - 1]; }

/// CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of data, continuing from crc
/// (pass 0 to start). Slicing-by-8, 8 KiB of constant tables (eight bytes per step).
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0) noexcept;

/// Little-endian readers (the only supported host byte order; checked at load).
inline std::uint32_t read_u32(const unsigned char* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline std::uint64_t read_u64(const unsigned char* p) noexcept {
  return static_cast<std::uint64_t>(read_u32(p)) | (static_cast<std::uint64_t>(read_u32(p + 4)) << 32);
}

}  // namespace mf::format
