// motionflow-bench's shared parts (bench.cpp: the timed run and --callgrind; bound.cpp: --bound):
// the run-time objects over a model file, the requests both modes measure, the model's actual
// GP sizes, and the arithmetic work of one recognizer update and one replan (the counts the
// measured figures are divided by). Desktop code (heap, exceptions, printf).
//
// Arithmetic work (docs/architecture.md "Cost"), from the model's actual sizes, not its capacities:
//   recognizer update, one grid sample, every sample computed: over the K cluster GPs and the M
//     demo GPs of n points each, n (n + 1) / 2 multiply-adds (the triangular solve) + n (2 D + 1)
//     (kernel distances and the mean), and n exponentials;
//   replan, one sampling round: S T N_A reward exponentials (N_A: the inducing points the plan
//     evaluates, Planner::num_active()), S J T^2 / 2 multiply-adds (the GRP samples L z) and S T
//     forward kinematics.
// A ratio "measured / count" is instructions (or ns) per unit of that count; "at L lanes" is the
// measured instructions over count / L (the lower bound if every multiply-add were one L-wide
// vector instruction and nothing else cost anything).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

namespace mf::bench {

/// The capacity presets the bench is built for (--float, --mcu).
enum class Preset { kSbcDouble, kSbcFloat, kMcuFloat };

struct Stats {
  double median, p99, max, mean;
};
inline Stats stats(std::vector<double> v) {
  if (v.empty()) return Stats{0, 0, 0, 0};
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  const auto at = [&](double q) {
    const auto last = static_cast<double>(v.size() - 1);
    return v[static_cast<std::size_t>(std::min(last, std::floor(q * last)))];
  };
  return Stats{at(0.5), at(0.99), v.back(), s / static_cast<double>(v.size())};
}
inline double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
inline double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

/// A long stream at the model rate: the demos one after another, time continuing, `pushes`
/// samples (times ts, hand positions ps).
inline void model_rate_stream(const apps::DemoSet& demos, double rate, int pushes, std::vector<double>* ts,
                              std::vector<Eigen::Vector3d>* ps) {
  ts->clear();
  ps->clear();
  double t = 0;
  while (static_cast<int>(ts->size()) < pushes)
    for (const auto& d : demos.demos)
      for (std::size_t i = 0; i < d.t.size() && static_cast<int>(ts->size()) < pushes; ++i) {
        ts->push_back(t);
        ps->push_back(d.h[i]);
        t += 1.0 / rate;
      }
}

// The run-time objects over one model file (large: on the heap).
template <class Cfg>
struct Runtime {
  mf::port::ModelFile file;
  std::unique_ptr<mf::Model<Cfg>> model = std::make_unique<mf::Model<Cfg>>();
  std::unique_ptr<mf::Recognizer<Cfg>> rec = std::make_unique<mf::Recognizer<Cfg>>();
  std::unique_ptr<mf::Planner<Cfg>> planner = std::make_unique<mf::Planner<Cfg>>();
  std::unique_ptr<mf::Plan<Cfg>> plan = std::make_unique<mf::Plan<Cfg>>();
  std::unique_ptr<mf::Predictor<Cfg>> predictor = std::make_unique<mf::Predictor<Cfg>>();
  std::unique_ptr<mf::Prediction<Cfg>> prediction = std::make_unique<mf::Prediction<Cfg>>();

