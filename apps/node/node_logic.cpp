// The controller node's logic (node_logic.hpp, docs/node.md).
#include "node/node_logic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>

#include "motionflow/model_format.hpp"
#include "motionflow/port/model_file.hpp"

namespace mf::node {

const char* state_name(State s) noexcept {
  switch (s) {
    case State::kBooting: return "BOOTING";
    case State::kWaiting: return "WAITING";
    case State::kRunning: return "RUNNING";
    case State::kHolding: return "HOLDING";
    case State::kFault: return "FAULT";
  }
  return "?";
}

const char* reject_name(Reject r) noexcept {
  switch (r) {
    case Reject::kMalformed: return "malformed";
    case Reject::kNonFinite: return "non_finite";
    case Reject::kStale: return "stale";
    case Reject::kFuture: return "future";
    case Reject::kBackwards: return "backwards";
    case Reject::kCount: break;
  }
  return "?";
}

// ---- SampleQueue ----------------------------------------------------------------------------------
SampleQueue::SampleQueue(std::size_t capacity)
    : buf_(new HandSample[capacity > 0 ? capacity : 1]), cap_(capacity > 0 ? capacity : 1) {}

HandSample& SampleQueue::push_slot() noexcept {
  std::size_t slot;
  if (size_ == cap_) {  // full: the oldest goes
    slot = head_;
    head_ = (head_ + 1) % cap_;
    ++dropped_;
  } else {
    slot = (head_ + size_) % cap_;
    ++size_;
  }
  HandSample& s = buf_[slot];
  s.t = 0;
  s.p[0] = s.p[1] = s.p[2] = 0;
  s.wire_ok = true;
  s.frame_id[0] = '\0';
  return s;
}

void SampleQueue::pop() noexcept {
  if (size_ == 0) return;
  head_ = (head_ + 1) % cap_;
  --size_;
}

// ---- TimingStats ----------------------------------------------------------------------------------
namespace {
constexpr double kHistMinUs = 0.1;

int bin_of(double us) noexcept {
  if (!(us >= kHistMinUs)) return 0;  // underflow (and NaN)
  const double b = std::floor(std::log10(us / kHistMinUs) * TimingStats::kBinsPerDecade);
  if (b >= TimingStats::kBinsPerDecade * TimingStats::kDecades) return TimingStats::kBins - 1;
  return 1 + static_cast<int>(b);
}

// Geometric centre of bin i (1..kBins-2).
double bin_centre(int i) noexcept {
  return kHistMinUs * std::pow(10.0, (static_cast<double>(i - 1) + 0.5) / TimingStats::kBinsPerDecade);
}

std::size_t nearest_rank(double q, std::size_t n) noexcept {
  if (n == 0) return 0;
  double r = std::ceil(q * static_cast<double>(n));
  if (r < 1) r = 1;
  if (r > static_cast<double>(n)) r = static_cast<double>(n);
  return static_cast<std::size_t>(r) - 1;  // 0-based
}
}  // namespace

void TimingStats::add(double us) noexcept {
  if (!std::isfinite(us) || us < 0) us = 0;
  ring_[head_] = us;
  head_ = (head_ + 1) % kRing;
  ++count_;
  ++hist_[bin_of(us)];
  last_ = us;
  sum_ += us;
  if (us > max_) max_ = us;
}

void TimingStats::clear() noexcept {
  head_ = 0;
  count_ = 0;
  last_ = max_ = sum_ = 0;
  for (std::uint64_t& h : hist_) h = 0;
}

double TimingStats::window_quantile(double q) noexcept {
  const std::size_t n = window();
  if (n == 0) return 0;
  // The window is ring_[0..n) when the ring has not wrapped, else the whole ring.
  std::copy(ring_, ring_ + n, scratch_);
  const std::size_t k = nearest_rank(q, n);
  std::nth_element(scratch_, scratch_ + k, scratch_ + n);
  return scratch_[k];
}

double TimingStats::run_quantile(double q) noexcept {
  if (count_ <= kRing) return window_quantile(q);
  const std::uint64_t rank = static_cast<std::uint64_t>(nearest_rank(q, static_cast<std::size_t>(count_))) + 1;
  std::uint64_t cum = 0;
  for (int i = 0; i < kBins; ++i) {
    cum += hist_[i];
    if (cum >= rank) {
      if (i == 0) return kHistMinUs;
      if (i == kBins - 1) return max_;
      return std::min(bin_centre(i), max_);
    }
  }
  return max_;
}

// ---- Hysteresis -----------------------------------------------------------------------------------
void Hysteresis::configure(int samples, double margin, int clusters) noexcept {
  samples_ = samples < 1 ? 1 : samples;
  margin_ = margin;
  clusters_ = clusters < 1 ? 1 : clusters;
  reset();
}

void Hysteresis::reset() noexcept {
  committed_ = -1;
  candidate_ = -1;
  run_ = 0;
}

bool Hysteresis::update(int b, const double* p) noexcept {
  if (b < 0 || b >= clusters_ || b == committed_) {
    candidate_ = -1;
    run_ = 0;
    return false;
  }
  if (b == candidate_) {
    ++run_;
  } else {
    candidate_ = b;
    run_ = 1;
  }
  const double old_p = committed_ >= 0 ? p[committed_] : 1.0 / clusters_;
  if (run_ >= samples_ && p[b] - old_p > margin_) {
    committed_ = b;
    candidate_ = -1;
    run_ = 0;
    return true;
  }
  return false;
}

void interpolate_path(const double* q, int points, std::ptrdiff_t stride, int joints, double s, double* out) noexcept {
  if (points <= 0) return;
  if (!(s > 0)) s = 0;  // also NaN
  if (s > 1) s = 1;
  const double pos = s * static_cast<double>(points - 1);
  int lo = static_cast<int>(pos);
  if (lo > points - 2) lo = points > 1 ? points - 2 : 0;
  const double f = points > 1 ? pos - static_cast<double>(lo) : 0.0;
  const double* a = q + lo * stride;
  const double* b = points > 1 ? a + stride : a;
  for (int j = 0; j < joints; ++j) out[j] = (1.0 - f) * a[j] + f * b[j];
}

std::int64_t SystemClock::mono_ns() noexcept { return mf::port::monotonic_ns(); }
double SystemClock::wall_s() noexcept { return mf::port::realtime_s(); }

// ---- Node -----------------------------------------------------------------------------------------
namespace {
constexpr double kNsPerS = 1e9;
std::int64_t to_ns(double s) noexcept { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }
double us_between(std::int64_t a, std::int64_t b) noexcept { return static_cast<double>(b - a) * 1e-3; }
}  // namespace

template <class Cfg>
Node<Cfg>::Node(const Options& opt, Transport& transport, Clock& clock)
    : opt_(opt), tr_(transport), clock_(clock), queue_(opt.queue_capacity) {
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

  const std::int64_t now = clock_.mono_ns();
  next_status_ns_ = now;
  have_last_ = false;
  have_plan_ = false;
  if (planning_ && opt_.plan_async && !worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lk(mu_);
      quit_ = false;  // a rebind after stop() starts a fresh worker
    }
    try {
      worker_ = std::thread([this] { worker_main(); });
    } catch (...) {
      opt_.plan_async = false;  // no thread: plan inline
    }
  }
  set_state(State::kWaiting);
  publish_status();
  return Status::kOk;
}

