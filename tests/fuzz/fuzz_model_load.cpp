// libFuzzer target: arbitrary bytes as a model file (docs/fixtures.md, "Fuzzing").
//
// The bytes are copied into a heap buffer of exactly their size (malloc: 16-byte aligned, as
// load_model requires 8; AddressSanitizer sees any read past the end) and loaded for every preset
// this build knows (SbcDouble, SbcFloat, McuFloat). A second load uses a copy whose CRC-32 field
// is recomputed, so that mutations reach the checks behind the CRC (random bytes almost never
// carry a valid CRC). When a load succeeds the model must be usable: a Recognizer runs over a few
// samples and, with planning sections, the Planner makes one plan; every output must be finite
// (and the plan inside the joint limits). Any crash, sanitizer report or non-finite output is a
// finding (abort).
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

namespace {

[[noreturn]] void finding(const char* cfg, const char* what, int index) {
  std::fprintf(stderr, "fuzz_model_load: %s: %s (index %d) on a model that load_model accepted\n", cfg, what, index);
  std::abort();
}

template <typename T>
void require_finite(const char* cfg, const char* what, const T* v, int n) {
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

template <class Cfg>
void exercise(const unsigned char* bytes, std::size_t size, const char* name) {
  using T = typename Cfg::Scalar;
  static Slot<Cfg> s;
  mf::LoadDiagnostics diag;
  const mf::Status st = mf::load_model<Cfg>(bytes, size, &s.model, &diag);
  // MF_FUZZ_VERBOSE=1: one line per input and preset (the CI stage checks that the seeds load).
  static const bool verbose = std::getenv("MF_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "fuzz_model_load: seed %zu bytes %s %s\n", size, name, mf::status_name(st));
  if (st != mf::Status::kOk) return;
  const mf::Model<Cfg>& m = s.model;
  if (!m.valid) finding(name, "model not marked valid", -1);

  // Recognition: a short straight motion through the first training point of cluster 0, at the
  // model's rate (clamped to sane times; the recognizer handles any grid step).
  if (s.rec.bind(m) != mf::Status::kOk) finding(name, "Recognizer::bind failed", -1);
  const T* x0 = m.cluster[0].X;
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
  if (!m.has_planning || ws != mf::Status::kOk) return;
  if (s.planner.bind(m) != mf::Status::kOk) return;  // a chain the kinematics rejects: reported, not a crash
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
}

void load_all(const unsigned char* bytes, std::size_t size) {
  exercise<mf::SbcDouble>(bytes, size, "SbcDouble");
  exercise<mf::SbcFloat>(bytes, size, "SbcFloat");
  exercise<mf::McuFloat>(bytes, size, "McuFloat");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto* buf = static_cast<unsigned char*>(std::malloc(size > 0 ? size : 1));
  if (buf == nullptr) return 0;
  if (size > 0) std::memcpy(buf, data, size);
  load_all(buf, size);
  // Again with a valid CRC (and the same bytes otherwise), if the header holds a CRC field.
  if (size >= mf::format::kHeaderSize) {
    std::memset(buf + mf::format::kOffCrc, 0, 4);
    const std::uint32_t crc = mf::format::crc32(buf, size);
    const std::uint32_t old = mf::format::read_u32(data + mf::format::kOffCrc);
    if (crc != old) {
      for (unsigned i = 0; i < 4; ++i) buf[mf::format::kOffCrc + i] = static_cast<unsigned char>(crc >> (8 * i));
      load_all(buf, size);
    }
  }
  std::free(buf);
  return 0;
}
