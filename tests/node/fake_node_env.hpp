// A scripted transport and a manual clock for the node logic tests (no DDS).
//
// FakeClock: monotonic time is set by the test (or advanced by FakeTransport::poll while it
// "waits"); wall time = wall_base + monotonic. Optionally every mono_ns() read advances the
// clock (to simulate processing time for the deadline tests). Thread-safe (atomics).
//
// FakeTransport: hand samples are scripted with an arrival time; poll() delivers every sample
// that has arrived, else advances the clock to the next arrival or by the timeout. Publications
// are recorded into vectors reserved up front (no allocation while within the reservation).
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/controller/node.hpp"

namespace mf::controller::test {

class FakeClock final : public mf::port::Clock {
 public:
  explicit FakeClock(double wall_base = 1.7e9) : wall_base_(wall_base) {}
  std::int64_t mono_ns() noexcept override { return now_.fetch_add(tick_, std::memory_order_relaxed); }
  double wall_s() noexcept override { return wall_base_ + static_cast<double>(peek()) * 1e-9; }
  std::int64_t peek() const noexcept { return now_.load(std::memory_order_relaxed); }
  void set(std::int64_t t) noexcept { now_.store(t, std::memory_order_relaxed); }
  void set_tick(std::int64_t t) noexcept { tick_ = t; }
  double wall_at(std::int64_t mono) const noexcept { return wall_base_ + static_cast<double>(mono) * 1e-9; }

 private:
  double wall_base_;
  std::atomic<std::int64_t> now_{1'000'000'000};
  std::int64_t tick_ = 0;
};

struct RecIntention {
  double stamp = 0;
  std::uint32_t seq = 0, sample_count = 0;
  int most_likely = -1, clusters = 0;
  double confidence = 0;
  double p[8] = {};
  bool goal_valid = false;
  double goal[3] = {};
  char model_id[17] = {};
};

struct RecPlan {
  double stamp = 0;
  std::int64_t mono = 0;
  int joints = 0, points = 0;
  const char* names[16] = {};
  double q[50][7] = {};
  double dt = 0;
  std::uint64_t seed = 0;
  int cluster = -1;
  char frame_id[16] = {};
};

struct RecStatus {
  std::int64_t mono = 0;
  mf::dds::NodeStatusView s;
  char message[256] = {};
};

struct Arrival {
  std::int64_t at_ns = 0;
  HandSample s;
};

class FakeTransport final : public Transport {
 public:
  explicit FakeTransport(FakeClock& clock, std::size_t reserve = 4096) : clock_(clock) {
    script_.reserve(reserve);
    intentions.reserve(reserve);
    plans.reserve(512);
    statuses.reserve(reserve);
  }

  // ---- script ----
  /// A sample arriving at at_ns, stamped `latency` s before its arrival (wall clock).
  HandSample& add_point(std::int64_t at_ns, double x, double y, double z, double latency = 0.001) {
    Arrival a;
    a.at_ns = at_ns;
    a.s.t = clock_.wall_at(at_ns) - latency;
    a.s.x = x;
    a.s.y = y;
    a.s.z = z;
    std::strcpy(a.s.frame_id, "base");
    script_.push_back(a);
    return script_.back().s;
  }
  /// Schedules a demo's hand samples from start_ns at its recorded rate / speed; returns the
  /// arrival time of its last sample.
  std::int64_t add_demo(const mf::apps::Demo& d, std::int64_t start_ns, double speed = 1.0) {
    std::int64_t last = start_ns;
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      last = start_ns + static_cast<std::int64_t>((d.t[k] - d.t.front()) / speed * 1e9);
      add_point(last, d.h[k].x(), d.h[k].y(), d.h[k].z());
    }
    return last;
  }

  // ---- Transport ----
  PollResult poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept override {
    PollResult r;
    const std::int64_t now = clock_.peek();
    if (!(next_ < script_.size() && script_[next_].at_ns <= now)) {
      if (woken_.exchange(false)) return r;
      std::int64_t target = now + timeout_ns;
      if (next_ < script_.size() && script_[next_].at_ns < target) target = script_[next_].at_ns;
      if (target > now) clock_.set(target);
    }
    const std::int64_t t = clock_.peek();
    while (next_ < script_.size() && script_[next_].at_ns <= t) {
      queue.push(script_[next_].s);
      ++next_;
      ++r.taken;
    }
    return r;
  }

  mf::dds::Result publish_intention(const mf::dds::IntentionView& m) noexcept override {
    if (fail_publish) return refused();
    RecIntention r;
    r.stamp = m.stamp_s;
    r.seq = m.sequence_number;
    r.sample_count = m.sample_count;
    r.most_likely = m.most_likely;
    r.clusters = m.clusters;
    r.confidence = m.confidence;
    for (int k = 0; k < m.clusters && k < 8; ++k) r.p[k] = m.probabilities[k];
    r.goal_valid = m.goal_valid;
    for (int c = 0; c < 3; ++c) r.goal[c] = m.goal[c];
    std::strncpy(r.model_id, m.model_id, 16);
    if (intentions.size() < intentions.capacity()) intentions.push_back(r);
    return {};
  }

  mf::dds::Result publish_plan(double stamp_s, const char* frame_id, const mf::dds::PlanView& m) noexcept override {
    if (fail_publish) return refused();
    RecPlan r;
    r.stamp = stamp_s;
    r.mono = clock_.peek();
    r.joints = m.joints;
    r.points = m.points;
    for (int j = 0; j < m.joints && j < 16; ++j) r.names[j] = m.joint_names[j];
    for (int p = 0; p < m.points && p < 50; ++p)
      for (int j = 0; j < m.joints && j < 7; ++j) r.q[p][j] = m.positions[p * m.point_stride + j];
    r.dt = m.dt_s;
    if (plan_info) plan_info(r);  // seed and cluster: not on the wire, from the node
    std::strncpy(r.frame_id, frame_id, 15);
    if (plans.size() < plans.capacity()) plans.push_back(r);
    return {};
  }

  mf::dds::Result publish_status(const mf::dds::NodeStatusView& m) noexcept override {
    RecStatus r;
    r.mono = clock_.peek();
    r.s = m;
    std::strncpy(r.message, m.message, 255);
    r.s.message = nullptr;
    r.s.model_id = nullptr;
    if (statuses.size() < statuses.capacity()) statuses.push_back(r);
    return {};
  }

  int publishers() noexcept override { return 1; }
  int other_writers() noexcept override { return others; }
  const char* other_writer_topic() noexcept override { return others ? "rt/motionflow/intention" : ""; }
  static mf::dds::Result refused() noexcept { return mf::dds::Result::error(mf::dds::Errc::kDdsError, "fake: refused"); }
  void wake() noexcept override { woken_.store(true); }

  std::vector<RecIntention> intentions;
  std::vector<RecPlan> plans;
  std::vector<RecStatus> statuses;
  bool fail_publish = false;
  int others = 0;  ///< what other_writers() reports (a second node)
  /// Called for each recorded plan (fills what only the node knows: seed, cluster).
  std::function<void(RecPlan&)> plan_info;

 private:
  FakeClock& clock_;
  std::vector<Arrival> script_;
  std::size_t next_ = 0;
  std::atomic<bool> woken_{false};
};

}  // namespace mf::controller::test