template <class Cfg>
void Node<Cfg>::step() noexcept {
  const PollResult r = tr_.poll(opt_.wait_timeout_ns, queue_);
  const double recv_wall = clock_.wall_s();
  c_.received += r.taken;
  c_.lost_transport += r.lost;
  if (r.error) ++c_.transport_errors;
  c_.dropped_queue = queue_.dropped();
  while (!queue_.empty()) {
    handle(queue_.front(), recv_wall);
    queue_.pop();
  }
  tick();
}

template <class Cfg>
bool Node<Cfg>::classify(const HandSample& s, double recv_wall, Reject* why, bool* restart) noexcept {
  *restart = false;
  if (!std::isfinite(s.t) || !std::isfinite(s.p[0]) || !std::isfinite(s.p[1]) || !std::isfinite(s.p[2])) {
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
  if (have_last_ && state_ == State::kRunning && !(s.t > last_t_)) {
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
    for (int j = 0; j < joints_; ++j) qv[j] = static_cast<T>(q[j]);
    planner_.chain().forward(qv, frames_);
    for (int c = 0; c < 3; ++c) partner_start_[c] = static_cast<double>(frames_[planner_.chain().hand_frame()].p[c]);
  }
  hyst_.reset();
  motion_samples_ = 0;
  have_last_ = false;
  replan_pending_ = false;
  next_plan_ns_ = now + to_ns(opt_.replan_period_s);
  ++c_.motions;
}

template <class Cfg>
void Node<Cfg>::handle(const HandSample& s, double recv_wall) noexcept {
  const std::int64_t t0 = clock_.mono_ns();
  Reject why = Reject::kCount;
  bool restart = false;
  if (!classify(s, recv_wall, &why, &restart)) {
    ++c_.rejected[static_cast<int>(why)];
    return;
  }
  if (restart) ++c_.restarts;
  if (state_ != State::kRunning || restart) start_motion(t0);
  T x[3] = {static_cast<T>(s.p[0]), static_cast<T>(s.p[1]), static_cast<T>(s.p[2])};
  const Status st = rec_.push(s.t, x);
  if (st != Status::kOk) {  // the core's own checks (state untouched); should not happen after classify
    const Reject r = (st == Status::kNonFiniteTime || st == Status::kNonFinitePosition) ? Reject::kNonFinite
                                                                                      : Reject::kBackwards;
    ++c_.rejected[static_cast<int>(r)];
    return;
  }
  have_last_ = true;
  last_t_ = s.t;
  backwards_run_ = 0;
  last_accept_ns_ = t0;
  ++motion_samples_;
  ++c_.accepted;
  if (state_ != State::kRunning) set_state(State::kRunning);

  const int nk = rec_.clusters();
  const T* p = rec_.descriptor();
  for (int k = 0; k < nk; ++k) probs_[k] = static_cast<double>(p[k]);
  if (hyst_.update(rec_.most_likely(), probs_)) replan_pending_ = true;

  IntentionOut out;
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
  if (tr_.publish_intention(out))
    ++c_.intentions;
  else
    ++c_.publish_errors;

  const double us = us_between(t0, clock_.mono_ns());
  rec_stats_.add(us);
  if (us > opt_.deadline_sample_ms * 1e3) ++c_.deadline_sample;
}

template <class Cfg>
void Node<Cfg>::compute_goal(IntentionOut* out) noexcept {
  out->goal_valid = false;
  if (model_ == nullptr || inv_scale_ == 0 || rec_.demo_weights(weights_) != Status::kOk) return;
  T x[3], xdot[3];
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
  if (state_ == State::kRunning && now - last_accept_ns_ > to_ns(opt_.hold_after_s)) {
    ++c_.holds;
    replan_pending_ = false;
    set_state(State::kHolding);
  }
  if (planning_ && state_ == State::kRunning && rec_.window_count() > 0 &&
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
  const double s = static_cast<double>(now - plan_start_ns_) / kNsPerS / cur_span_s_;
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
  next_plan_ns_ = now + to_ns(opt_.replan_period_s);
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
  for (int j = 0; j < J; ++j) job_.q_now[j] = static_cast<T>(q_now[j]);
  const T* p = rec_.descriptor();
  for (int k = 0; k < K; ++k) job_.descriptor[k] = p[k];
  job_.seed = ++seed_;
  job_.motion = c_.motions;
  job_.cluster = rec_.most_likely();
  if (opt_.plan_async && worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lk(mu_);
      busy_ = true;
      job_ready_ = true;
    }
    cv_.notify_one();
    return;
  }
  {
    std::lock_guard<std::mutex> lk(mu_);
    busy_ = true;
  }
  run_job();
  {
    std::lock_guard<std::mutex> lk(mu_);
    result_ready_ = true;
  }
  collect_plan();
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
void Node<Cfg>::worker_main() noexcept {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    cv_.wait(lk, [this] { return job_ready_ || quit_; });
    if (job_ready_) {
      job_ready_ = false;
      lk.unlock();
      run_job();
      lk.lock();
      result_ready_ = true;
      lk.unlock();
      tr_.wake();
      lk.lock();
      continue;
    }
    if (quit_) break;
  }
}

template <class Cfg>
void Node<Cfg>::collect_plan() noexcept {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (!result_ready_) return;
    result_ready_ = false;
    busy_ = false;
  }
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
  cur_span_s_ = job_.span_s;
  PlanOut out;
  out.stamp_s = clock_.wall_s();
  out.frame_id = opt_.plan_frame_id;
  out.model_id = model_id_;
  out.joints = joints_;
  out.points = NT;
  out.joint_names = joint_names_;
  out.positions = &cur_q_[0][0];
  out.point_stride = J;
  out.dt_s = cur_span_s_ / static_cast<double>(NT - 1);
  out.seed = job_.seed;
  out.cluster = job_.cluster;
  if (tr_.publish_plan(out))
    ++c_.plans;
  else
    ++c_.publish_errors;
}

