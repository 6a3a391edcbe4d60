// The controller node's logic (docs/node.md), independent of DDS: hand samples in, intentions,
// plans and status out, through the Transport interface; time through the Clock interface.
// motionflow-node (main.cpp) plugs in Cyclone DDS (dds_transport.hpp) and the system clocks;
// tests/node plugs in a scripted fake.
//
// One thread calls Node::step() in a loop. A step: wait (bounded) for hand samples, move every
// available one into the bounded SampleQueue (newest kept, drops counted), process them in
// order (validate -> recognise -> publish an intention), then the timers: hold, replan, status.
//
// Allocation: the constructor and bind() allocate (queue, large state); step(), the status and
// every publication allocate nothing (checked by tests/node with a counting malloc).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "motionflow/config.hpp"
#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/status.hpp"

namespace mf::node {

// ---- states, reasons --------------------------------------------------------------------------
/// The node's state, with the values of motionflow_msgs/NodeStatus.state.
enum class State : std::uint8_t { kBooting = 0, kWaiting = 1, kRunning = 2, kHolding = 3, kFault = 4 };
const char* state_name(State s) noexcept;  ///< "BOOTING", ...

/// Why a hand sample was rejected (each counted on its own).
enum class Reject : int {
  kMalformed = 0,  ///< failed the transport's validation (bounds, nanosec >= 1e9) with finite numbers
  kNonFinite,      ///< NaN/Inf stamp or coordinate
  kStale,          ///< stamp older than receipt time - stale threshold
  kFuture,         ///< stamp newer than receipt time + future threshold
  kBackwards,      ///< stamp not after the previous accepted sample's (equal included)
  kCount
};
constexpr int kRejectReasons = static_cast<int>(Reject::kCount);
const char* reject_name(Reject r) noexcept;  ///< "malformed", ...

// ---- hand samples and the bounded queue -------------------------------------------------------
constexpr int kFrameIdCapacity = 64;

struct HandSample {
  double t = 0;               ///< header stamp, seconds since the epoch (CLOCK_REALTIME)
  double p[3] = {0, 0, 0};    ///< hand position (m), in frame_id
  bool wire_ok = true;        ///< the transport's own validation passed
  char frame_id[kFrameIdCapacity + 1] = {};
};

/// Fixed-capacity FIFO of hand samples. When full, a new sample overwrites the oldest (the
/// newest are kept) and dropped() counts it. Allocates once, in the constructor.
class SampleQueue {
 public:
  explicit SampleQueue(std::size_t capacity);
  std::size_t capacity() const noexcept { return cap_; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  /// Slot for a new newest sample (reset to defaults); drops the oldest when full.
  HandSample& push_slot() noexcept;
  void push(const HandSample& s) noexcept { push_slot() = s; }
  const HandSample& front() const noexcept { return buf_[head_]; }
  void pop() noexcept;
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  std::unique_ptr<HandSample[]> buf_;
  std::size_t cap_ = 0, head_ = 0, size_ = 0;
  std::uint64_t dropped_ = 0;
};

// ---- cycle timing -------------------------------------------------------------------------------
/// Cycle-time statistics without allocation after construction: a ring of the last kRing
/// values (exact median / p99 over that window) and a log-spaced histogram over the whole run
/// (50 bins per decade from 0.1 us to 1e8 us: quantiles within 2.3 %; exact while the run
/// holds no more than kRing values). Quantiles are nearest-rank: q-quantile = the
/// ceil(q n)-th smallest value.
class TimingStats {
 public:
  static constexpr std::size_t kRing = 4096;
  static constexpr int kBinsPerDecade = 50;
  static constexpr int kDecades = 9;  // 1e-1 .. 1e8 us
  static constexpr int kBins = kBinsPerDecade * kDecades + 2;  // + underflow, overflow