  /// Loads the model file (objects not bound yet); false with the reason on stderr.
  bool load(const std::string& path) {
    std::string err;
    if (mf::port::load_model_file<Cfg>(path, &file, model.get(), &err)) return true;
    std::fprintf(stderr, "motionflow-bench: %s\n", err.c_str());
    return false;
  }
};

// The observation of request k: the first 60 % of test demo k (mid-motion, as when the node
// replans).
template <class Cfg>
void observe_demo(mf::Recognizer<Cfg>& rec, const mf::apps::DemoSet& demos, std::size_t k) {
  const auto& d = demos.demos[k % demos.demos.size()];
  rec.reset();
  for (std::size_t i = 0; i < d.t.size() && d.t[i] - d.t.front() <= 0.6 * d.duration(); ++i) rec.push_vec(d.t[i], d.h[i]);
}

// Request k: that observation, its demo weights (into w) and partner prediction, from the rest
// posture, seed k + 1. The request points into rec, w and prediction.
template <class Cfg>
mf::PlanRequest<Cfg> replan_request(mf::Recognizer<Cfg>& rec, mf::Predictor<Cfg>& predictor, mf::Prediction<Cfg>& prediction,
                                    const mf::Planner<Cfg>& planner, const mf::apps::DemoSet& demos, std::size_t k,
                                    typename Cfg::Scalar* w) {
  observe_demo(rec, demos, k);
  rec.demo_weights(w);
  predictor.predict(rec, mf::PredictRequest{}, &prediction);
  mf::PlanRequest<Cfg> rq;
  rq.descriptor = rec.descriptor();
  rq.demo_weights = w;
  rq.prior_path = prediction.path;
  rq.prior_velocity_end = prediction.velocity_end;
  rq.seed = k + 1;
  const auto rest = planner.chain().rest_posture();
  for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
  return rq;
}

/// Point counts of a model's GPs (the work is proportional to these, not to the capacity).
struct GpSizes {
  int count = 0, min = 0, median = 0, max = 0, total = 0;
  double triangle = 0;  ///< sum of n (n + 1) / 2
};
template <class Gp>
GpSizes gp_sizes(const Gp* gp, int count) {
  GpSizes s;
  s.count = count;
  std::vector<int> n;
  for (int i = 0; i < count; ++i) n.push_back(gp[i].n);
  if (n.empty()) return s;
  std::sort(n.begin(), n.end());
  s.min = n.front();
  s.max = n.back();
  s.median = n[n.size() / 2];
  for (int x : n) {
    s.total += x;
    s.triangle += 0.5 * x * (x + 1.0);
  }
  return s;
}
/// "4 cluster GPs of 128 / 128 / 128 points (min / median / max; 512 in all, capacity 128 each)"
inline std::string describe(const GpSizes& s, const char* what, int capacity) {
  char b[200];
  std::snprintf(b, sizeof b, "%d %s of %d / %d / %d points (min / median / max; %d in all, capacity %d each)", s.count, what,
                s.min, s.median, s.max, s.total, capacity);
  return b;
}

/// Arithmetic work of one recognizer update (one grid sample, every sample computed).
struct UpdateWork {
  GpSizes clusters, demos;
  double madds = 0, exps = 0;
};
template <class Cfg>
UpdateWork update_work(const mf::Model<Cfg>& m) {
  UpdateWork w;
  w.clusters = gp_sizes(m.cluster, m.num_clusters);
  w.demos = gp_sizes(m.demo, m.num_demos);
  const double n = w.clusters.total + w.demos.total;
  w.madds = w.clusters.triangle + w.demos.triangle + n * (2 * Cfg::kDim + 1);
  w.exps = n;
  return w;
}

/// Arithmetic work of one sampling round of a replan with na inducing points evaluated.
struct ReplanWork {
  double exps = 0, madds = 0, fk = 0;
};
template <class Cfg>
ReplanWork replan_work(int na, int joints) {
  constexpr double S = Cfg::kSamples, T = Cfg::kSteps;
  return ReplanWork{S * T * na, S * joints * T * T / 2, S * T};
}

/// Vector lanes of a 128-bit unit (SSE2, NEON) for the scalar type.
template <class Cfg>
constexpr int lanes128() {
  return static_cast<int>(16 / sizeof(typename Cfg::Scalar));
}

/// Largest |q difference| (rad or m) between two plans' joint trajectories.
template <class Cfg>
double plan_difference(const mf::Plan<Cfg>& a, const mf::Plan<Cfg>& b, int joints) {
  double d = 0;
  for (int t = 0; t < Cfg::kSteps; ++t)
    for (int j = 0; j < joints; ++j) d = std::max(d, std::fabs(static_cast<double>(a.q[t][j]) - static_cast<double>(b.q[t][j])));
  return d;
}

}  // namespace mf::bench
