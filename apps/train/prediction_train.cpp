#include "train/prediction_train.hpp"
#include "common/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "train/trainer.hpp"

namespace mf::apps {

namespace {


// Position at time tq of a path whose rows are evenly spaced over [t0, t0 + span] (held outside).
Eigen::RowVector3d at_time(const Eigen::MatrixXd& path, double t0, double span, double tq) {
  const Eigen::Index n = path.rows();
  if (n == 1 || !(span > 0)) return tq <= t0 ? path.row(0) : path.row(n - 1);
  const double pos = (tq - t0) / span * static_cast<double>(n - 1);
  if (pos <= 0) return path.row(0);
  if (pos >= static_cast<double>(n - 1)) return path.row(n - 1);
  const auto lo = static_cast<Eigen::Index>(std::floor(pos));
  const double f = pos - static_cast<double>(lo);
  return (1 - f) * path.row(lo) + f * path.row(lo + 1);
}

Eigen::MatrixXd to_robot_frame(const TrainedModel& m, const Eigen::MatrixXd& X) {
  return (m.data_to_robot_scale * (X * m.data_to_robot_R.transpose())).rowwise() + m.data_to_robot_t.transpose();
}

// The core objects over one serialised model (kept alive together).
template <class Cfg>
struct CoreModel {
  std::vector<std::uint64_t> bytes;
  std::unique_ptr<Model<Cfg>> model = std::make_unique<Model<Cfg>>();
  std::unique_ptr<Recognizer<Cfg>> rec = std::make_unique<Recognizer<Cfg>>();
  std::unique_ptr<Predictor<Cfg>> pred = std::make_unique<Predictor<Cfg>>();
  std::unique_ptr<Planner<Cfg>> planner = std::make_unique<Planner<Cfg>>();
  explicit CoreModel(const TrainedModel& tm) {
    const std::vector<unsigned char> b = serialize_model(tm, Capacities::of<Cfg>("loo"), 8);
    bytes.resize(b.size() / 8 + 1);
    std::memcpy(bytes.data(), b.data(), b.size());
    RecognizerOptions ro;
    ro.track_demos = false;
    if (load_model<Cfg>(bytes.data(), b.size(), model.get()) != Status::kOk || rec->bind(*model, ro) != Status::kOk ||
        pred->bind(*model) != Status::kOk || planner->bind(*model) != Status::kOk)
      throw ModelError("internal: the prediction model does not load");
  }
};

// The observation ratios of the predictor's leave-one-out (those of the evaluation) and of the
// reward weight's (fewer: each plan costs S T forward kinematics).
const std::vector<double> kRatios = {0.2, 0.4, 0.6, 0.8, 1.0};
const std::vector<double> kRewardRatios = {0.5, 1.0};
// At most this many held-out demos, spread evenly over the set (bounds the trainer's time).
constexpr int kPredictHeldOut = 48, kRewardHeldOut = 12;

std::vector<int> spread(int n, int at_most) {
  std::vector<int> v;
  const int m = std::min(n, at_most);
  for (int k = 0; k < m; ++k) v.push_back(static_cast<int>(static_cast<long>(k) * n / m));
  return v;
}

// Leave-one-out over the demos `which`: demo i is left out of its cluster's flow GP (so its own
// recognition is honest) and of the reward's training pairs (`refit_reward`); the recognizer is
// fed its grid samples up to each ratio and visit(core, i, now, D, rx) is called there (now: time
// of the newest grid sample, D: the demo's duration, rx: its robot grid path, robot frame). The
// predictor is told to exclude demo i by the visitor.
template <class Cfg, class Visit>
void for_each_held_out(const TrainResult& res, const std::vector<int>& which, const std::vector<double>& ratios, bool refit_reward,
                       Visit&& visit, int switch_window = -1) {
  using T = typename Cfg::Scalar;
  const TrainedModel& tm = res.model;
  const auto caps = Capacities::of<Cfg>("loo");
  CoreModel<Cfg> core(tm);
  if (switch_window >= 0) {
    RecognizerOptions ro;
    ro.track_demos = false;
    ro.switch_window = switch_window;
    if (core.rec->bind(*core.model, ro) != Status::kOk) throw ModelError("internal: recognizer does not bind");
  }
  const double dt = 1.0 / tm.rate;
  std::vector<T> alpha(static_cast<std::size_t>(Cfg::kInducing), T(0));
  Eigen::VectorXd total = Eigen::VectorXd::Zero(res.reward_solve.rows());
  int pairs = 0;
  for (std::size_t i = 0; i < res.reward_demo_sum.size(); ++i) {
    total += res.reward_demo_sum[i];
    pairs += res.reward_demo_pairs[i];
  }
  for (int i : which) {
    const auto ui = static_cast<std::size_t>(i);
    const int k = res.assignment[ui];
    int others = 0;
    for (int a : res.assignment) others += a == k;
    const GpView<T, 3> stored = core.model->cluster[k];
    std::unique_ptr<PackedGp> refit;
    if (others > 1) {
      refit = std::make_unique<PackedGp>(fit_cluster_gp(res.demos, res.assignment, k, i, caps.cluster_points(), tm.gp_lengthscale,
                                                        tm.gp_noise_var),
                                         tm.gp_lengthscale, tm.gp_signal_var);
      core.model->cluster[k] = refit->view;
    }
    const T* stored_alpha = core.model->reward_alpha;
    if (refit_reward && pairs > res.reward_demo_pairs[ui]) {
      const Eigen::VectorXd a =
          res.reward_solve * ((total - res.reward_demo_sum[ui]) / static_cast<double>(pairs - res.reward_demo_pairs[ui]));
      for (Eigen::Index u = 0; u < a.size(); ++u) alpha[static_cast<std::size_t>(u)] = static_cast<T>(a[u]);
      core.model->reward_alpha = alpha.data();
    }
    core.rec->reset();
    const PreparedDemo& d = res.demos[ui];
    const Eigen::MatrixXd rx = to_robot_frame(tm, d.rx);
    Eigen::Index pushed = 0;
    for (double r : ratios) {
      const auto upto = std::min<Eigen::Index>(d.hx.rows() - 1, static_cast<Eigen::Index>(std::floor(r * d.duration / dt + 1e-9)));
      for (; pushed <= upto; ++pushed) {
        const T x[3] = {static_cast<T>(d.hx(pushed, 0)), static_cast<T>(d.hx(pushed, 1)), static_cast<T>(d.hx(pushed, 2))};
        core.rec->push(static_cast<double>(pushed) * dt, x);
      }
      visit(core, i, static_cast<double>(upto) * dt, d.duration, rx);
    }
    core.model->cluster[k] = stored;
    core.model->reward_alpha = stored_alpha;
  }
}

// RMS between a predicted path (rows over [start, start + span]) and the truth (the robot grid
// path rx from t = 0 at dt), both at T times over [from, D].
double rms_over(const Eigen::MatrixXd& p, double start, double span, const Eigen::MatrixXd& rx, double dt, double from, double D) {
  const Eigen::Index S = p.rows();
  const double grid_span = static_cast<double>(rx.rows() - 1) * dt;
  double s = 0;
  for (Eigen::Index t = 0; t < S; ++t) {
    const double tq = from + (D - from) * static_cast<double>(t) / static_cast<double>(S - 1);
    s += (at_time(p, start, span, tq) - at_time(rx, 0.0, grid_span, tq)).squaredNorm();
  }
  return std::sqrt(s / static_cast<double>(S));
}

template <class Cfg>
std::vector<PredictionScore> loo(const TrainResult& res, const std::vector<PredictionParams>& cands) {
  constexpr int S = Cfg::kSteps;
  auto out = std::make_unique<Prediction<Cfg>>();
  std::vector<PredictionScore> scores(cands.size());
  for (std::size_t c = 0; c < cands.size(); ++c) scores[c].params = cands[c];
  const double dt = 1.0 / res.model.rate;
  int evaluated = 0;
  Eigen::MatrixXd p(S, 3);
  for_each_held_out<Cfg>(res, spread(static_cast<int>(res.demos.size()), kPredictHeldOut), kRatios, false, [&](CoreModel<Cfg>& core, int i, double now, double D, const Eigen::MatrixXd& rx) {
    for (std::size_t c = 0; c < cands.size(); ++c)
      for (int proto = 0; proto < 2; ++proto) {
        PredictRequest rq;
        rq.exclude_demo = i;
        rq.ridge = cands[c].ridge;
        rq.temp = cands[c].temp;
        rq.shape = cands[c].shape;
        rq.duration_s = proto == 0 ? D : 0.0;
        rq.span = proto == 0 ? PredictSpan::kWhole : PredictSpan::kRemaining;
        rq.has_partner_start = true;
        for (int q = 0; q < 3; ++q) rq.partner_start[q] = rx(0, q);
        if (core.pred->predict(*core.rec, rq, out.get()) != Status::kOk) throw ModelError("internal: prediction failed in training");
        for (int t = 0; t < S; ++t)
          for (int q = 0; q < 3; ++q) p(t, q) = static_cast<double>(out->path[t][q]);
        (proto == 0 ? scores[c].rms_whole : scores[c].rms_remaining) +=
            rms_over(p, out->start_s, out->span_s, rx, dt, proto == 0 ? 0.0 : now, D);
      }
    ++evaluated;
  });
  for (auto& s : scores) {
    s.rms_whole /= std::max(1, evaluated);
    s.rms_remaining /= std::max(1, evaluated);
  }
  return scores;
}

// Leave-one-out recognition: the share of held-out (demo, ratio) prefixes whose most likely
// cluster is the demo's own, with the change-of-intention rule's recent samples `recent` (0 off).
template <class Cfg>
double recognition_loo(const TrainResult& res, int recent) {
  int right = 0, total = 0;
  for_each_held_out<Cfg>(
      res, spread(static_cast<int>(res.demos.size()), kPredictHeldOut), kRatios, false,
      [&](CoreModel<Cfg>& core, int i, double, double, const Eigen::MatrixXd&) {
        right += core.rec->most_likely() == res.assignment[static_cast<std::size_t>(i)];
        ++total;
      },
      recent);
  return total ? static_cast<double>(right) / total : 0.0;
}

// Leave-one-out path RMS of the plan (both protocols, as loo()) for each reward weight.
template <class Cfg>
std::vector<double> reward_loo(const TrainResult& res, const std::vector<double>& weights) {
  using T = typename Cfg::Scalar;
  constexpr int S = Cfg::kSteps;
  auto out = std::make_unique<Prediction<Cfg>>();
  auto plan = std::make_unique<Plan<Cfg>>();
  const double dt = 1.0 / res.model.rate;
  std::vector<double> err(weights.size(), 0.0);
  Eigen::MatrixXd p(S, 3);
  std::uint64_t seed = 1;
  int evaluated = 0;
  for_each_held_out<Cfg>(res, spread(static_cast<int>(res.demos.size()), kRewardHeldOut), kRewardRatios, true, [&](CoreModel<Cfg>& core, int i, double now, double D, const Eigen::MatrixXd& rx) {
    const auto& ch = core.planner->chain();
    FramePose<T> fr[Cfg::kFrames];
    for (int proto = 0; proto < 2; ++proto) {
      PredictRequest pq;
      pq.exclude_demo = i;
      pq.duration_s = proto == 0 ? D : 0.0;
      pq.span = proto == 0 ? PredictSpan::kWhole : PredictSpan::kRemaining;
      pq.has_partner_start = true;
      for (int q = 0; q < 3; ++q) pq.partner_start[q] = rx(0, q);
      if (core.pred->predict(*core.rec, pq, out.get()) != Status::kOk) throw ModelError("internal: prediction failed in training");
      // The arm starts at the robot's start (protocol 1) or where the prediction puts it now (2).
      auto q = ch.rest_posture();
      const Eigen::Matrix<T, 3, 1> start = proto == 0 ? Eigen::Matrix<T, 3, 1>(rx.row(0).transpose().cast<T>())
                                                      : Eigen::Matrix<T, 3, 1>(out->path[0][0], out->path[0][1], out->path[0][2]);
      ch.ik(start, ch.hand_frame(), q, 4 * core.model->ik_iterations, core.model->ik_damping, T(0), fr);
      PlanRequest<Cfg> rq;
      for (int j = 0; j < Cfg::kJoints; ++j) rq.q_now[j] = q[j];
      rq.descriptor = core.rec->descriptor();
      rq.prior_path = out->path;
      rq.prior_velocity_end = out->velocity_end;
      rq.seed = ++seed;
      for (std::size_t c = 0; c < weights.size(); ++c) {
        rq.reward_weight = static_cast<T>(weights[c]);
        core.planner->plan(rq, plan.get());
        for (int t = 0; t < S; ++t)
          for (int k = 0; k < 3; ++k) p(t, k) = static_cast<double>(plan->ee[t][k]);
        err[c] += rms_over(p, out->start_s, out->span_s, rx, dt, proto == 0 ? 0.0 : now, D);
      }
    }
    ++evaluated;
  });
  for (double& e : err) e /= std::max(1, 2 * evaluated);
  return err;
}

}  // namespace

std::vector<PredictionScore> prediction_loo(const TrainResult& res, const Capacities& caps,
                                            const std::vector<PredictionParams>& candidates) {
  std::vector<PredictionScore> scores;
  if (!with_preset<double>(caps.name, [&](auto cfg) { scores = loo<decltype(cfg)>(res, candidates); }))
    throw ModelError("unknown preset '" + caps.name + "'");
  return scores;
}

void train_prediction(TrainResult& res, const TrainOptions& opt, const Capacities& caps) {
  TrainedModel& m = res.model;
  const int S = caps.steps();
  const double dt = 1.0 / m.rate;
  auto say = [&](const std::string& s) {
    if (opt.log) opt.log(s);
    res.report.notes.push_back(s);
  };
  // Onsets: the first grid sample at or above the rest speed (the recognizer's rule).
  const double onset_speed = m.rest_gate > 0 ? m.rest_gate : m.dcos_eps;
  m.demo_human_motion.clear();
  m.demo_robot_motion.clear();
  m.demo_onset.clear();
  m.demo_motion_duration.clear();
  m.demo_duration.clear();
  int longest_pause = 0;
  for (const PreparedDemo& d : res.demos) {
    const Eigen::Index n = d.hv.rows();
    Eigen::Index on = 0;
    while (on < n && d.hv.row(on).norm() < onset_speed) ++on;
    if (on >= n - 1) on = 0;  // never moves (or only at its last sample): the whole demo
    Eigen::Index last_moving = on;
    for (Eigen::Index t = on; t < n; ++t)
      if (d.hv.row(t).norm() >= onset_speed) last_moving = t;
    int run = 0;
    for (Eigen::Index t = on; t <= last_moving; ++t) {
      run = d.hv.row(t).norm() >= onset_speed ? 0 : run + 1;
      longest_pause = std::max(longest_pause, run);
    }
    // The motion ends when both the human and the partner have come to rest (plus half the
    // velocity estimator's window, its lag): a rest after it (of any length) is not part of the
    // motion, so the phases of the demos align on what they do, not on when the recording stopped.
    Eigen::Index end = last_moving;
    for (Eigen::Index t = on; t < std::min(n, d.rv.rows()); ++t)
      if (d.rv.row(t).norm() >= onset_speed) end = std::max(end, t);
    end = std::min(n - 1, end + static_cast<Eigen::Index>(m.vel_fir.rows() / 2));
    if (end <= on) end = n - 1;
    const double onset = static_cast<double>(on) * dt;
    m.demo_onset.push_back(onset);
    m.demo_motion_duration.push_back(std::max(dt, static_cast<double>(end - on) * dt));
    m.demo_duration.push_back(std::max(d.duration, onset));
    m.demo_human_motion.push_back(normalised_path(d.hx.middleRows(on, end - on + 1), S));
    m.demo_robot_motion.push_back(normalised_path(to_robot_frame(m, d.rx).middleRows(on, end - on + 1), S));
  }
  // A pause longer than any inside a training motion (plus the velocity estimator's memory)
  // starts a new motion.
  m.motion_pause = longest_pause + static_cast<int>(m.vel_fir.rows());
  double onset_mean = 0;
  for (double o : m.demo_onset) onset_mean += o;
  onset_mean /= static_cast<double>(m.demo_onset.size());
  say("partner prediction: onsets " + fmt("%.2f", onset_mean) + " s after the first sample on average; a pause of more than " +
      std::to_string(m.motion_pause) + " grid samples starts a new motion");

  if (res.demos.size() < 2) return;  // nothing to leave out: keep the defaults
  // Change of intention (recognizer.hpp): the newest quarter of the window may displace the
  // rest, unless that costs recognition of single motions (leave-one-out, more than 1 %); then
  // half the window, else off. A change is then followed within about 1.5 x recent samples of
  // the new motion becoming recognisable.
  {
    const int W = static_cast<int>(m.vel_fir.rows());
    auto acc = [&](int recent) {
      double a = 0;
      if (!with_preset<double>(caps.name, [&](auto cfg) { a = recognition_loo<decltype(cfg)>(res, recent); }))
        throw ModelError("unknown preset '" + caps.name + "'");
      return a;
    };
    const double off = acc(0);
    m.switch_window = 0;
    double with = off;
    for (int frac : {4, 2}) {
      const int recent = std::max(W, static_cast<int>(std::lround(static_cast<double>(m.window) / frac)));
      if (recent >= m.window) continue;
      with = acc(recent);
      if (with >= off - 0.01) {
        m.switch_window = recent;
        break;
      }
    }
    say("change of intention: the newest " + std::to_string(m.switch_window) + " windowed samples (" +
        fmt("%.3g", m.switch_window / m.rate) + " s) may displace the rest" +
        (m.switch_window > 0 ? "" : " (off)") + "; leave-one-out recognition " + fmt("%.3f", off) + " without, " +
        fmt("%.3f", with) + " with");
  }
  // Coordinate descent (two passes) over the responsibility temperature, the shape weight and the
  // ridge, by leave-one-out path RMS in both protocols; every candidate is scored once.
  const std::vector<double> temps = {0.001, 0.01, 0.1, 1.0};
  const std::vector<double> shapes = {0.0, 0.01, 0.1, 1.0};
  const std::vector<double> ridges = {0.1, 0.3, 1.0, 3.0, 10.0, 100.0};
  PredictionScore best;
  best.params = PredictionParams{10.0, 0.01, 0.0};
  best.rms_whole = best.rms_remaining = std::numeric_limits<double>::infinity();
  std::vector<PredictionScore> seen;
  auto sweep = [&](int which, const std::vector<double>& values) {
    std::vector<PredictionParams> c;
    for (double v : values) {
      PredictionParams p = best.params;
      (which == 0 ? p.temp : which == 1 ? p.shape : p.ridge) = v;
      bool known = false;
      for (const auto& s : seen) known = known || (s.params.ridge == p.ridge && s.params.temp == p.temp && s.params.shape == p.shape);
      if (!known) c.push_back(p);
    }
    for (const auto& s : prediction_loo(res, caps, c)) {
      seen.push_back(s);
      if (s.objective() < best.objective() * (1 - 1e-3)) best = s;  // a change must gain 0.1 %
    }
  };
  for (int pass = 0; pass < 2; ++pass) {
    const PredictionParams before = best.params;
    sweep(0, temps);
    sweep(1, shapes);
    sweep(2, ridges);
    if (pass > 0 && before.ridge == best.params.ridge && before.temp == best.params.temp && before.shape == best.params.shape) break;
  }
  m.predict_temp = best.params.temp;
  m.predict_shape = best.params.shape;
  m.predict_ridge = best.params.ridge;
  say("partner prediction: ridge " + fmt("%.3g", m.predict_ridge) + ", responsibility temperature " + fmt("%.3g", m.predict_temp) +
      ", shape weight " + fmt("%.3g", m.predict_shape) + " by leave-one-out over " + std::to_string(seen.size()) +
      " candidates (path RMS " + fmt("%.4f", best.rms_whole) + " whole motion, " + fmt("%.4f", best.rms_remaining) +
      " remaining motion, robot frame)");
  // The reward's weight in the plan's scores, by the plan's own leave-one-out path RMS.
  if (!res.reward_demo_sum.empty()) {
    // With the ESS temperature a scaled reward gives the same weights: 0 (the prior mean) or 1.
    const std::vector<double> weights = {0.0, 1.0};
    std::vector<double> err;
    if (!with_preset<double>(caps.name, [&](auto cfg) { err = reward_loo<decltype(cfg)>(res, weights); }))
      throw ModelError("unknown preset '" + caps.name + "'");
    // The reward is used only if it improves the plan by more than 1 % (else the prior mean: the
    // simpler plan, and no sampling without obstacles).
    m.reward_weight = err[1] < 0.99 * err[0] ? weights[1] : weights[0];
    std::string line = "plan: reward weight " + fmt("%.3g", m.reward_weight) + " by leave-one-out plans (mean path RMS";
    for (std::size_t c = 0; c < err.size(); ++c) line += (c ? ", " : " ") + fmt("%.3g", weights[c]) + ": " + fmt("%.4f", err[c]);
    say(line + ", robot frame)");
  }
}

}  // namespace mf::apps