  void add(double us) noexcept;
  void clear() noexcept;
  std::uint64_t count() const noexcept { return count_; }
  double last() const noexcept { return last_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  std::uint32_t window() const noexcept {
    return static_cast<std::uint32_t>(count_ < kRing ? count_ : kRing);
  }
  /// Nearest-rank quantile (0 < q <= 1) over the last window() values; 0 when empty.
  double window_quantile(double q) noexcept;
  /// Over the whole run: exact while count() <= kRing, else from the histogram.
  double run_quantile(double q) noexcept;

 private:
  double ring_[kRing] = {};
  double scratch_[kRing] = {};
  std::uint64_t hist_[kBins] = {};
  std::size_t head_ = 0;
  std::uint64_t count_ = 0;
  double last_ = 0, max_ = 0, sum_ = 0;
};

// ---- replanning hysteresis ----------------------------------------------------------------------
/// Decides when the most likely cluster has changed enough to replan: a new cluster must be
/// the most likely for `samples` consecutive updates AND its probability must exceed the
/// committed cluster's by `margin` (before any commit, the committed probability is 1/K).
class Hysteresis {
 public:
  void configure(int samples, double margin, int clusters) noexcept;
  void reset() noexcept;
  /// After an accepted sample: most likely cluster b and the probabilities p[0..clusters).
  /// True when the committed cluster changes (to b).
  bool update(int b, const double* p) noexcept;
  int committed() const noexcept { return committed_; }

 private:
  int samples_ = 3;
  double margin_ = 0.1;
  int clusters_ = 1;
  int committed_ = -1;
  int candidate_ = -1;
  int run_ = 0;
};

/// q at normalised time s (clamped to [0, 1]) along a trajectory of `points` configurations
/// (row p at q + p * stride, `joints` values each), linearly interpolated between points.
void interpolate_path(const double* q, int points, std::ptrdiff_t stride, int joints, double s, double* out) noexcept;

// ---- options ------------------------------------------------------------------------------------
struct Options {
  double replan_period_s = 2.0;     ///< periodic replanning while RUNNING (paper: Manipulator-X)
  double hold_after_s = 1.0;        ///< no accepted sample this long: HOLDING, next one = new motion
  double stale_s = 0.5;             ///< reject stamps older than receipt - stale_s
  double future_s = 0.5;            ///< reject stamps newer than receipt + future_s
  std::size_t queue_capacity = 32;  ///< bounded sample queue (newest kept)
  int hysteresis_samples = 3;
  double hysteresis_margin = 0.1;
  int restart_after_backwards = 5;  ///< this many consecutive backwards stamps = publisher restart
  double status_period_s = 1.0;
  double deadline_sample_ms = 10.0;
  double deadline_plan_ms = 100.0;
  std::int64_t wait_timeout_ns = 20'000'000;  ///< longest a step waits for samples
  const char* plan_frame_id = "base";          ///< header.frame_id of the plans (robot base)
  bool plan = true;                            ///< false: recognition only
  /// Plan on a worker thread (default): recognition goes on while a plan is computed; the
  /// result is published by the loop thread at its next step (the worker wakes it). false:
  /// plan inline in step() (deterministic; the unit tests use it).
  bool plan_async = true;
};

// ---- what the node publishes (plain data; the transport converts) --------------------------
struct IntentionOut {
  double stamp_s = 0;
  const char* frame_id = "";
  const char* model_id = "";
  std::uint32_t sequence_number = 0;
  std::uint32_t sample_count = 0;
  const double* probabilities = nullptr;
  int clusters = 0;
  int most_likely = -1;
  double confidence = 0;
  bool goal_valid = false;
  double goal[3] = {0, 0, 0};
};

struct PlanOut {
  double stamp_s = 0;         ///< wall clock at publication = start of the trajectory
  const char* frame_id = "";
  const char* model_id = "";
  int joints = 0;
  int points = 0;
  const char* const* joint_names = nullptr;
  const double* positions = nullptr;  ///< point p, joint j at positions[p * point_stride + j]
  std::ptrdiff_t point_stride = 0;
  double dt_s = 0;                    ///< time_from_start of point p = p * dt_s
  std::uint64_t seed = 0;
  int cluster = -1;                   ///< most likely cluster when planned
};

struct CycleTimes {
  double last_us = 0, median_us = 0, p99_us = 0, max_us = 0;
};

struct StatusOut {
  double stamp_s = 0;
  State state = State::kBooting;
  const char* model_id = "";
  std::uint64_t samples_received = 0;
  std::uint64_t rejected_samples = 0;
  std::uint64_t dropped_samples = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t intentions_published = 0;
  std::uint64_t plans_published = 0;
  std::uint32_t stats_window = 0;
  CycleTimes recognise;
  CycleTimes plan;
  const char* message = "";
};

// ---- the interfaces ------------------------------------------------------------------------------
struct PollResult {
  std::size_t taken = 0;      ///< samples moved into the queue (including any it dropped)
  std::uint64_t lost = 0;     ///< samples the transport reported lost since the last poll
  bool error = false;         ///< the wait or take failed (counted; the node carries on)
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Waits up to timeout_ns for hand samples, then moves every available one into `queue`
  /// (queue.push_slot()), oldest first. Returns at once if samples are already there.
  virtual PollResult poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept = 0;
  virtual bool publish_intention(const IntentionOut& m) noexcept = 0;
  virtual bool publish_plan(const PlanOut& m) noexcept = 0;
  virtual bool publish_status(const StatusOut& m) noexcept = 0;
  /// Hand publishers currently matched; -1 if unknown.
  virtual int publishers() noexcept { return -1; }
  /// Makes a current or the next poll() return early (thread-safe; called by the plan worker).
  virtual void wake() noexcept {}
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t mono_ns() noexcept = 0;  ///< CLOCK_MONOTONIC: timers, cycle times
  virtual double wall_s() noexcept = 0;         ///< CLOCK_REALTIME: stamps, staleness
};

class SystemClock final : public Clock {
 public:
  std::int64_t mono_ns() noexcept override;
  double wall_s() noexcept override;
};

// ---- counters ------------------------------------------------------------------------------------
struct Counters {
  std::uint64_t received = 0;   ///< samples taken from the transport
  std::uint64_t accepted = 0;
  std::uint64_t rejected[kRejectReasons] = {};
  std::uint64_t dropped_queue = 0;       ///< overwritten in the full queue
  std::uint64_t lost_transport = 0;      ///< reported lost by the transport
  std::uint64_t deadline_sample = 0;
  std::uint64_t deadline_plan = 0;
  std::uint64_t intentions = 0;
  std::uint64_t plans = 0;
  std::uint64_t plan_failures = 0;
  std::uint64_t plans_superseded = 0;    ///< finished after a new motion started: not published
  std::uint64_t replans_on_change = 0;   ///< plan requests triggered by a committed cluster change
  std::uint64_t motions = 0;             ///< motions started (first sample, after a hold, restart)
  std::uint64_t holds = 0;
  std::uint64_t restarts = 0;            ///< publisher restarts (consecutive backwards stamps)
  std::uint64_t publish_errors = 0;
  std::uint64_t transport_errors = 0;

