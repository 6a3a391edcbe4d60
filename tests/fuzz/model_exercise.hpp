// Shared by the model fuzz targets (fuzz_model_load, fuzz_model_patch): load bytes for every
// preset this build knows and, when a load succeeds, use the model: a Recognizer runs over a few
// samples and, with planning sections, the Planner makes one plan; every output must be finite
// (and the plan inside the joint limits). Any non-finite output is a finding (abort).
//
// Cost per call: the loads for presets whose header does not match stop at the header (O(1));
// the matching one is one pass over the bytes plus, when it validates, 12 recognizer pushes and
// one plan (S plan samples of the preset). Heavy objects are static (one Slot per preset).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "motionflow/config.hpp"
#include "motionflow/model.hpp"
#include "motionflow/model_format.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/recognizer.hpp"

namespace mf_fuzz {

[[noreturn]] inline void finding(const char* cfg, const char* what, int index) {
  std::fprintf(stderr, "fuzz_model: %s: %s (index %d) on a model that load_model accepted\n", cfg, what, index);
  std::abort();
}

template <typename T>
inline void require_finite(const char* cfg, const char* what, const T* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) finding(cfg, what, i);
}

// Heavy objects live in static storage (the SbcDouble planner alone is ~0.6 MB).
template <class Cfg>
struct Slot {
  mf::Model<Cfg> model;
  mf::Recognizer<Cfg> rec;
  mf::Planner<Cfg> planner;
  mf::Plan<Cfg> plan;
  mf::PlanRequest<Cfg> request;
  typename Cfg::Scalar weights[Cfg::kDemos];
};

/// 1 if Cfg accepted the bytes (and the model passed its use), else 0.
template <class Cfg>
int exercise(const unsigned char* bytes, std::size_t size, const char* name) {
  using T = typename Cfg::Scalar;
  static Slot<Cfg> s;
  mf::LoadDiagnostics diag;
  const mf::Status st = mf::load_model<Cfg>(bytes, size, &s.model, &diag);
  // MF_FUZZ_VERBOSE=1: one line per input and preset (the CI stage checks that the seeds load).
  static const bool verbose = std::getenv("MF_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "fuzz_model: seed %zu bytes %s %s\n", size, name, mf::status_name(st));
  if (st != mf::Status::kOk) return 0;
  const mf::Model<Cfg>& m = s.model;
  if (!m.valid) finding(name, "model not marked valid", -1);

  // Recognition: a short straight motion through the first training point of cluster 0, at the
  // model's rate (clamped to sane times; the recognizer handles any grid step).
  if (s.rec.bind(m) != mf::Status::kOk) finding(name, "Recognizer::bind failed", -1);
  const T x0[3] = {mf::gp_point(m.cluster[0], 0, 0), mf::gp_point(m.cluster[0], 0, 1), mf::gp_point(m.cluster[0], 0, 2)};
  double dt = m.dt;
  if (!(dt > 1e-6 && dt < 1e3)) dt = 0.1;
  for (int i = 0; i < 12; ++i) {
    T x[3];
    for (int c = 0; c < 3; ++c) x[c] = x0[c] + static_cast<T>(0.01 * (c + 1) * (i - 6));
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) break;  // overflow of the probe itself
    const mf::Status ps = s.rec.push(0.5 * dt * i, x);
    if (ps != mf::Status::kOk) finding(name, "push of a valid sample failed", i);
  }
  const int k = s.rec.clusters();
  if (k != m.num_clusters) finding(name, "clusters() differs from the model", k);
  require_finite(name, "descriptor", s.rec.descriptor(), k);
  require_finite(name, "distances", s.rec.distances(), k);
  require_finite(name, "demo distances", s.rec.demo_distances(), s.rec.demos());
  const int best = s.rec.most_likely();
  if (best < 0 || best >= k) finding(name, "most_likely out of range", best);
  const T conf = s.rec.confidence();
  if (!std::isfinite(conf) || conf < T(0) || conf > T(1) + T(1e-4)) finding(name, "confidence outside [0, 1]", best);
  const mf::Status ws = s.rec.demo_weights(s.weights);
  if (ws == mf::Status::kOk) require_finite(name, "demo weights", s.weights, m.num_demos);

  // Planning: one plan from the rest posture.
  if (!m.has_planning || ws != mf::Status::kOk) return 1;
  if (s.planner.bind(m) != mf::Status::kOk) return 1;  // a chain the kinematics rejects: reported, not a crash
  s.request = mf::PlanRequest<Cfg>{};
  const auto rest = s.planner.chain().rest_posture();
  for (int j = 0; j < Cfg::kJoints; ++j) s.request.q_now[j] = rest[j];
  s.request.descriptor = s.rec.descriptor();
  s.request.demo_weights = s.weights;
  s.request.seed = 7;
  s.planner.plan(s.request, &s.plan);
  const int nj = s.plan.joints;
  for (int t = 0; t < Cfg::kSteps; ++t) {
    require_finite(name, "plan q", s.plan.q[t], nj);
    require_finite(name, "plan ee", s.plan.ee[t], 3);
    for (int p = 0; p < 4; ++p) require_finite(name, "plan arm points", s.plan.points[p][t], 3);
    for (int j = 0; j < nj; ++j)
      if (s.plan.q[t][j] < s.planner.chain().lower(j) || s.plan.q[t][j] > s.planner.chain().upper(j))
        finding(name, "plan outside the joint limits", t * 100 + j);
  }
  const T scalars[] = {s.plan.ik_error, s.plan.entropy, s.plan.ess, s.plan.tau, s.plan.reward};
  require_finite(name, "plan ik_error/entropy/ess/tau/reward", scalars, 5);
  return 1;
}

/// Loads (and, when valid, exercises) the bytes for every preset: SbcDouble, SbcFloat, McuFloat,
/// FuzzFloat, FuzzDouble. Returns how many presets accepted them.
inline int load_all(const unsigned char* bytes, std::size_t size) {
  return exercise<mf::SbcDouble>(bytes, size, "SbcDouble") + exercise<mf::SbcFloat>(bytes, size, "SbcFloat") +
         exercise<mf::McuFloat>(bytes, size, "McuFloat") + exercise<mf::FuzzFloat>(bytes, size, "FuzzFloat") +
         exercise<mf::FuzzDouble>(bytes, size, "FuzzDouble");
}

}  // namespace mf_fuzz
