// The controller node's state machine (node.hpp, docs/node.md): samples, motions, plans.
#include "motionflow/controller/node.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "motionflow/controller/plan_following.hpp"
#include "motionflow/model_format.hpp"

namespace mf::controller {

namespace {
using port::kNsPerS;
using port::ns_from_s;
double us_between(std::int64_t a, std::int64_t b) noexcept { return static_cast<double>(b - a) * 1e-3; }
}  // namespace

template <class Cfg>
Node<Cfg>::Node(const Options& opt, Transport& transport, port::Clock& clock)
    : opt_(opt), tr_(transport), clock_(clock), queue_(opt.queue_capacity), source_timeout_ns_(ns_from_s(opt.source_timeout_s)) {
  opt_.queue_capacity = queue_.capacity();
}

template <class Cfg>
Status Node<Cfg>::bind(const Model<Cfg>& model) noexcept {
  Status s = rec_.bind(model);
  if (s != Status::kOk) return s;
  planning_ = false;
  if (opt_.plan) {
    s = planner_.bind(model);
    if (s != Status::kOk) return s;
    s = predictor_.bind(model);
    if (s != Status::kOk) return s;
    planning_ = true;
  }
  model_ = &model;
  std::snprintf(model_id_, sizeof model_id_, "%016llx", static_cast<unsigned long long>(model.id));
  joints_ = planning_ ? planner_.chain().joints() : 0;
  for (int j = 0; j < J; ++j) joint_names_[j] = model.joint_name(j);
  hyst_.configure(opt_.hysteresis_samples, opt_.hysteresis_margin, model.num_clusters);

  // Goal: the planner's final-pose estimate (robot frame) back in the hand samples' frame:
  // p_robot = s R p_data + t  =>  p_data = R^T (p_robot - t) / s.
  const double scale = model.param(format::kDataToRobotScale);
  inv_scale_ = (scale != 0 && std::isfinite(scale)) ? 1.0 / scale : 0.0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) to_data_[3 * r + k] = model.param(format::kDataToRobotR + 3 * k + r);  // transpose
  for (int c = 0; c < 3; ++c) to_data_[9 + c] = model.param(format::kDataToRobotT + c);
  set_workspace(model);

  const std::int64_t now = clock_.mono_ns();
  next_status_ns_ = now;
  have_last_ = false;
  have_plan_ = false;
  if (planning_) {
    const auto run = [](void* n) { static_cast<Node*>(n)->run_job(); };
    const auto finished = [](void* n) { static_cast<Node*>(n)->tr_.wake(); };
    if (!worker_.start(run, finished, this, opt_.plan_async)) opt_.plan_async = false;  // no thread: plan inline
  }
  set_state(NodeState::kWaiting);
  publish_status();
  return Status::kOk;
}

template <class Cfg>
void Node<Cfg>::set_workspace(const Model<Cfg>& model) noexcept {
  // The box of every training position (the demos' GP inputs, data frame), grown on each side by
  // workspace_margin x its diagonal. No demo points or a negative margin: no check.
  workspace_on_ = false;
  if (!(opt_.workspace_margin >= 0)) return;
  double lo[3] = {}, hi[3] = {};
  bool any = false;
  for (int i = 0; i < model.num_demos; ++i) {
    const auto& g = model.demo[i];
    for (int n = 0; n < g.n; ++n)
      for (int c = 0; c < 3; ++c) {
        const double v = static_cast<double>(gp_point(g, n, c));
        lo[c] = any ? std::fmin(lo[c], v) : v;
        hi[c] = any ? std::fmax(hi[c], v) : v;
      }
    any = any || g.n > 0;
  }
  if (!any) return;
  const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  const double grow = opt_.workspace_margin * diag;
  for (int c = 0; c < 3; ++c) {
    workspace_lo_[c] = lo[c] - grow;
    workspace_hi_[c] = hi[c] + grow;
  }
  workspace_on_ = std::isfinite(grow);
}

template <class Cfg>
void Node<Cfg>::step() noexcept {
  step_with(opt_.wait_timeout_ns);
}

template <class Cfg>
void Node<Cfg>::drain() noexcept {
  step_with(0);
}