  std::uint64_t rejected_total() const noexcept {
    std::uint64_t n = 0;
    for (std::uint64_t r : rejected) n += r;
    return n;
  }
  std::uint64_t dropped_total() const noexcept { return dropped_queue + lost_transport; }
  std::uint64_t deadline_total() const noexcept { return deadline_sample + deadline_plan; }
};

// ---- the node -------------------------------------------------------------------------------------
template <class Cfg>
class Node {
 public:
  using T = typename Cfg::Scalar;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int J = Cfg::kJoints;

  /// Allocates the queue. transport and clock must outlive the node. Heap-allocate the node
  /// (it holds the recognizer and planner state, ~1 MB for SbcDouble).
  Node(const Options& opt, Transport& transport, Clock& clock);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Binds a loaded model (must outlive the node), enters WAITING and publishes the status.
  /// Errors: the recognizer's / planner's bind status, kModelBadParameter for a model whose
  /// mean demo duration is not positive. Starts the plan worker (Options::plan_async).
  Status bind(const Model<Cfg>& model) noexcept;
  /// Stops the plan worker (also done by the destructor); a plan in flight is finished first.
  void stop() noexcept;
  /// True from a plan request until its result is collected by the loop thread (tick()).
  bool planning_busy() noexcept;
  /// True while the planner is still computing (the result is not ready yet).
  bool plan_computing() noexcept;

  /// One loop iteration (see file comment). No allocation.
  void step() noexcept;
  /// Only the timers (hold, replan, status) at the clock's current time.
  void tick() noexcept;
  /// Publishes a status now, with `note` appended to the message (e.g. "shutting down").
  void publish_status(const char* note = nullptr) noexcept;

