#include "motionflow/controller/plan_worker.hpp"

namespace mf::controller {

bool PlanWorker::start(Fn run, Fn finished, void* ctx, bool thread) noexcept {
  run_ = run;
  finished_ = finished;
  ctx_ = ctx;
  if (!thread || thread_.joinable()) return true;
  {
    std::lock_guard<std::mutex> lk(mu_);
    quit_ = false;  // a start after stop() makes a fresh thread
  }
  try {
    thread_ = std::thread([this] { main(); });
  } catch (...) {
    return false;  // no thread: jobs run inline
  }
  return true;
}

void PlanWorker::submit() noexcept {
  if (thread_.joinable()) {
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
  if (run_) run_(ctx_);
  std::lock_guard<std::mutex> lk(mu_);
  result_ready_ = true;
}

bool PlanWorker::take_result() noexcept {
  std::lock_guard<std::mutex> lk(mu_);
  if (!result_ready_) return false;
  result_ready_ = false;
  busy_ = false;
  return true;
}

bool PlanWorker::busy() noexcept {
  std::lock_guard<std::mutex> lk(mu_);
  return busy_;
}

bool PlanWorker::computing() noexcept {
  std::lock_guard<std::mutex> lk(mu_);
  return busy_ && !result_ready_;
}

void PlanWorker::stop() noexcept {
  {
    std::lock_guard<std::mutex> lk(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PlanWorker::main() noexcept {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    cv_.wait(lk, [this] { return job_ready_ || quit_; });
    if (job_ready_) {
      job_ready_ = false;
      lk.unlock();
      run_(ctx_);
      lk.lock();
      result_ready_ = true;
      // Still under the lock: whoever sees !computing() also sees the wake-up (the loop's next
      // poll returns at once instead of waiting out its timeout).
      if (finished_) finished_(ctx_);
      continue;
    }
    if (quit_) break;
  }
}

}  // namespace mf::controller