template <class Cfg>
void Node<Cfg>::step_with(std::int64_t timeout_ns) noexcept {
  const PollResult r = tr_.poll(timeout_ns, queue_);
  const double recv_wall = clock_.wall_s();
  c_.received += r.taken;
  c_.lost_transport += r.lost;
  c_.refused_reader += r.refused;
  c_.dropped_kernel += r.kernel_drops;
  if (r.error) ++c_.transport_errors;
  c_.dropped_queue = queue_.dropped();
  while (!queue_.empty()) {
    handle(queue_.front(), recv_wall);
    queue_.pop();
  }
  tick();
}

template <class Cfg>
bool Node<Cfg>::classify(const HandSample& s, double recv_wall, std::int64_t now, Reject* why, bool* restart,
                         bool* new_source) noexcept {
  *restart = false;
  // One writer at a time. The locked writer keeps the lock with any sample (accepted or not);
  // another is refused while the locked one is not silent, and takes the lock only with a
  // sample that passes every check below (handle(), after the push): a writer whose samples
  // are all rejected never locks the real tracker out.
  *new_source = !have_source_ || s.source != source_;
  if (!*new_source) {
    source_last_ns_ = now;
  } else if (have_source_ && now - source_last_ns_ <= source_timeout_ns_) {
    *why = Reject::kOtherSource;
    return false;
  }
  if (!std::isfinite(s.t) || !std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.z)) {
    *why = Reject::kNonFinite;
    return false;
  }
  if (!s.wire_ok) {
    *why = Reject::kMalformed;
    return false;
  }
  if (s.t < recv_wall - opt_.stale_s) {
    *why = Reject::kStale;
    return false;
  }
  if (s.t > recv_wall + opt_.future_s) {
    *why = Reject::kFuture;
    return false;
  }
  if (workspace_on_ && (s.x < workspace_lo_[0] || s.x > workspace_hi_[0] || s.y < workspace_lo_[1] ||
                        s.y > workspace_hi_[1] || s.z < workspace_lo_[2] || s.z > workspace_hi_[2])) {
    *why = Reject::kOutsideWorkspace;
    return false;
  }
  // Another writer's stamps owe nothing to the last one's: no backwards check across a switch.
  if (!*new_source && have_last_ && state_ == NodeState::kRunning && !(s.t > last_t_)) {
    if (++backwards_run_ >= opt_.restart_after_backwards) {
      *restart = true;  // the publisher restarted with an earlier clock: accept, new motion
      return true;
    }
    *why = Reject::kBackwards;
    return false;
  }
  return true;
}

template <class Cfg>
void Node<Cfg>::start_motion(std::int64_t now) noexcept {
  rec_.reset();
  // The partner's start for the prediction: where the arm's hand is as the motion starts.
  if (planning_) {
    double q[J];
    configuration_at(now, q);
    typename Planner<Cfg>::JointVec qv = planner_.chain().rest_posture();
    for (int j = 0; j < joints_; ++j) qv[j] = static_cast<Scalar>(q[j]);
    planner_.chain().forward(qv, frames_);
    for (int c = 0; c < 3; ++c) partner_start_[c] = static_cast<double>(frames_[planner_.chain().hand_frame()].p[c]);
  }
  hyst_.reset();
  motion_samples_ = 0;
  have_last_ = false;
  replan_pending_ = false;
  next_plan_ns_ = now + ns_from_s(opt_.replan_period_s);
  ++c_.motions;
}

