// A trained model as a const view over the bytes of a model file (docs/model-format.md; the
// sections' layout is the table format::kSections, model_format.hpp).
//
// load_model() validates the bytes completely and then fills a Model<Cfg> whose pointers point
// into those bytes: nothing is copied and nothing is allocated, so a file read or mapped into
// memory at boot, or an array linked into flash, is used in place. The bytes must stay alive and
// unchanged while the Model is used, and must be aligned to 8 bytes (64 recommended).
//
// Cost: one pass over the file (CRC-32, and a finiteness and magnitude check of every value:
// format::kMaxValue) plus a check of every used Cholesky factor: O(file size). The header checks
// (magic, version, scalar, size, capacities) come before the CRC pass, so bytes for another
// preset are refused in O(1). Every params entry is checked against its stated range
// (format::kParamRanges). On failure *out is left untouched and the returned status names the
// first check that failed; LoadDiagnostics (optional) says where, and for a value out of range
// which value (`what`), the value found and its valid range.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "motionflow/config.hpp"
#include "motionflow/gp.hpp"
#include "motionflow/model_format.hpp"
#include "motionflow/status.hpp"

namespace mf {

/// Where a load failed (for messages). Fields that do not apply are -1 / 0.
struct LoadDiagnostics {
  int capacity_field = -1;     ///< index into Config::capacity() for kModelCapacityMismatch
  std::uint32_t section = 0;   ///< section id for section errors
  int index = -1;              ///< element / cluster / demo / frame index where it applies
  std::uint64_t expected = 0;  ///< expected value (size, capacity, ...)
  std::uint64_t found = 0;     ///< value found in the file
  /// For kModelBadParameter / kModelValueOutOfRange / kModelNonFinite on a value: what it is
  /// (a params entry's name, e.g. "rate", or a section's value, e.g. "demo_timing onset"), the
  /// value found and its valid range [lo, hi] (static strings; null when not a value check).
  const char* what = nullptr;
  double value = 0, lo = 0, hi = 0;
  bool integer = false;  ///< the range admits whole numbers only
};

template <class Cfg>
struct Model {
  using Config = Cfg;
  using T = typename Cfg::Scalar;
  static constexpr int D = Cfg::kDim;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int W = Cfg::kVelWindow;
  static constexpr int Steps = Cfg::kSteps;
  static constexpr int F = Cfg::kFeatures;
  static constexpr int NF = Cfg::kFrames;
  static constexpr int kDemoRobotStride = 3 * Steps + 6;
  static constexpr int kDemoTimingStride = 3;

  bool valid = false;
  std::uint64_t id = 0;
  const std::uint32_t* counts = nullptr;  ///< format::CountField
  const double* params = nullptr;         ///< format::ParamField

  // Recognition.
  double rate = 0, dt = 0;
  int num_clusters = 0;
  int num_demos = 0;
  int vel_window = 0;
  T dcos_eps = T(0);
  T demo_weight_temp = T(1);   ///< final-pose weight temperature (trained; the paper's is 1)
  int window = 0;              ///< default recognition window (grid samples), <= Cfg::kWindow
  T rest_gate = T(0);          ///< speed under which samples are not windowed (0: every sample, the paper)
  const T* vel_fir = nullptr;  ///< W x W
  GpView<T, D> cluster[K];
  GpView<T, D> demo[M];
  const T* demo_robot = nullptr;  ///< M x kDemoRobotStride (robot frame)
  const std::uint32_t* demo_cluster = nullptr;
  const char* labels = nullptr;  ///< K x kLabelBytes