template <class Cfg>
bool Node<Cfg>::planning_busy() noexcept {
  std::lock_guard<std::mutex> lk(mu_);
  return busy_;
}

template <class Cfg>
bool Node<Cfg>::plan_computing() noexcept {
  std::lock_guard<std::mutex> lk(mu_);
  return busy_ && !result_ready_;
}

template <class Cfg>
void Node<Cfg>::stop() noexcept {
  {
    std::lock_guard<std::mutex> lk(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  collect_plan();
}

template <class Cfg>
Node<Cfg>::~Node() {
  stop();
}

template <class Cfg>
void Node<Cfg>::set_state(State s) noexcept {
  if (s == state_) return;
  state_ = s;
  // Due at once, published by tick(): not inside a sample's cycle (its timing and deadline).
  next_status_ns_ = std::numeric_limits<std::int64_t>::min();
}

template <class Cfg>
const char* Node<Cfg>::status_message(const char* note) noexcept {
  char* m = message_;
  std::size_t left = sizeof message_;
  auto put = [&](int n) {
    if (n < 0) return;
    const std::size_t u = static_cast<std::size_t>(n);
    const std::size_t adv = u < left ? u : (left > 0 ? left - 1 : 0);
    m += adv;
    left -= adv;
  };
  *m = '\0';
  if (state_ == State::kHolding) {
    const double idle = static_cast<double>(clock_.mono_ns() - last_accept_ns_) / kNsPerS;
    put(std::snprintf(m, left, "no hand sample for %.1f s; ", idle));
  } else if (state_ == State::kWaiting) {
    put(std::snprintf(m, left, "waiting for hand samples; "));
  }
  const std::uint64_t* r = c_.rejected;
  put(std::snprintf(m, left, "rejected malformed=%llu non_finite=%llu stale=%llu future=%llu backwards=%llu; ",
                    static_cast<unsigned long long>(r[0]), static_cast<unsigned long long>(r[1]),
                    static_cast<unsigned long long>(r[2]), static_cast<unsigned long long>(r[3]),
                    static_cast<unsigned long long>(r[4])));
  put(std::snprintf(m, left, "dropped queue=%llu transport=%llu; motions=%llu restarts=%llu",
                    static_cast<unsigned long long>(c_.dropped_queue),
                    static_cast<unsigned long long>(c_.lost_transport), static_cast<unsigned long long>(c_.motions),
                    static_cast<unsigned long long>(c_.restarts)));
  if (c_.plan_failures)
    put(std::snprintf(m, left, "; plan_failures=%llu (last %s)", static_cast<unsigned long long>(c_.plan_failures),
                      mf::status_name(last_plan_status_)));
  if (c_.plans_superseded)
    put(std::snprintf(m, left, "; plans_superseded=%llu", static_cast<unsigned long long>(c_.plans_superseded)));
  if (c_.publish_errors || c_.transport_errors)
    put(std::snprintf(m, left, "; errors publish=%llu transport=%llu",
                      static_cast<unsigned long long>(c_.publish_errors),
                      static_cast<unsigned long long>(c_.transport_errors)));
  const int pubs = tr_.publishers();
  if (pubs >= 0) put(std::snprintf(m, left, "; publishers=%d", pubs));
  if (note && *note) put(std::snprintf(m, left, "; %s", note));
  return message_;
}

template <class Cfg>
void Node<Cfg>::publish_status(const char* note) noexcept {
  StatusOut s;
  s.stamp_s = clock_.wall_s();
  s.state = state_;
  s.model_id = model_id_;
  s.samples_received = c_.received;
  s.rejected_samples = c_.rejected_total();
  s.dropped_samples = c_.dropped_total();
  s.deadline_misses = c_.deadline_total();
  s.intentions_published = c_.intentions;
  s.plans_published = c_.plans;
  s.stats_window = rec_stats_.window();
  s.recognise = {rec_stats_.last(), rec_stats_.window_quantile(0.5), rec_stats_.window_quantile(0.99),
                 rec_stats_.max()};
  s.plan = {plan_stats_.last(), plan_stats_.window_quantile(0.5), plan_stats_.window_quantile(0.99),
            plan_stats_.max()};
  s.message = status_message(note);
  if (!tr_.publish_status(s)) ++c_.publish_errors;
  next_status_ns_ = clock_.mono_ns() + to_ns(opt_.status_period_s);
}

template <class Cfg>
void Node<Cfg>::print_summary(std::FILE* f) noexcept {
  const Counters& c = c_;
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::fprintf(f, "motionflow-node: summary (model %s, final state %s)\n", model_id_, state_name(state_));
  std::fprintf(f,
               "  samples: received %llu, accepted %llu, rejected %llu (malformed %llu, non_finite %llu, stale %llu, "
               "future %llu, backwards %llu), dropped %llu (queue %llu, transport %llu)\n",
               u(c.received), u(c.accepted), u(c.rejected_total()), u(c.rejected[0]), u(c.rejected[1]),
               u(c.rejected[2]), u(c.rejected[3]), u(c.rejected[4]), u(c.dropped_total()), u(c.dropped_queue),
               u(c.lost_transport));
  std::fprintf(f,
               "  published: intentions %llu, plans %llu (plan failures %llu, superseded %llu); motions %llu, holds %llu, "
               "publisher restarts %llu; errors: publish %llu, transport %llu\n",
               u(c.intentions), u(c.plans), u(c.plan_failures), u(c.plans_superseded), u(c.motions), u(c.holds), u(c.restarts),
               u(c.publish_errors), u(c.transport_errors));
  std::fprintf(f, "  cycle times over the run (us):\n");
  std::fprintf(f, "    %-10s %8s %10s %10s %10s %10s %10s %8s\n", "cycle", "count", "median", "p99", "max", "mean",
               "deadline", "misses");
  TimingStats* st[2] = {&rec_stats_, &plan_stats_};
  const char* names[2] = {"recognise", "plan"};
  const double dl[2] = {opt_.deadline_sample_ms * 1e3, opt_.deadline_plan_ms * 1e3};
  const std::uint64_t miss[2] = {c.deadline_sample, c.deadline_plan};
  for (int i = 0; i < 2; ++i)
    std::fprintf(f, "    %-10s %8llu %10.1f %10.1f %10.1f %10.1f %10.0f %8llu\n", names[i], u(st[i]->count()),
                 st[i]->run_quantile(0.5), st[i]->run_quantile(0.99), st[i]->max(), st[i]->mean(), dl[i], u(miss[i]));
  std::fflush(f);
}

template class Node<SbcDouble>;
template class Node<SbcFloat>;

}  // namespace mf::node
