// The binary model file: layout constants shared by the writer (trainer) and the loader (core).
// The full description is docs/model-format.md; keep the two in step.
//
//   [0, 128)            header (little-endian)
//   [128, 128 + 24 n)   section table: n entries {u32 id, u32 elem_bytes, u64 offset, u64 size}
//   sections            each at an offset that is a multiple of 64, in increasing offset order
//
// Header fields (byte offset: type name):
//   0: char[8] magic "MFLOWMDL"    8: u32 format_version      12: u32 scalar_bytes (4 | 8)
//  16: u32 header_size (128)       20: u32 section_count      24: u64 file_size
//  32: u32 crc32 (IEEE, over the whole file with these 4 bytes read as zero)
//  36: u32 flags (0)               40: u32 capacities[16] (Config::capacity order, rest 0)
// 104: u64 model_id                112: 16 bytes zero
#pragma once

#include <cstddef>
#include <cstdint>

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

/// Section ids. Element type: u32, f64 or S (the file's scalar type). Sizes in elements.
enum class SectionId : std::uint32_t {
  kCounts = 1,           ///< u32[kCountFields]
  kParams = 2,           ///< f64[kParamFields]
  kVelocityFir = 3,      ///< S[W * W]                 FIR table, row n-1 = n weights
  kClusterSizes = 4,     ///< u32[K]                   points used per cluster model
  kClusterGp = 5,        ///< S[K * gp_block_size(N)] (gp.hpp)
  kDemoSizes = 6,        ///< u32[M]
  kDemoGp = 7,           ///< S[M * gp_block_size(Nd)]
  kDemoRobot = 8,        ///< S[M * (3 T + 6)]         robot path at T normalised times, final pos, final vel
  kDemoCluster = 9,      ///< u32[M]                   cluster of each training demo
  kClusterLabels = 10,   ///< u8[K * 32]               NUL-padded majority label per cluster (may be empty)
  // Planning (optional as a group):
  kRewardScale = 11,     ///< S[2 F]                   feature min[F], max[F]  (F = K + 3)
  kRewardInducing = 12,  ///< S[NU * F]                scaled inducing features
  kRewardAlpha = 13,     ///< S[NU]
  kGrpMeanWeights = 14,  ///< S[T * 3]                 GRP posterior-mean weights on the 3 anchors
  kGrpCovFactor = 15,    ///< S[T (T + 1) / 2]         packed lower Cholesky of the GRP covariance
  kChainTypes = 16,      ///< u32[kFrames]             0 fixed, 1 revolute, 2 prismatic
  kChainData = 17,       ///< S[kFrames * kChainStride]
  kJointNames = 18,      ///< u8[kJoints * 32]         NUL-padded joint names (for the plan message)
  // Partner prediction (planning group; predictor.hpp), each demo from its human onset to its end:
  kDemoHumanMotion = 19, ///< S[M * 3 T]               human path at T normalised phases (data frame)
  kDemoRobotMotion = 20, ///< S[M * 3 T]               robot path at the same phases (robot frame)
  kDemoTiming = 21,      ///< S[M * 3]                 onset (s after the demo's first sample), motion duration (s), recording duration (s)
};
constexpr int kSectionIdMax = 21;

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