  // Planning (has_planning == false: the planner returns kModelNoPlanning).
  bool has_planning = false;
  int num_inducing = 0;
  const T* reward_min = nullptr;  ///< F
  const T* reward_max = nullptr;  ///< F
  const T* reward_u = nullptr;    ///< NU x F (scaled)
  const T* reward_alpha = nullptr;
  T reward_inv2l2_phi = T(0), reward_inv2l2_x = T(0);
  const T* grp_mean_w = nullptr;  ///< Steps x 3
  const T* grp_cov_l = nullptr;   ///< packed Steps x Steps
  T grp_eps = T(0);
  int num_frames = 0, num_joints = 0;
  format::ArmKind arm = format::ArmKind::kCartesian;
  const std::uint32_t* frame_types = nullptr;
  const T* chain = nullptr;  ///< NF x format::kChainStride
  const char* joint_names = nullptr;  ///< kJoints x kLabelBytes
  int arm_points[4] = {0, 0, 0, 0};  ///< hand, wrist, elbow, shoulder frame indices
  int ik_iterations = 0;
  T ik_damping = T(0);
  T obs_alpha = T(0), obs_beta = T(0), obs_gamma = T(0), obs_epsilon = T(0);
  T ess_fraction = T(0);
  T reward_weight = T(1);  ///< weight of R in the sample scores (trained); 0: a free plan is its prior mean
  // Partner prediction (with planning; predictor.hpp).
  const T* demo_human_motion = nullptr;  ///< M x 3 Steps, data frame, from each demo's onset
  const T* demo_robot_motion = nullptr;  ///< M x 3 Steps, robot frame, same phases
  const T* demo_timing = nullptr;        ///< M x kDemoTimingStride: onset, motion duration, recording duration (s)
  T predict_ridge = T(0), predict_temp = T(0), predict_shape = T(0);
  int motion_pause = 0;  ///< grid samples (recognition; 0 = a pause never starts a new motion)
  int switch_window = 0;  ///< grid samples of the change-of-intention rule (recognizer.hpp); 0 off
#ifdef MF_MODEL_TEST_SECTION
  const T* test_section = nullptr;  ///< test builds: format::SectionId::kTestSection, 2 K values
#endif

