// The controller node (docs/node.md): hand samples in; intentions, plans and status out,
// through a Transport (transport.hpp); time through a port::Clock (motionflow/port/clock.hpp).
// motionflow-node (apps/node/main.cpp) plugs in Cyclone DDS (dds_transport.hpp) and the system
// clocks; tests/node plugs in a scripted fake.
//
// One thread calls Node::step() in a loop. A step: wait (bounded) for hand samples, move every
// available one into the bounded SampleQueue (newest kept, drops counted), process them in
// order (validate -> recognise -> publish an intention), then the timers: hold, replan, status.
// Plans are computed on the PlanWorker (plan_worker.hpp) and published by the loop thread.
//
// States (mf::dds::NodeState, the values of motionflow_msgs/NodeStatus.state): booting ->
// waiting (bind) -> running (first accepted sample) <-> holding (no accepted sample for
// Options::hold_after_s; the next one starts a new motion).
//
// Allocation: the constructor and bind() allocate (queue, worker thread); step(), tick(), the
// status and every publication allocate nothing (checked by tests/node with a counting
// malloc). Memory: the recognizer, predictor and planner state, ~1 MB for SbcDouble: allocate
// the node on the heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "motionflow/config.hpp"
#include "motionflow/controller/counters.hpp"
#include "motionflow/controller/hysteresis.hpp"
#include "motionflow/controller/plan_worker.hpp"
#include "motionflow/controller/sample_queue.hpp"
#include "motionflow/controller/timing_stats.hpp"
#include "motionflow/controller/transport.hpp"
#include "motionflow/dds/types.hpp"
#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/port/clock.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/status.hpp"

namespace mf::controller {

using mf::dds::NodeState;

struct Options {
  double replan_period_s = 2.0;     ///< periodic replanning while running (paper: Manipulator-X)
  double hold_after_s = 1.0;        ///< no accepted sample this long: holding, next one = new motion
  double stale_s = 0.5;             ///< reject stamps older than receipt - stale_s
  double future_s = 0.5;            ///< reject stamps newer than receipt + future_s
  std::size_t queue_capacity = 32;  ///< bounded sample queue (newest kept)
  int hysteresis_samples = 3;
  double hysteresis_margin = 0.1;
  int restart_after_backwards = 5;  ///< this many consecutive backwards stamps = publisher restart
  /// One hand writer at a time: the node locks onto the writer of the first accepted sample and
  /// counts every other writer's samples as Reject::kOtherSource until the locked one has sent
  /// nothing for this long; the writer of the next accepted sample is then locked (a new
  /// motion). A writer whose samples are all rejected never takes the lock. docs/node.md.
  double source_timeout_s = 1.0;
  /// Workspace rule: a sample farther outside the box of the model's training positions (every
  /// demo's points) than workspace_margin x the box's diagonal, on any axis, is rejected as
  /// Reject::kOutsideWorkspace. < 0: no workspace check.
  double workspace_margin = 1.0;
  double status_period_s = 1.0;
  double deadline_sample_ms = 10.0;
  double deadline_plan_ms = 100.0;
  std::int64_t wait_timeout_ns = 20'000'000;  ///< longest a step waits for samples
  const char* plan_frame_id = "base";          ///< header.frame_id of the plans (robot base)
  bool plan = true;                            ///< false: recognition only
  /// Plan on the worker thread (default): recognition goes on while a plan is computed; the
  /// result is published by the loop thread at its next step (the worker wakes it). false:
  /// plan inline in step() (deterministic; the unit tests use it).
  bool plan_async = true;
};

/// What the node knows of the plan it published last (the wire's JointTrajectory carries
/// neither the seed nor the cluster).
struct PublishedPlan {
  std::uint64_t seed = 0;  ///< the planner's seed: a counter from 1 (reproducible)
  int cluster = -1;        ///< most likely cluster when planned
  double span_s = 0;       ///< time the plan spans: the predicted rest of the partner's motion
};

template <class Cfg>
class Node {
 public:
  using Scalar = typename Cfg::Scalar;
  static constexpr int K = Cfg::kClusters;
  static constexpr int M = Cfg::kDemos;
  static constexpr int NT = Cfg::kSteps;
  static constexpr int J = Cfg::kJoints;

  /// Allocates the queue. transport and clock must outlive the node.
  Node(const Options& opt, Transport& transport, port::Clock& clock);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Binds a loaded model (must outlive the node), enters waiting and publishes the status.
  /// Errors: the recognizer's / planner's / predictor's bind status. Starts the plan worker
  /// (Options::plan_async).
  Status bind(const Model<Cfg>& model) noexcept;
  /// Stops the plan worker (also done by the destructor); a plan in flight is finished first.
  void stop() noexcept;
  /// True from a plan request until its result is collected by the loop thread (tick()).
  bool planning_busy() noexcept { return worker_.busy(); }
  /// True while the planner is still computing (the result is not ready yet).
  bool plan_computing() noexcept { return worker_.computing(); }

