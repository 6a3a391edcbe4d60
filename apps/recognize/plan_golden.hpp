// One plan per recorded demonstration with the core's Recognizer, Predictor and Planner: the part
// of `motionflow plan` that the regression test (tests/regression) shares, so both make the plan
// the same way and read / write the same golden CSV (docs/fixtures.md, "Plan goldens").
//
// Planning a demo at observation ratio r (the controller's replan, from rest):
//   1. reset the recognizer and push the first observed_samples(r, n) raw samples with their
//      recorded times (push_prefix, as for the recognition goldens);
//   2. mf::Predictor::predict with a default PredictRequest (the rest of the partner's motion);
//   3. mf::Planner::plan with the recognizer's descriptor and final-pose weights, the prediction's
//      path and end velocity as the prior (PriorMean::kPredicted), q_now = the chain's rest
//      posture, no obstacles, the given seed and reward weight (PlanRequest::reward_weight: < 0
//      = the model's trained weight, the controller's; 1 = the paper's); every other field the
//      PlanRequest default.
// If the predictor fails, no plan is made: the row's plan status is kNotReady, ESS 0 and q 0.
//
// Golden / output CSV, one row per (demo, plan step), T = the preset's kSteps rows per demo:
//   demo,label,ratio,samples,seed,reward_weight,predict_status,plan_status,ess,step,q0,...,q{J-1}
// J = the model's joints. Results (ess, q) are printed to round trip: %.17g for a double model,
// %.9g for a float one (strtod then a cast to the model's scalar gives the same bits). ratio is
// and reward_weight are inputs (%.6g); statuses are mf::status_name. demo and label are quoted as RFC 4180 says
// (csv_field).
// Header only; desktop and test code (allocates, throws DataError).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/status.hpp"
#include "recognize/early_recognition.hpp"

namespace mf::apps {

/// Observation ratio and seed of the plan goldens and the defaults of `motionflow plan`.
constexpr double kPlanGoldenRatio = 0.6;
constexpr std::uint64_t kPlanGoldenSeed = 1;

struct PlanRow {
  std::string demo, label;
  double ratio = 0;
  int samples = 0;
  std::uint64_t seed = 0;
  double reward_weight = -1;         ///< PlanRequest::reward_weight (< 0: the model's)
  std::string predict_status, plan_status;
  int scalar_bytes = 8;              ///< 8 or 4: the model's scalar (sets the printed precision)
  double ess = 0;
  std::vector<std::vector<double>> q;  ///< q[step][joint]
};

/// The recognizer, predictor and planner of one model (bound to it), on the heap (large).
template <class Cfg>
struct PlanWorkspace {
  std::unique_ptr<Recognizer<Cfg>> rec = std::make_unique<Recognizer<Cfg>>();
  std::unique_ptr<Predictor<Cfg>> predictor = std::make_unique<Predictor<Cfg>>();
  std::unique_ptr<Planner<Cfg>> planner = std::make_unique<Planner<Cfg>>();
  std::unique_ptr<Prediction<Cfg>> prediction = std::make_unique<Prediction<Cfg>>();
  std::unique_ptr<Plan<Cfg>> plan = std::make_unique<Plan<Cfg>>();
  std::vector<typename Cfg::Scalar> weights = std::vector<typename Cfg::Scalar>(Cfg::kDemos);