template <class Cfg>
void Node<Cfg>::handle(const HandSample& s, double recv_wall) noexcept {
  const std::int64_t t0 = clock_.mono_ns();
  Reject why = Reject::kCount;
  bool restart = false, new_source = false;
  if (!classify(s, recv_wall, t0, &why, &restart, &new_source)) {
    ++c_.rejected[static_cast<int>(why)];
    return;
  }
  if (restart) ++c_.restarts;
  const bool switched = new_source && have_source_;  // another writer's motion
  if (state_ != NodeState::kRunning || restart || switched) start_motion(t0);
  Scalar x[3] = {static_cast<Scalar>(s.x), static_cast<Scalar>(s.y), static_cast<Scalar>(s.z)};
  const Status st = rec_.push(s.t, x);
  if (st != Status::kOk) {  // the core's own checks (state untouched); should not happen after classify
    const Reject r = (st == Status::kNonFiniteTime || st == Status::kNonFinitePosition) ? Reject::kNonFinite
                                                                                      : Reject::kBackwards;
    ++c_.rejected[static_cast<int>(r)];
    return;
  }
  if (new_source) {  // the lock, on this writer's first accepted sample
    if (switched) ++c_.source_switches;
    have_source_ = true;
    source_ = s.source;
    source_last_ns_ = t0;
  }
  have_last_ = true;
  last_t_ = s.t;
  backwards_run_ = 0;
  last_accept_ns_ = t0;
  ++motion_samples_;
  ++c_.accepted;
  if (state_ != NodeState::kRunning) set_state(NodeState::kRunning);

  const int nk = rec_.clusters();
  const Scalar* p = rec_.descriptor();
  for (int k = 0; k < nk; ++k) probs_[k] = static_cast<double>(p[k]);
  if (hyst_.update(rec_.most_likely(), probs_)) replan_pending_ = true;

  mf::dds::IntentionView out;
  out.stamp_s = s.t;
  out.frame_id = s.frame_id;
  out.model_id = model_id_;
  out.sequence_number = ++sequence_;
  out.sample_count = motion_samples_;
  out.probabilities = probs_;
  out.clusters = nk;
  out.most_likely = rec_.most_likely();
  out.confidence = static_cast<double>(rec_.confidence());
  compute_goal(&out);
  count_publication(tr_.publish_intention(out), &c_.intentions);

  const double us = us_between(t0, clock_.mono_ns());
  rec_stats_.add(us);
  if (us > opt_.deadline_sample_ms * 1e3) ++c_.deadline_sample;
}

template <class Cfg>
void Node<Cfg>::compute_goal(mf::dds::IntentionView* out) noexcept {
  out->goal_valid = false;
  if (model_ == nullptr || inv_scale_ == 0 || rec_.demo_weights(weights_) != Status::kOk) return;
  Scalar x[3], xdot[3];
  if (final_pose(*model_, weights_, x, xdot) != Status::kOk) return;
  double v[3];
  for (int c = 0; c < 3; ++c) v[c] = static_cast<double>(x[c]) - to_data_[9 + c];
  for (int r = 0; r < 3; ++r) {
    out->goal[r] = inv_scale_ * (to_data_[3 * r] * v[0] + to_data_[3 * r + 1] * v[1] + to_data_[3 * r + 2] * v[2]);
    if (!std::isfinite(out->goal[r])) return;
  }
  out->goal_valid = true;
}

template <class Cfg>
void Node<Cfg>::tick() noexcept {
  collect_plan();
  const std::int64_t now = clock_.mono_ns();
  if (state_ == NodeState::kRunning && now - last_accept_ns_ > ns_from_s(opt_.hold_after_s)) {
    ++c_.holds;
    replan_pending_ = false;
    set_state(NodeState::kHolding);
  }
  if (planning_ && state_ == NodeState::kRunning && rec_.window_count() > 0 &&
      (replan_pending_ || now >= next_plan_ns_) && !planning_busy())
    request_plan(now);
  if (clock_.mono_ns() >= next_status_ns_) publish_status();
}

template <class Cfg>
void Node<Cfg>::configuration_at(std::int64_t now, double* q) noexcept {
  if (!have_plan_) {
    const auto rest = planner_.chain().rest_posture();
    for (int j = 0; j < J; ++j) q[j] = static_cast<double>(rest[j]);
    return;
  }
  const double s = static_cast<double>(now - plan_start_ns_) / kNsPerS / published_.span_s;
  for (int j = 0; j < J; ++j) q[j] = 0;
  interpolate_path(&cur_q_[0][0], NT, J, joints_, s, q);
}

template <class Cfg>
void Node<Cfg>::current_configuration(double* q) noexcept {
  configuration_at(clock_.mono_ns(), q);
}