  /// One loop iteration (see file comment). No allocation.
  void step() noexcept;
  /// One last step without waiting: takes what the transport holds and its final counts (call
  /// before stop() at the end of a run, so the summary accounts for every sample).
  void drain() noexcept;
  /// Only the timers (hold, replan, status) at the clock's current time.
  void tick() noexcept;
  /// Publishes a status now, with `note` appended to the message (e.g. "shutting down").
  void publish_status(const char* note = nullptr) noexcept;

  NodeState state() const noexcept { return state_; }
  const Counters& counters() const noexcept { return c_; }
  TimingStats& recognise_stats() noexcept { return rec_stats_; }
  TimingStats& plan_stats() noexcept { return plan_stats_; }
  const char* model_id() const noexcept { return model_id_; }
  const Recognizer<Cfg>& recognizer() const noexcept { return rec_; }
  /// The plan published last (set before publish_plan is called); seed 0 before the first.
  const PublishedPlan& published_plan() const noexcept { return published_; }
  /// Time the last published plan spans (s): the predicted rest of the partner's motion
  /// (mf::Predictor, PredictSpan::kRemaining); 0 before the first plan.
  double plan_duration_s() const noexcept { return published_.span_s; }
  /// The configuration the node assumes the arm is at (published plans followed in time).
  void current_configuration(double* q) noexcept;
  /// The status message text as it would be published now.
  const char* status_message(const char* note = nullptr) noexcept;

  /// Human-readable run summary: counters and the cycle-time table.
  void print_summary(std::FILE* f) noexcept;

 private:
  void handle(const HandSample& s, double recv_wall) noexcept;
  // Validation in the documented order (docs/node.md); *new_source: from a writer not locked on.
  bool classify(const HandSample& s, double recv_wall, std::int64_t now, Reject* why, bool* restart,
                bool* new_source) noexcept;
  void step_with(std::int64_t timeout_ns) noexcept;
  void start_motion(std::int64_t now) noexcept;
  void set_workspace(const Model<Cfg>& model) noexcept;
  void request_plan(std::int64_t now) noexcept;
  void run_job() noexcept;       // computes job_ into plan_ (worker thread or inline)
  void collect_plan() noexcept;  // publishes a finished plan (loop thread)
  void set_state(NodeState s) noexcept;
  void configuration_at(std::int64_t now, double* q) noexcept;
  void compute_goal(mf::dds::IntentionView* out) noexcept;
  // ++*published (when given) on success, else a publish error with its code.
  void count_publication(const mf::dds::Result& r, std::uint64_t* published) noexcept;

  Options opt_;
  Transport& tr_;
  port::Clock& clock_;
  SampleQueue queue_;
  std::int64_t source_timeout_ns_;  // Options::source_timeout_s, once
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
  NodeState state_ = NodeState::kBooting;

  char model_id_[17] = {};
  const char* joint_names_[J] = {};
  int joints_ = 0;

  // sample stream
  bool have_last_ = false;
  double last_t_ = 0;
  int backwards_run_ = 0;
  std::int64_t last_accept_ns_ = 0;
  std::uint32_t motion_samples_ = 0;
  bool have_source_ = false;     // locked onto source_ (Options::source_timeout_s)
  std::uint64_t source_ = 0;
  std::int64_t source_last_ns_ = 0;
  bool workspace_on_ = false;
  double workspace_lo_[3] = {}, workspace_hi_[3] = {};  // the training box grown by the margin
  std::uint32_t sequence_ = 0;
  double probs_[K] = {};
  Scalar weights_[M] = {};
  double to_data_[12] = {};  // robot -> data frame: R^T (row-major 9), t (3), for the goal
  double inv_scale_ = 0;

  // planning (loop thread)
  bool replan_pending_ = false;
  std::int64_t next_plan_ns_ = 0;
  std::uint64_t seed_ = 0;
  bool have_plan_ = false;
  std::int64_t plan_start_ns_ = 0;
  PublishedPlan published_;
  double partner_start_[3] = {};  // the arm's hand (robot frame) when the motion started
  FramePose<Scalar> frames_[Cfg::kFrames];
  double cur_q_[NT][J] = {};
  Status last_plan_status_ = Status::kOk;
  mf::dds::Errc last_publish_error_ = mf::dds::Errc::kOk;  // the transport's code of the last failed publication
  // The job handed to the planner and its result: job_ is written by the loop thread while the
  // worker is not busy; plan_, job_status_, job_us_ by run_job() while it is.
  struct Job {
    Scalar q_now[J] = {};
    Scalar descriptor[K] = {};
    Scalar weights[M] = {};
    Scalar path[NT][3] = {};  // the predicted rest of the partner's motion (robot frame)
    Scalar velocity_end[3] = {};
    double span_s = 0;
    std::uint64_t seed = 0;
    std::uint64_t motion = 0;
    int cluster = -1;
  };
  Job job_;
  Status job_status_ = Status::kOk;
  double job_us_ = 0;
  PlanWorker worker_;

  // status
  std::int64_t next_status_ns_ = 0;
  char message_[256] = {};
};

extern template class Node<SbcDouble>;
extern template class Node<SbcFloat>;

}  // namespace mf::controller