  /// Binds all three to `model`; false if one refuses it.
  bool bind(const Model<Cfg>& model) {
    return rec->bind(model) == Status::kOk && predictor->bind(model) == Status::kOk &&
           planner->bind(model) == Status::kOk;
  }
};

/// One demo's plan (steps above). Throws DataError if the recognizer rejects a sample.
template <class Cfg>
PlanRow plan_demo(PlanWorkspace<Cfg>& w, const Demo& d, double ratio, std::uint64_t seed, double reward_weight) {
  using T = typename Cfg::Scalar;
  PlanRow r;
  r.demo = d.id;
  r.label = d.label;
  r.ratio = ratio;
  r.samples = observed_samples(ratio, d.t.size());
  r.seed = seed;
  r.reward_weight = reward_weight;
  r.scalar_bytes = static_cast<int>(sizeof(T));
  push_prefix(*w.rec, d, r.samples);
  const Status ps = w.predictor->predict(*w.rec, PredictRequest{}, w.prediction.get());
  r.predict_status = status_name(ps);
  *w.plan = Plan<Cfg>{};
  if (ps == Status::kOk) {
    if (w.rec->demo_weights(w.weights.data()) != Status::kOk)
      throw DataError("demo " + d.id + ": no final-pose weights after " + std::to_string(r.samples) + " samples");
    PlanRequest<Cfg> rq;
    rq.descriptor = w.rec->descriptor();
    rq.demo_weights = w.weights.data();
    rq.prior = PriorMean::kPredicted;
    rq.prior_path = w.prediction->path;
    rq.prior_velocity_end = w.prediction->velocity_end;
    rq.seed = seed;
    rq.reward_weight = static_cast<T>(reward_weight);
    const auto rest = w.planner->chain().rest_posture();
    for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = rest[j];
    w.planner->plan(rq, w.plan.get());  // its status is in the plan
  }
  const Plan<Cfg>& p = *w.plan;
  r.plan_status = status_name(p.status);
  r.ess = static_cast<double>(p.ess);
  const int joints = w.planner->chain().joints();
  for (int t = 0; t < Cfg::kSteps; ++t) {
    std::vector<double> q;
    for (int j = 0; j < joints; ++j) q.push_back(static_cast<double>(p.q[t][j]));
    r.q.push_back(std::move(q));
  }
  return r;
}

inline std::string plan_csv_header(int joints) {
  return numbered_header("demo,label,ratio,samples,seed,reward_weight,predict_status,plan_status,ess,step", "q", joints);
}

/// The demo's rows (one per step), each ending in a newline.
inline std::string format_plan_rows(const PlanRow& r) {
  const char* fmt = r.scalar_bytes == 4 ? ",%.9g" : ",%.17g";
  char buf[64];
  std::string head = csv_field(r.demo) + "," + csv_field(r.label) + ",";
  std::snprintf(buf, sizeof buf, "%.6g", r.ratio);  // an input: printed as given
  head += buf;
  head += "," + std::to_string(r.samples) + "," + std::to_string(r.seed);
  std::snprintf(buf, sizeof buf, ",%.6g", r.reward_weight);
  head += buf;
  head += "," + r.predict_status + "," + r.plan_status;
  std::snprintf(buf, sizeof buf, fmt, r.ess);
  head += buf;
  std::string s;
  for (std::size_t t = 0; t < r.q.size(); ++t) {
    s += head + "," + std::to_string(t);
    for (double v : r.q[t]) {
      std::snprintf(buf, sizeof buf, fmt, v);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

/// Parses a plan CSV as written by format_plan_rows (header first; a demo's rows consecutive,
/// steps 0, 1, ... in order). Values are read as double (cast them to the model's scalar to
/// compare bits). Throws DataError naming path:line.
inline std::vector<PlanRow> parse_plan_csv(const std::string& text, const std::string& path) {
  std::vector<PlanRow> rows;
  int joints = -1;
  for_each_golden_line(text, path, [&](int lineno, const std::string& line, const std::vector<std::string>& f) {
    auto fail = [&](const std::string& what) { throw DataError(path + ":" + std::to_string(lineno) + ": " + what); };
    auto num = [&](const std::string& v) { return golden_number(v, path, lineno); };
    if (joints < 0) {
      joints = static_cast<int>(f.size()) - 10;
      if (joints < 1 || line != plan_csv_header(joints)) fail("expected the header " + plan_csv_header(joints < 1 ? 1 : joints));
      return;
    }
    if (static_cast<int>(f.size()) != 10 + joints) fail("expected " + std::to_string(10 + joints) + " fields");
    const int step = static_cast<int>(num(f[9]));
    if (step == 0) {
      PlanRow r;
      r.demo = f[0];
      r.label = f[1];
      r.ratio = num(f[2]);
      r.samples = static_cast<int>(num(f[3]));
      r.seed = static_cast<std::uint64_t>(num(f[4]));
      r.reward_weight = num(f[5]);
      r.predict_status = f[6];
      r.plan_status = f[7];
      r.ess = num(f[8]);
      rows.push_back(std::move(r));
    } else if (rows.empty() || rows.back().demo != f[0] || static_cast<int>(rows.back().q.size()) != step) {
      fail("step " + f[9] + " of demo " + f[0] + " out of order (a demo's steps run 0, 1, ... on consecutive rows)");
    }
    std::vector<double> q;
    for (int j = 0; j < joints; ++j) q.push_back(num(f[static_cast<std::size_t>(10 + j)]));
    rows.back().q.push_back(std::move(q));
  });
  if (joints < 0) throw DataError(path + ": empty file (no header)");
  return rows;
}

}  // namespace mf::apps