  /// Majority label of cluster k ("" if none); never null.
  const char* cluster_label(int k) const noexcept {
    return (labels && k >= 0 && k < num_clusters) ? labels + k * format::kLabelBytes : "";
  }
  /// Name of joint j ("" without planning); never null.
  const char* joint_name(int j) const noexcept {
    return (joint_names && j >= 0 && j < num_joints) ? joint_names + j * format::kLabelBytes : "";
  }
  double param(int field) const noexcept { return params ? params[field] : 0.0; }
};

namespace detail {

struct SectionRef {
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t elem = 0;
  bool present = false;
};

inline Status fail(LoadDiagnostics* d, Status s, std::uint32_t section = 0, int index = -1, std::uint64_t expected = 0,
                   std::uint64_t found = 0) noexcept {
  if (d) {
    d->section = section;
    d->index = index;
    d->expected = expected;
    d->found = found;
  }
  return s;
}

/// A value outside [lo, hi]: fail() plus what / value / range.
inline Status fail_value(LoadDiagnostics* d, Status s, std::uint32_t section, int index, const char* what, double value,
                         double lo, double hi, bool integer = false) noexcept {
  if (d) {
    fail(d, s, section, index);
    d->what = what;
    d->value = value;
    d->lo = lo;
    d->hi = hi;
    d->integer = integer;
  }
  return s;
}

inline bool in_range(double v, double lo, double hi) noexcept { return v >= lo && v <= hi; }

/// Name of a section, for messages ("cluster_gp", ...: format::kSections); "?" for another id.
const char* section_name(std::uint32_t id) noexcept;

/// Checks the header, CRC and section table common to every Config; fills the section refs.
Status check_container(const unsigned char* b, std::size_t size, std::uint32_t scalar_bytes,
                       const std::uint32_t* capacities, SectionRef* refs /* [kSectionIdMax + 1] */,
                       LoadDiagnostics* diag) noexcept;

}  // namespace detail

/// Validates `bytes` as a model for Cfg and fills *out with views into them. See file comment.
template <class Cfg>
Status load_model(const void* bytes, std::size_t size, Model<Cfg>* out, LoadDiagnostics* diag = nullptr) noexcept {
  using T = typename Cfg::Scalar;
  using namespace format;
  constexpr int D = Cfg::kDim, K = Cfg::kClusters, N = Cfg::kClusterPoints, M = Cfg::kDemos, ND = Cfg::kDemoPoints,
                W = Cfg::kVelWindow, Steps = Cfg::kSteps, F = Cfg::kFeatures, NU = Cfg::kInducing, NF = Cfg::kFrames;
  if (diag) *diag = LoadDiagnostics{};
  if (out == nullptr || bytes == nullptr) return Status::kInvalidArgument;
  if (reinterpret_cast<std::uintptr_t>(bytes) % 8 != 0) return Status::kModelUnaligned;
  const auto* b = static_cast<const unsigned char*>(bytes);

  std::uint32_t caps[kCapacitySlots] = {};
  for (int i = 0; i < kCapacityFieldCount; ++i) caps[i] = Cfg::capacity(i);
  detail::SectionRef sec[kSectionIdMax + 1];
  Status st = detail::check_container(b, size, static_cast<std::uint32_t>(sizeof(T)), caps, sec, diag);
  if (st != Status::kOk) return st;

  // Every section of the table (model_format.hpp): present (planning sections only with
  // planning), with this Cfg's element size and count.
  const std::uint32_t sb = static_cast<std::uint32_t>(sizeof(T));
  const SectionDims dims = section_dims(caps);
  auto ref = [&](SectionId id) -> const detail::SectionRef& { return sec[static_cast<int>(id)]; };
  {
    const SectionSpec& c = section_spec(SectionId::kCounts);
    const auto& r = ref(SectionId::kCounts);
    const std::uint64_t want = c.count(dims) * elem_bytes(c.elem, sb);
    if (!r.present) return detail::fail(diag, Status::kModelSectionMissing, static_cast<std::uint32_t>(c.id));
    if (r.elem != elem_bytes(c.elem, sb) || r.size != want)
      return detail::fail(diag, Status::kModelSectionSize, static_cast<std::uint32_t>(c.id), -1, want, r.size);
  }
  const auto* counts = reinterpret_cast<const std::uint32_t*>(b + ref(SectionId::kCounts).offset);
  const bool planning = counts[kHasPlanning] != 0;
  if (counts[kHasPlanning] > 1)
    return detail::fail(diag, Status::kModelBadCounts, static_cast<std::uint32_t>(SectionId::kCounts), kHasPlanning, 1,
                        counts[kHasPlanning]);
  for (const SectionSpec& s : kSections) {
    const auto& r = sec[static_cast<int>(s.id)];
    const auto sid = static_cast<std::uint32_t>(s.id);
    if (!r.present) {
      if (s.planning && !planning) continue;
      return detail::fail(diag, Status::kModelSectionMissing, sid);
    }
    const std::uint32_t elem = elem_bytes(s.elem, sb);
    if (r.elem != elem || r.size != s.count(dims) * elem)
      return detail::fail(diag, Status::kModelSectionSize, sid, -1, s.count(dims) * elem, r.size);
  }
  auto sptr = [&](SectionId id) { return reinterpret_cast<const T*>(b + ref(id).offset); };
  auto uptr = [&](SectionId id) { return reinterpret_cast<const std::uint32_t*>(b + ref(id).offset); };
  const auto* params = reinterpret_cast<const double*>(b + ref(SectionId::kParams).offset);

  // Every stored value finite and of magnitude at most kMaxValue (model_format.hpp).
  const auto ps = static_cast<std::uint32_t>(SectionId::kParams);
  for (int i = 0; i < kParamFields; ++i)
    if (!std::isfinite(params[i]))
      return detail::fail_value(diag, Status::kModelNonFinite, ps, i, i < kParamRangeCount ? kParamRanges[i].name : "reserved",
                                params[i], i < kParamRangeCount ? kParamRanges[i].lo : 0.0,
                                i < kParamRangeCount ? kParamRanges[i].hi : 0.0);
  for (const SectionSpec& s : kSections) {
    if (!(s.checks & kValues) || elem_bytes(s.elem, sb) != sb || !sec[static_cast<int>(s.id)].present) continue;
    const auto sid = static_cast<std::uint32_t>(s.id);
    const T* p = reinterpret_cast<const T*>(b + sec[static_cast<int>(s.id)].offset);
    const std::uint64_t n = s.count(dims);
    for (std::uint64_t i = 0; i < n; ++i)
      if (!(std::fabs(p[i]) <= static_cast<T>(kMaxValue)))
        return detail::fail_value(diag, std::isfinite(p[i]) ? Status::kModelValueOutOfRange : Status::kModelNonFinite, sid,
                                  static_cast<int>(i), s.name, static_cast<double>(p[i]), -kMaxValue, kMaxValue);
  }

  // Counts within capacity.
  const auto cs = static_cast<std::uint32_t>(SectionId::kCounts);
  auto bad_count = [&](int field, std::uint64_t lo, std::uint64_t hi) {
    return counts[field] < lo || counts[field] > hi;
  };
  if (bad_count(kNumClusters, 1, K)) return detail::fail(diag, Status::kModelBadCounts, cs, kNumClusters, K, counts[kNumClusters]);
  if (bad_count(kNumDemos, 1, M)) return detail::fail(diag, Status::kModelBadCounts, cs, kNumDemos, M, counts[kNumDemos]);
  if (bad_count(kVelWindowUsed, 2, W))
    return detail::fail(diag, Status::kModelBadCounts, cs, kVelWindowUsed, W, counts[kVelWindowUsed]);
  const int nk = static_cast<int>(counts[kNumClusters]);
  const int nd = static_cast<int>(counts[kNumDemos]);
  const std::uint32_t* csz = uptr(SectionId::kClusterSizes);
  const std::uint32_t* dsz = uptr(SectionId::kDemoSizes);
  const std::uint32_t* dcl = uptr(SectionId::kDemoCluster);
  for (int k = 0; k < nk; ++k)
    if (csz[k] < 1 || csz[k] > static_cast<std::uint32_t>(N))
      return detail::fail(diag, Status::kModelBadCounts, static_cast<std::uint32_t>(SectionId::kClusterSizes), k, N, csz[k]);
  for (int i = 0; i < nd; ++i) {
    if (dsz[i] < 1 || dsz[i] > static_cast<std::uint32_t>(ND))
      return detail::fail(diag, Status::kModelBadCounts, static_cast<std::uint32_t>(SectionId::kDemoSizes), i, ND, dsz[i]);
    if (dcl[i] >= static_cast<std::uint32_t>(nk))
      return detail::fail(diag, Status::kModelBadCounts, static_cast<std::uint32_t>(SectionId::kDemoCluster), i, static_cast<std::uint64_t>(nk), dcl[i]);
  }
  const char* labels = reinterpret_cast<const char*>(b + ref(SectionId::kClusterLabels).offset);
  for (int k = 0; k < K; ++k)
    if (labels[k * kLabelBytes + kLabelBytes - 1] != '\0')
      return detail::fail(diag, Status::kModelBadParameter, static_cast<std::uint32_t>(SectionId::kClusterLabels), k);

  // Every params entry in its stated range (kParamRanges; planning entries with planning only),
  // the reserved entries 0; then the rules between entries.
  for (const ParamRange& r : kParamRanges) {
    if (r.planning && !planning) continue;
    const double v = params[r.field];
    if (!detail::in_range(v, r.lo, r.hi) || (r.integer && v != std::floor(v)))
      return detail::fail_value(diag, Status::kModelBadParameter, ps, r.field, r.name, v, r.lo, r.hi, r.integer);
  }
  for (int i = kParamRangeCount; i < kParamFields; ++i)
    if (params[i] != 0.0) return detail::fail_value(diag, Status::kModelBadParameter, ps, i, "reserved", params[i], 0.0, 0.0);
  if (params[kWindowDefault] > static_cast<double>(Cfg::kWindow))
    return detail::fail_value(diag, Status::kModelBadParameter, ps, kWindowDefault, "window (this preset's kWindow)",
                              params[kWindowDefault], 2.0, static_cast<double>(Cfg::kWindow), true);
  if (!(params[kSwitchWindow] < params[kWindowDefault]))
    return detail::fail_value(diag, Status::kModelBadParameter, ps, kSwitchWindow, "switch_window (below window)",
                              params[kSwitchWindow], 0.0, params[kWindowDefault] - 1.0, true);

  // Every used GP Cholesky factor must be one of K + sw2 I: positive diagonal of at least
  // sqrt(sw2) and every row of squared norm K_ii + sw2 = sf2 + sw2 (to 1e-3), and the block's
  // padding what the trainer writes (gp_padding_ok). This bounds what the forward substitution
  // can compute on a corrupted but CRC-consistent file.
  constexpr std::size_t cblock = gp_block_size(N, D), dblock = gp_block_size(ND, D);
  const T* cgp = sptr(SectionId::kClusterGp);
  const T* dgp = sptr(SectionId::kDemoGp);
  auto factor_ok = [](const T* block, int n, int cap, double sf2, double sw2) {
    const GpView<T, D> g = gp_bind_block<T, D>(block, n, cap, T(1), T(1));
    const double diag_min = 0.999 * std::sqrt(sw2), row = sf2 + sw2;
    for (int i = 0; i < n; ++i) {
      const double d = static_cast<double>(g.diag[i]);
      if (!(d > 0.0) || d < diag_min) return false;
      double q = sqr(d);  // row i's squared norm, walking the quads of columns: O(i)
      const T* col = g.quads;
      for (int p = 0; 4 * p < i; ++p) {
        const int r0 = gp_quad_start(p), len = g.ld - r0, in = i - 4 * p;
        if (in < 4) {  // row i inside quad p: its entries in tri
          for (int e = (in - 1) * in / 2; e < in * (in + 1) / 2; ++e) q += sqr(static_cast<double>(g.tri[6 * p + e]));
        } else {
          for (int c = 0; c < 4; ++c) q += sqr(static_cast<double>(col[c * len + i - r0]));
        }
        col += 4 * len;
      }
      if (!(std::fabs(q - row) <= 1e-3 * row)) return false;
    }
    return gp_padding_ok(g);
  };
  for (int k = 0; k < nk; ++k)
    if (!factor_ok(cgp + static_cast<std::size_t>(k) * cblock, static_cast<int>(csz[k]), N, params[kGpSignalVar],
                   params[kGpNoiseVar]))
      return detail::fail(diag, Status::kModelBadCholesky, static_cast<std::uint32_t>(SectionId::kClusterGp), k);
  for (int i = 0; i < nd; ++i)
    if (!factor_ok(dgp + static_cast<std::size_t>(i) * dblock, static_cast<int>(dsz[i]), ND, params[kDemoGpSignalVar],
                   params[kDemoGpNoiseVar]))
      return detail::fail(diag, Status::kModelBadCholesky, static_cast<std::uint32_t>(SectionId::kDemoGp), i);

  // Planning group.
  if (planning) {
    if (bad_count(kNumInducing, 1, NU))
      return detail::fail(diag, Status::kModelBadCounts, cs, kNumInducing, NU, counts[kNumInducing]);
    if (bad_count(kNumFrames, 1, NF)) return detail::fail(diag, Status::kModelBadChain, cs, kNumFrames, NF, counts[kNumFrames]);
    if (bad_count(kIkIterations, 1, 1000))
      return detail::fail(diag, Status::kModelBadCounts, cs, kIkIterations, 1000, counts[kIkIterations]);
    if (counts[kArmKind] > static_cast<std::uint32_t>(ArmKind::kUrdf))
      return detail::fail(diag, Status::kModelBadChain, cs, kArmKind, 3, counts[kArmKind]);
    const int nf = static_cast<int>(counts[kNumFrames]);
    const std::uint32_t* types = uptr(SectionId::kChainTypes);
    const T* chain = sptr(SectionId::kChainData);
    int joints = 0;
    for (int f = 0; f < nf; ++f) {
      if (types[f] > static_cast<std::uint32_t>(FrameType::kPrismatic))
        return detail::fail(diag, Status::kModelBadChain, static_cast<std::uint32_t>(SectionId::kChainTypes), f);
      const T* c = chain + f * kChainStride;
      // Origin rotation must be orthonormal (to 1e-4, float files included).
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
          T dot = T(0);
          for (int j = 0; j < 3; ++j) dot += c[kChainR + r * 3 + j] * c[kChainR + q * 3 + j];
          const T want = r == q ? T(1) : T(0);
          if (std::fabs(dot - want) > T(1e-4))
            return detail::fail(diag, Status::kModelBadChain, static_cast<std::uint32_t>(SectionId::kChainData), f);
        }
      if (types[f] != static_cast<std::uint32_t>(FrameType::kFixed)) {
        ++joints;
        const T an = std::sqrt(c[kChainAxis] * c[kChainAxis] + c[kChainAxis + 1] * c[kChainAxis + 1] +
                               c[kChainAxis + 2] * c[kChainAxis + 2]);
        if (std::fabs(an - T(1)) > T(1e-4) || !(c[kChainLower] < c[kChainUpper]) || c[kChainRest] < c[kChainLower] ||
            c[kChainRest] > c[kChainUpper] || c[kChainGain] < T(0))
          return detail::fail(diag, Status::kModelBadChain, static_cast<std::uint32_t>(SectionId::kChainData), f);
        const double lim = std::fmax(std::fabs(static_cast<double>(c[kChainLower])), std::fabs(static_cast<double>(c[kChainUpper])));
        if (!(lim <= kMaxJointLimit))
          return detail::fail_value(diag, Status::kModelBadChain, static_cast<std::uint32_t>(SectionId::kChainData), f,
                                    "joint limit", lim, -kMaxJointLimit, kMaxJointLimit);
      }
    }
    if (joints < 1 || joints > Cfg::kJoints || counts[kNumJoints] != static_cast<std::uint32_t>(joints))
      return detail::fail(diag, Status::kModelBadChain, cs, kNumJoints, static_cast<std::uint64_t>(joints), counts[kNumJoints]);
    for (int p = 0; p < 4; ++p)
      if (counts[kFrameHand + p] >= static_cast<std::uint32_t>(nf))
        return detail::fail(diag, Status::kModelBadChain, cs, kFrameHand + p, static_cast<std::uint64_t>(nf),
                            counts[kFrameHand + p]);
    // The data-to-robot rotation is orthonormal (to 1e-6).
    const double* R = params + kDataToRobotR;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) {
        const double dot = R[3 * r] * R[3 * q] + R[3 * r + 1] * R[3 * q + 1] + R[3 * r + 2] * R[3 * q + 2];
        if (!(std::fabs(dot - (r == q ? 1.0 : 0.0)) <= 1e-6))
          return detail::fail_value(diag, Status::kModelBadParameter, ps, kDataToRobotR + 3 * r + q,
                                    "data_to_robot_R (R R^T, not orthonormal)", dot, r == q ? 1.0 : 0.0, r == q ? 1.0 : 0.0);
      }
    const char* jn = reinterpret_cast<const char*>(b + ref(SectionId::kJointNames).offset);
    for (int j = 0; j < Cfg::kJoints; ++j)
      if (jn[j * kLabelBytes + kLabelBytes - 1] != '\0')
        return detail::fail(diag, Status::kModelBadParameter, static_cast<std::uint32_t>(SectionId::kJointNames), j);
    const T* timing = sptr(SectionId::kDemoTiming);
    const auto ts = static_cast<std::uint32_t>(SectionId::kDemoTiming);
    for (int i = 0; i < nd; ++i) {
      const double onset = static_cast<double>(timing[3 * i]), motion = static_cast<double>(timing[3 * i + 1]),
                   rec = static_cast<double>(timing[3 * i + 2]);
      if (!detail::in_range(onset, 0.0, kMaxDuration))
        return detail::fail_value(diag, Status::kModelBadParameter, ts, i, "demo_timing onset (s)", onset, 0.0, kMaxDuration);
      if (!(motion > 0.0 && motion <= kMaxDuration))
        return detail::fail_value(diag, Status::kModelBadParameter, ts, i, "demo_timing motion duration (s, > 0)", motion,
                                  0.0, kMaxDuration);
      if (!detail::in_range(rec, onset, kMaxDuration))
        return detail::fail_value(diag, Status::kModelBadParameter, ts, i, "demo_timing recording duration (s, >= onset)",
                                  rec, onset, kMaxDuration);
    }
    const T* covl = sptr(SectionId::kGrpCovFactor);
    for (int i = 0; i < Steps; ++i)
      if (!(covl[packed_index(i, i)] > T(0)))
        return detail::fail(diag, Status::kModelBadCholesky, static_cast<std::uint32_t>(SectionId::kGrpCovFactor), i);
  }

  // ---- everything checked: fill the view (cannot fail from here on) ----
  Model<Cfg>& m = *out;
  m = Model<Cfg>{};
  m.valid = true;
  m.id = read_u64(b + kOffModelId);
  m.counts = counts;
  m.params = params;
  m.rate = params[kRate];
  m.dt = 1.0 / m.rate;
  m.num_clusters = nk;
  m.num_demos = nd;
  m.vel_window = static_cast<int>(counts[kVelWindowUsed]);
  m.dcos_eps = static_cast<T>(params[kDcosEps]);
  m.demo_weight_temp = static_cast<T>(params[kDemoWeightTemp]);
  m.window = static_cast<int>(params[kWindowDefault]);
  m.rest_gate = static_cast<T>(params[kRestGate]);
  m.motion_pause = static_cast<int>(params[kMotionPause]);
  m.switch_window = static_cast<int>(params[kSwitchWindow]);
  m.vel_fir = sptr(SectionId::kVelocityFir);
  const T c_inv = static_cast<T>(1.0 / (2.0 * params[kGpLengthscale] * params[kGpLengthscale]));
  const T d_inv = static_cast<T>(1.0 / (2.0 * params[kDemoGpLengthscale] * params[kDemoGpLengthscale]));
  for (int k = 0; k < nk; ++k)
    m.cluster[k] = gp_bind_block<T, D>(cgp + static_cast<std::size_t>(k) * cblock, static_cast<int>(csz[k]), N, c_inv,
                                       static_cast<T>(params[kGpSignalVar]));
  for (int i = 0; i < nd; ++i)
    m.demo[i] = gp_bind_block<T, D>(dgp + static_cast<std::size_t>(i) * dblock, static_cast<int>(dsz[i]), ND, d_inv,
                                    static_cast<T>(params[kDemoGpSignalVar]));
  m.demo_robot = sptr(SectionId::kDemoRobot);
  m.demo_cluster = dcl;
  m.labels = labels;
  if (planning) {
    m.has_planning = true;
    m.num_inducing = static_cast<int>(counts[kNumInducing]);
    m.reward_min = sptr(SectionId::kRewardScale);
    m.reward_max = m.reward_min + F;
    m.reward_u = sptr(SectionId::kRewardInducing);
    m.reward_alpha = sptr(SectionId::kRewardAlpha);
    m.reward_inv2l2_phi = static_cast<T>(1.0 / (2.0 * params[kRewardLenPhi] * params[kRewardLenPhi]));
    m.reward_inv2l2_x = static_cast<T>(1.0 / (2.0 * params[kRewardLenX] * params[kRewardLenX]));
    m.grp_mean_w = sptr(SectionId::kGrpMeanWeights);
    m.grp_cov_l = sptr(SectionId::kGrpCovFactor);
    m.grp_eps = static_cast<T>(params[kGrpEps]);
    m.num_frames = static_cast<int>(counts[kNumFrames]);
    m.num_joints = static_cast<int>(counts[kNumJoints]);
    m.arm = static_cast<ArmKind>(counts[kArmKind]);
    m.frame_types = uptr(SectionId::kChainTypes);
    m.chain = sptr(SectionId::kChainData);
    m.joint_names = reinterpret_cast<const char*>(b + ref(SectionId::kJointNames).offset);
    for (int p = 0; p < 4; ++p) m.arm_points[p] = static_cast<int>(counts[kFrameHand + p]);
    m.ik_iterations = static_cast<int>(counts[kIkIterations]);
    m.ik_damping = static_cast<T>(params[kIkDamping]);
    m.obs_alpha = static_cast<T>(params[kObsAlpha]);
    m.obs_beta = static_cast<T>(params[kObsBeta]);
    m.obs_gamma = static_cast<T>(params[kObsGamma]);
    m.obs_epsilon = static_cast<T>(params[kObsEpsilon]);
    m.ess_fraction = static_cast<T>(params[kEssFraction]);
    m.reward_weight = static_cast<T>(params[kRewardWeight]);
    m.demo_human_motion = sptr(SectionId::kDemoHumanMotion);
    m.demo_robot_motion = sptr(SectionId::kDemoRobotMotion);
    m.demo_timing = sptr(SectionId::kDemoTiming);
    m.predict_ridge = static_cast<T>(params[kPredictRidge]);
    m.predict_temp = static_cast<T>(params[kPredictTemp]);
    m.predict_shape = static_cast<T>(params[kPredictShape]);
  }
#ifdef MF_MODEL_TEST_SECTION
  m.test_section = sptr(SectionId::kTestSection);
#endif
  return Status::kOk;
}

}  // namespace mf
