// The controller's plan worker: one background thread that runs one job at a time for the
// node's loop thread, so recognition goes on while a plan is computed.
//
// The loop thread writes the job's inputs while !busy(), submit()s, and later take_result()s
// (true once the job has run); then it reads the job's outputs. The worker runs `run(ctx)` and
// then, holding the worker's lock, `finished(ctx)` (the node wakes its transport there; it must
// not call back into the worker). Without a thread (start()
// asked for, or it failed) submit() runs the job inline: deterministic, what the unit tests use.
//
// Cost: start() creates the thread (may allocate, boot time only); submit(), take_result(),
// busy(), computing() take one mutex and allocate nothing. stop() joins the thread after the
// job in flight, if any, has finished.
#pragma once

#include <condition_variable>
#include <mutex>
#include <thread>

namespace mf::controller {

class PlanWorker {
 public:
  using Fn = void (*)(void* ctx);  // must not throw

  PlanWorker() = default;
  ~PlanWorker() { stop(); }
  PlanWorker(const PlanWorker&) = delete;
  PlanWorker& operator=(const PlanWorker&) = delete;

  /// Sets the job's functions and, with `thread`, starts the thread (kept when it runs).
  /// False when no thread could be made: jobs then run inline.
  bool start(Fn run, Fn finished, void* ctx, bool thread) noexcept;
  bool threaded() const noexcept { return thread_.joinable(); }
  /// Hands the job over (threaded) or runs it now (inline). Call only while !busy().
  void submit() noexcept;
  /// True (once) when a submitted job has run; busy() is false from then on.
  bool take_result() noexcept;
  /// From submit() until take_result() returned true.
  bool busy() noexcept;
  /// Submitted and not yet run.
  bool computing() noexcept;
  void stop() noexcept;

 private:
  void main() noexcept;

  Fn run_ = nullptr;
  Fn finished_ = nullptr;
  void* ctx_ = nullptr;
  std::mutex mu_;
  std::condition_variable cv_;
  bool busy_ = false;          // a job is in flight (guarded by mu_)
  bool job_ready_ = false;     // worker: a job waits (mu_)
  bool result_ready_ = false;  // loop: a result waits (mu_)
  bool quit_ = false;          // (mu_)
  std::thread thread_;
};

}  // namespace mf::controller