  State state() const noexcept { return state_; }
  const Counters& counters() const noexcept { return c_; }
  TimingStats& recognise_stats() noexcept { return rec_stats_; }
  TimingStats& plan_stats() noexcept { return plan_stats_; }
  const char* model_id() const noexcept { return model_id_; }
  const Recognizer<Cfg>& recognizer() const noexcept { return rec_; }
  /// Time the last published plan spans (s): the predicted rest of the partner's motion
  /// (mf::Predictor, PredictSpan::kRemaining); 0 before the first plan.
  double plan_duration_s() const noexcept { return cur_span_s_; }
  /// The configuration the node assumes the arm is at (published plans followed in time).
  void current_configuration(double* q) noexcept;
  /// The status message text as it would be published now.
  const char* status_message(const char* note = nullptr) noexcept;

  /// Human-readable run summary: counters and the cycle-time table.
  void print_summary(std::FILE* f) noexcept;

 private:
  void handle(const HandSample& s, double recv_wall) noexcept;
  bool classify(const HandSample& s, double recv_wall, Reject* why, bool* restart) noexcept;
  void start_motion(std::int64_t now) noexcept;
  void request_plan(std::int64_t now) noexcept;
  void run_job() noexcept;       // computes job_ into plan_ (worker thread or inline)
  void collect_plan() noexcept;  // publishes a finished plan (loop thread)
  void worker_main() noexcept;
  void set_state(State s) noexcept;
  void configuration_at(std::int64_t now, double* q) noexcept;
  void compute_goal(IntentionOut* out) noexcept;

  Options opt_;
  Transport& tr_;
  Clock& clock_;
  SampleQueue queue_;
  const Model<Cfg>* model_ = nullptr;
  Recognizer<Cfg> rec_;
  Planner<Cfg> planner_;
  Predictor<Cfg> predictor_;
  Prediction<Cfg> prediction_;  // loop thread, at each plan request
  Plan<Cfg> plan_;
  bool planning_ = false;
  Hysteresis hyst_;
  TimingStats rec_stats_, plan_stats_;
  Counters c_;
  State state_ = State::kBooting;

  char model_id_[17] = {};
  const char* joint_names_[J] = {};
  int joints_ = 0;

  // sample stream
  bool have_last_ = false;
  double last_t_ = 0;
  int backwards_run_ = 0;
  std::int64_t last_accept_ns_ = 0;
  std::uint32_t motion_samples_ = 0;
  std::uint32_t sequence_ = 0;
  double probs_[K] = {};
  T weights_[M] = {};
  double to_data_[12] = {};  // robot -> data frame: R^T (row-major 9), t (3), for the goal
  double inv_scale_ = 0;

  // planning (loop thread)
  bool replan_pending_ = false;
  std::int64_t next_plan_ns_ = 0;
  std::uint64_t seed_ = 0;
  bool have_plan_ = false;
  std::int64_t plan_start_ns_ = 0;
  double cur_span_s_ = 0;  // time the published plan cur_q_ spans
  double partner_start_[3] = {};  // the arm's hand (robot frame) when the motion started
  FramePose<T> frames_[Cfg::kFrames];
  double cur_q_[NT][J] = {};
  Status last_plan_status_ = Status::kOk;
  // the job handed to the planner and its result. job_ is written by the loop thread while no
  // job is in flight; plan_, job_status_, job_us_ by the planner while one is.
  struct Job {
    T q_now[J] = {};
    T descriptor[K] = {};
    T weights[M] = {};
    T path[NT][3] = {};  // the predicted rest of the partner's motion (robot frame)
    T velocity_end[3] = {};
    double span_s = 0;
    std::uint64_t seed = 0;
    std::uint64_t motion = 0;
    int cluster = -1;
  };
  Job job_;
  Status job_status_ = Status::kOk;
  double job_us_ = 0;
  std::mutex mu_;
  std::condition_variable cv_;
  bool busy_ = false;          // a job is in flight (guarded by mu_)
  bool job_ready_ = false;     // worker: a job waits (mu_)
  bool result_ready_ = false;  // loop: a result waits (mu_)
  bool quit_ = false;          // (mu_)
  std::thread worker_;

  // status
  std::int64_t next_status_ns_ = 0;
  char message_[256] = {};
};

extern template class Node<SbcDouble>;
extern template class Node<SbcFloat>;

}  // namespace mf::node