template <class Cfg>
void Node<Cfg>::request_plan(std::int64_t now) noexcept {
  if (replan_pending_) ++c_.replans_on_change;
  replan_pending_ = false;
  next_plan_ns_ = now + ns_from_s(opt_.replan_period_s);
  const Status ws = rec_.demo_weights(job_.weights);
  if (ws != Status::kOk) {  // no observation yet (cannot happen with window_count() > 0)
    last_plan_status_ = ws;
    ++c_.plan_failures;
    return;
  }
  // The rest of the partner's motion, predicted from the motion observed so far: the plan
  // spans it (docs/node.md, "Plans").
  PredictRequest pq;
  pq.has_partner_start = true;
  for (int c = 0; c < 3; ++c) pq.partner_start[c] = partner_start_[c];
  const Status ps = predictor_.predict(rec_, pq, &prediction_);
  if (ps != Status::kOk) {
    last_plan_status_ = ps;
    ++c_.plan_failures;
    return;
  }
  for (int t = 0; t < NT; ++t)
    for (int c = 0; c < 3; ++c) job_.path[t][c] = prediction_.path[t][c];
  for (int c = 0; c < 3; ++c) job_.velocity_end[c] = prediction_.velocity_end[c];
  job_.span_s = prediction_.span_s;
  double q_now[J];
  configuration_at(now, q_now);
  for (int j = 0; j < J; ++j) job_.q_now[j] = static_cast<Scalar>(q_now[j]);
  const Scalar* p = rec_.descriptor();
  for (int k = 0; k < K; ++k) job_.descriptor[k] = p[k];
  job_.seed = ++seed_;
  job_.motion = c_.motions;
  job_.cluster = rec_.most_likely();
  worker_.submit();
  if (!worker_.threaded()) collect_plan();  // inline: the result is there
}

template <class Cfg>
void Node<Cfg>::run_job() noexcept {
  const std::int64_t t0 = clock_.mono_ns();
  PlanRequest<Cfg> rq;
  for (int j = 0; j < J; ++j) rq.q_now[j] = job_.q_now[j];
  rq.descriptor = job_.descriptor;
  rq.demo_weights = job_.weights;
  rq.prior = PriorMean::kPredicted;
  rq.prior_path = job_.path;
  rq.prior_velocity_end = job_.velocity_end;
  rq.seed = job_.seed;
  job_status_ = planner_.plan(rq, &plan_);
  job_us_ = us_between(t0, clock_.mono_ns());
}

template <class Cfg>
void Node<Cfg>::collect_plan() noexcept {
  if (!worker_.take_result()) return;
  plan_stats_.add(job_us_);
  if (job_us_ > opt_.deadline_plan_ms * 1e3) ++c_.deadline_plan;
  last_plan_status_ = job_status_;
  if (job_.motion != c_.motions) {  // planned for a motion that has ended since
    ++c_.plans_superseded;
    return;
  }
  if (job_status_ != Status::kOk) {
    ++c_.plan_failures;  // not published: the arm goes on with the previous plan
    return;
  }
  for (int t = 0; t < NT; ++t)
    for (int j = 0; j < J; ++j) cur_q_[t][j] = static_cast<double>(plan_.q[t][j]);
  have_plan_ = true;
  plan_start_ns_ = clock_.mono_ns();
  published_.seed = job_.seed;
  published_.cluster = job_.cluster;
  published_.span_s = job_.span_s;
  mf::dds::PlanView out;
  out.joints = joints_;
  out.points = NT;
  out.joint_names = joint_names_;
  out.positions = &cur_q_[0][0];
  out.point_stride = J;
  out.joint_stride = 1;
  out.t0_s = 0;
  out.dt_s = published_.span_s / static_cast<double>(NT - 1);
  count_publication(tr_.publish_plan(clock_.wall_s(), opt_.plan_frame_id, out), &c_.plans);
}

template <class Cfg>
void Node<Cfg>::stop() noexcept {
  worker_.stop();
  collect_plan();
}

template <class Cfg>
Node<Cfg>::~Node() {
  stop();
}

template <class Cfg>
void Node<Cfg>::count_publication(const mf::dds::Result& r, std::uint64_t* published) noexcept {
  if (r.ok()) {
    if (published) ++*published;
    return;
  }
  ++c_.publish_errors;
  last_publish_error_ = r.code();
}

template <class Cfg>
void Node<Cfg>::set_state(NodeState s) noexcept {
  if (s == state_) return;
  state_ = s;
  // Due at once, published by tick(): not inside a sample's cycle (its timing and deadline).
  next_status_ns_ = std::numeric_limits<std::int64_t>::min();
}

template class Node<SbcDouble>;
template class Node<SbcFloat>;

}  // namespace mf::controller
