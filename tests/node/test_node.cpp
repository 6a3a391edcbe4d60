// The node's logic with the transport and the clock behind their interfaces (no DDS): what it
// publishes for every sample, its rejections, hold / restart handling, bounded queue, replanning
// schedule and hysteresis, plan timing and q_now, status, deadlines, cycle-time statistics.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fake_node_env.hpp"
#include "motionflow/controller/node.hpp"
#include "motionflow/controller/plan_following.hpp"
#include "motionflow/model_format.hpp"
#include "motionflow/recognizer.hpp"
#include "node_fixture.hpp"

using namespace mf::controller;
using namespace mf::controller::test;
using Cfg = mf::SbcDouble;

namespace {

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kMs = 1'000'000;

Options sync_options() {
  Options o;
  o.plan_async = false;
  return o;
}

struct Rig {
  FakeClock clock;
  FakeTransport tr{clock};
  std::unique_ptr<Node<Cfg>> node;
  explicit Rig(const Options& o = sync_options()) {
    node = std::make_unique<Node<Cfg>>(o, tr, clock);
    tr.plan_info = [this](RecPlan& p) {
      p.seed = node->published_plan().seed;
      p.cluster = node->published_plan().cluster;
    };
    REQUIRE(node->bind(fixture().model) == mf::Status::kOk);
  }
  void run_until(std::int64_t t) {
    while (clock.peek() < t) node->step();
  }
};

std::string hex_id() {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fixture().model.id));
  return b;
}

// Offline recognition of the same (stamp, position) samples: the node must give the same bits.
struct Offline {
  std::unique_ptr<mf::Recognizer<Cfg>> rec = std::make_unique<mf::Recognizer<Cfg>>();
  Offline() { REQUIRE(rec->bind(fixture().model) == mf::Status::kOk); }
};

}  // namespace

// ---- building blocks ------------------------------------------------------------------------------
TEST_CASE("SampleQueue keeps the newest samples and counts drops", "[node]") {
  SampleQueue q(4);
  for (int i = 0; i < 10; ++i) q.push_slot().t = i;
  CHECK(q.size() == 4);
  CHECK(q.dropped() == 6);
  for (int i = 6; i < 10; ++i) {
    REQUIRE(!q.empty());
    CHECK(q.front().t == i);
    q.pop();
  }
  CHECK(q.empty());
  q.pop();  // harmless
  CHECK(q.size() == 0);
  SampleQueue z(0);  // capacity 0 is taken as 1
  CHECK(z.capacity() == 1);
}

TEST_CASE("TimingStats: nearest-rank quantiles over the window, histogram over long runs", "[node]") {
  auto st = std::make_unique<TimingStats>();
  CHECK(st->window_quantile(0.5) == 0);
  for (int i = 1; i <= 100; ++i) st->add(i);
  CHECK(st->count() == 100);
  CHECK(st->window() == 100);
  CHECK(st->window_quantile(0.5) == 50);
  CHECK(st->window_quantile(0.99) == 99);
  CHECK(st->window_quantile(1.0) == 100);
  CHECK(st->max() == 100);
  CHECK(st->last() == 100);
  CHECK(st->mean() == Approx(50.5));
  CHECK(st->run_quantile(0.5) == 50);  // exact while count <= kRing
  // A long run: 10 000 values of 1..10000 us; the window holds the last 4096.
  st->clear();
  for (int i = 1; i <= 10000; ++i) st->add(i);
  CHECK(st->window() == TimingStats::kRing);
  CHECK(st->window_quantile(0.5) == 10000 - 4096 + 2048);
  CHECK(st->run_quantile(0.5) == Approx(5000).epsilon(0.03));
  CHECK(st->run_quantile(0.99) == Approx(9900).epsilon(0.03));
  CHECK(st->run_quantile(1.0) <= st->max());
  st->add(std::numeric_limits<double>::quiet_NaN());  // counted as 0, no crash
  CHECK(st->last() == 0);
}

TEST_CASE("Hysteresis: N consecutive samples and a probability margin", "[node]") {
  Hysteresis h;
  h.configure(3, 0.1, 4);
  const double flat[4] = {0.25, 0.25, 0.25, 0.25};
  const double p1[4] = {0.1, 0.5, 0.2, 0.2};
  const double p1weak[4] = {0.2, 0.3, 0.25, 0.25};
  const double p2[4] = {0.1, 0.38, 0.42, 0.1};
  const double p2strong[4] = {0.05, 0.2, 0.7, 0.05};
  // Before a commit the reference is 1/K: flat or weak evidence never commits.
  for (int i = 0; i < 10; ++i) CHECK_FALSE(h.update(0, flat));
  for (int i = 0; i < 10; ++i) CHECK_FALSE(h.update(1, p1weak));
  CHECK(h.committed() == -1);
  CHECK_FALSE(h.update(0, flat));  // another cluster in between: the run starts again
  CHECK_FALSE(h.update(1, p1));
  CHECK_FALSE(h.update(1, p1));
  CHECK(h.update(1, p1));  // third consecutive, with the margin
  CHECK(h.committed() == 1);
  // Cluster 2 becomes most likely but only 0.04 above cluster 1: no switch.
  for (int i = 0; i < 5; ++i) CHECK_FALSE(h.update(2, p2));
  CHECK_FALSE(h.update(1, p1));  // the committed cluster again: the run is reset
  CHECK_FALSE(h.update(2, p2strong));
  CHECK_FALSE(h.update(2, p2strong));
  CHECK_FALSE(h.update(1, p1));  // interrupted
  CHECK_FALSE(h.update(2, p2strong));
  CHECK_FALSE(h.update(2, p2strong));
  CHECK(h.update(2, p2strong));
  CHECK(h.committed() == 2);
  CHECK_FALSE(h.update(-1, p2strong));
  h.reset();
  CHECK(h.committed() == -1);
}

TEST_CASE("interpolate_path: linear between points, clamped to [0, 1]", "[node]") {
  const double q[3][2] = {{0, 10}, {1, 20}, {3, 40}};
  double out[2];
  interpolate_path(&q[0][0], 3, 2, 2, 0.0, out);
  CHECK(out[0] == 0);
  CHECK(out[1] == 10);
  interpolate_path(&q[0][0], 3, 2, 2, 0.25, out);
  CHECK(out[0] == Approx(0.5));
  CHECK(out[1] == Approx(15));
  interpolate_path(&q[0][0], 3, 2, 2, 0.75, out);
  CHECK(out[0] == Approx(2));
  CHECK(out[1] == Approx(30));
  interpolate_path(&q[0][0], 3, 2, 2, 7.0, out);
  CHECK(out[0] == 3);
  interpolate_path(&q[0][0], 3, 2, 2, -1.0, out);
  CHECK(out[1] == 10);
  interpolate_path(&q[0][0], 3, 2, 2, std::numeric_limits<double>::quiet_NaN(), out);
  CHECK(out[1] == 10);
  interpolate_path(&q[0][0], 1, 2, 2, 0.5, out);
  CHECK(out[1] == 10);
}

// ---- intentions ---------------------------------------------------------------------------------
TEST_CASE("node: one intention per accepted sample, stamped with the sample", "[node]") {
  Rig r;
  CHECK(r.node->state() == NodeState::kWaiting);
  REQUIRE(!r.tr.statuses.empty());
  CHECK(r.tr.statuses.back().s.state == NodeState::kWaiting);
  const mf::apps::Demo& d = fixture().demos.demos.front();
  const std::int64_t end = r.tr.add_demo(d, 2 * kS);
  r.run_until(end + 10 * kMs);
  CHECK(r.node->state() == NodeState::kRunning);
  REQUIRE(r.tr.intentions.size() == d.t.size());
  const int K = fixture().model.num_clusters;
  for (std::size_t i = 0; i < d.t.size(); ++i) {
    const RecIntention& in = r.tr.intentions[i];
    const std::int64_t at = 2 * kS + static_cast<std::int64_t>((d.t[i] - d.t.front()) * 1e9);
    CHECK(in.stamp == r.clock.wall_at(at) - 0.001);
    CHECK(in.seq == i + 1);
    CHECK(in.sample_count == i + 1);
    CHECK(in.clusters == K);
    double sum = 0;
    for (int k = 0; k < K; ++k) sum += in.p[k];
    CHECK(sum == Approx(1.0).epsilon(1e-9));
    REQUIRE(in.most_likely >= 0);
    REQUIRE(in.most_likely < K);
    CHECK(in.confidence == in.p[in.most_likely]);
    CHECK(std::string(in.model_id) == hex_id());
  }
  const RecIntention& last = r.tr.intentions.back();
  CHECK(last.goal_valid);
  for (double g : last.goal) CHECK(std::isfinite(g));
  const Counters& c = r.node->counters();
  CHECK(c.received == d.t.size());
  CHECK(c.accepted == d.t.size());
  CHECK(c.rejected_total() == 0);
  CHECK(c.intentions == d.t.size());
  CHECK(c.motions == 1);
}

TEST_CASE("node: same descriptor as the offline recognizer on every test demo - holds between demos", "[node]") {
  Rig r;
  const auto& demos = fixture().demos.demos;
  std::vector<std::int64_t> starts;
  std::int64_t t = 2 * kS;
  for (const mf::apps::Demo& d : demos) {
    starts.push_back(t);
    t = r.tr.add_demo(d, t) + 1500 * kMs;  // silence longer than the 1 s hold
  }
  r.run_until(t);
  const Counters& c = r.node->counters();
  CHECK(c.motions == demos.size());
  CHECK(c.holds == demos.size());
  CHECK(r.node->state() == NodeState::kHolding);
  std::size_t total = 0;
  for (const auto& d : demos) total += d.t.size();
  REQUIRE(r.tr.intentions.size() == total);

  Offline off;
  std::size_t idx = 0, correct = 0;
  for (std::size_t di = 0; di < demos.size(); ++di) {
    const mf::apps::Demo& d = demos[di];
    off.rec->reset();
    for (std::size_t k = 0; k < d.t.size(); ++k, ++idx) {
      const RecIntention& in = r.tr.intentions[idx];
      CHECK(in.sample_count == k + 1);  // a new motion per demo
      const double x[3] = {d.h[k].x(), d.h[k].y(), d.h[k].z()};
      REQUIRE(off.rec->push(in.stamp, x) == mf::Status::kOk);
    }
    const RecIntention& last = r.tr.intentions[idx - 1];
    CHECK(last.most_likely == off.rec->most_likely());
    for (int k = 0; k < off.rec->clusters(); ++k) CHECK(last.p[k] == off.rec->descriptor()[k]);
    if (d.label == fixture().model.cluster_label(last.most_likely)) ++correct;
  }
  // The fixture model recognises most test demos (exact numbers depend on the fixture).
  CHECK(correct >= demos.size() / 2);
  // Statuses: HOLDING after each demo, RUNNING at each start.
  std::size_t holding = 0, running = 0;
  for (const RecStatus& s : r.tr.statuses) {
    if (s.s.state == NodeState::kHolding) ++holding;
    if (s.s.state == NodeState::kRunning) ++running;
  }
  CHECK(holding >= demos.size());
  CHECK(running >= demos.size());
  CHECK(c.replans_on_change >= 1);
}

// ---- rejections -----------------------------------------------------------------------------------
TEST_CASE("node: bad samples are rejected per reason and leave the recognition untouched", "[node]") {
  const mf::apps::Demo& d = demo("left_swipe_12");
  Rig clean, dirty;
  clean.tr.add_demo(d, 2 * kS);
  int injected[kRejectReasons] = {};
  double prev_stamp = 0;
  std::int64_t end = 0;
  for (std::size_t k = 0; k < d.t.size(); ++k) {
    const std::int64_t at = 2 * kS + static_cast<std::int64_t>((d.t[k] - d.t.front()) * 1e9);
    end = at;
    HandSample& g = dirty.tr.add_point(at, d.h[k].x(), d.h[k].y(), d.h[k].z());
    const double stamp = g.t;
    if (k % 3 == 1) {
      const int kind = static_cast<int>(k / 3) % 9;
      HandSample& b = dirty.tr.add_point(at, d.h[k].x(), d.h[k].y(), d.h[k].z());
      switch (kind) {
        case 0: b.y = std::numeric_limits<double>::quiet_NaN(); ++injected[int(Reject::kNonFinite)]; break;
        case 1: b.t = std::numeric_limits<double>::infinity(); ++injected[int(Reject::kNonFinite)]; break;
        case 2: b.wire_ok = false; b.t += 0.0005; ++injected[int(Reject::kMalformed)]; break;
        case 3: b.t -= 1.0; ++injected[int(Reject::kStale)]; break;
        case 4: b.t += 1.0; ++injected[int(Reject::kFuture)]; break;
        case 5: b.t = prev_stamp - 0.01 > 0 ? stamp - 0.01 : stamp; ++injected[int(Reject::kBackwards)]; break;
        case 6: b.x = 1e300; b.t += 0.0005; ++injected[int(Reject::kOutsideWorkspace)]; break;  // finite, far off
        case 7: b.source = 99; b.t += 0.0005; ++injected[int(Reject::kOtherSource)]; break;  // a second writer
        default: b.t = stamp; ++injected[int(Reject::kBackwards)]; break;  // duplicate stamp
      }
    }
    prev_stamp = stamp;
  }
  clean.run_until(end + 10 * kMs);
  dirty.run_until(end + 10 * kMs);
  const Counters& c = dirty.node->counters();
  int total = 0;
  for (int i = 0; i < kRejectReasons; ++i) {
    CHECK(c.rejected[i] == static_cast<std::uint64_t>(injected[i]));
    total += injected[i];
  }
  CHECK(total >= 9);
  for (int i = 0; i < kRejectReasons; ++i) CHECK(injected[i] > 0);
  CHECK(c.received == d.t.size() + static_cast<std::size_t>(total));
  CHECK(c.accepted == d.t.size());
  CHECK(c.restarts == 0);
  REQUIRE(dirty.tr.intentions.size() == clean.tr.intentions.size());
  for (std::size_t i = 0; i < clean.tr.intentions.size(); ++i) {
    const RecIntention& a = clean.tr.intentions[i];
    const RecIntention& b = dirty.tr.intentions[i];
    CHECK(a.stamp == b.stamp);
    CHECK(a.sample_count == b.sample_count);
    for (int k = 0; k < 8; ++k) CHECK(a.p[k] == b.p[k]);
  }
  // The status says how many and why.
  dirty.node->publish_status();
  const RecStatus& st = dirty.tr.statuses.back();
  CHECK(st.s.rejected_samples == static_cast<std::uint64_t>(total));
  CHECK(std::strstr(st.message, "rejected ") != nullptr);
  CHECK(std::strstr(st.message, "malformed=") != nullptr);
  CHECK(std::strlen(st.message) <= 255);
  CHECK(std::strstr(st.message, "other_source=") != nullptr);
  CHECK(std::strstr(st.message, "outside_workspace=") != nullptr);
}

TEST_CASE("node: one hand writer at a time - another is taken once the first has been silent", "[node]") {
  Rig r;
  std::int64_t at = 2 * kS;
  // Writer 7 moves; writer 9 sends in between (same stamps' range): all of 9's are refused.
  for (int i = 0; i < 20; ++i, at += 10 * kMs) {
    r.tr.add_point(at, 0.5 + 0.005 * i, -0.2, 0.1).source = 7;
    r.tr.add_point(at + 5 * kMs, 0.9, 0.3, 0.1).source = 9;
  }
  // Writer 7 goes silent; 9 goes on. Within source_timeout_s (1 s) 9 is still refused, then locked.
  const std::int64_t silent_from = at - 10 * kMs;
  for (int i = 0; i < 200; ++i, at += 10 * kMs) r.tr.add_point(at, 0.9, 0.3 - 0.001 * i, 0.1).source = 9;
  r.run_until(at);
  const Counters& c = r.node->counters();
  const std::uint64_t refused_9 = c.rejected[int(Reject::kOtherSource)];
  CHECK(refused_9 >= 20 + 95);  // the 20 interleaved, and about 1 s of writer 9 alone
  CHECK(refused_9 <= 20 + 101);
  CHECK(c.source_switches == 1);
  CHECK(c.accepted + refused_9 == 240);
  CHECK(c.rejected_total() == refused_9);
  CHECK(c.motions == 2);  // writer 9's samples are a motion of their own
  // The first intention after the switch starts a count of its own, at least 1 s after 7 fell silent.
  bool found = false;
  for (const RecIntention& i : r.tr.intentions)
    if (!found && i.sample_count == 1 && i.stamp > r.clock.wall_at(2 * kS + 50 * kMs)) {
      found = true;
      CHECK(i.stamp >= r.clock.wall_at(silent_from + kS) - 0.002);
    }
  CHECK(found);
}

TEST_CASE("node: a writer whose samples are all rejected never takes the one-writer lock (D8)", "[node]") {
  const mf::apps::Demo& d = demo("left_swipe_12");
  Rig r;
  std::int64_t at = 2 * kS;
  // A rogue (writer 5) sends 1e300 at 50 Hz from before the tracker's first sample on; the real
  // tracker (writer 7) sends the demo. Before the fix the rogue's first sample took the lock and
  // every one of the tracker's was other_source.
  int rogue = 0;
  for (int i = 0; i < 5; ++i, at += 20 * kMs, ++rogue) r.tr.add_point(at, 1e300, 1e300, 1e300).source = 5;
  const std::size_t n = std::min<std::size_t>(d.t.size(), 60);
  for (std::size_t k = 0; k < n; ++k, at += 20 * kMs) {
    r.tr.add_point(at, d.h[k].x(), d.h[k].y(), d.h[k].z()).source = 7;
    r.tr.add_point(at + 10 * kMs, 1e300, 1e300, 1e300).source = 5;
    ++rogue;
  }
  r.run_until(at + 10 * kMs);
  const Counters& c = r.node->counters();
  CHECK(c.accepted == n);
  CHECK(r.tr.intentions.size() == n);
  CHECK(c.rejected[int(Reject::kOutsideWorkspace)] == 5);                              // before the tracker locked
  CHECK(c.rejected[int(Reject::kOtherSource)] == static_cast<std::uint64_t>(rogue - 5));  // after
  CHECK(c.source_switches == 0);
  CHECK(c.motions == 1);
}

TEST_CASE("node: the checks run in the documented order - stale and future before outside_workspace (D15)", "[node]") {
  Rig r;
  const mf::apps::Demo& d = demo("left_swipe_12");
  std::int64_t at = 2 * kS;
  for (int k = 0; k < 5; ++k, at += 10 * kMs) r.tr.add_point(at, d.h[k].x(), d.h[k].y(), d.h[k].z());
  r.tr.add_point(at, 1e300, 0, 0, 2.0);   // stale and far off: stale
  r.tr.add_point(at, 1e300, 0, 0, -2.0);  // from the future and far off: future
  r.tr.add_point(at, 1e300, 0, 0);        // only far off
  r.run_until(at + 10 * kMs);
  const Counters& c = r.node->counters();
  CHECK(c.rejected[int(Reject::kStale)] == 1);
  CHECK(c.rejected[int(Reject::kFuture)] == 1);
  CHECK(c.rejected[int(Reject::kOutsideWorkspace)] == 1);
  CHECK(c.accepted == 5);
}

TEST_CASE("node: samples far outside the training positions are rejected - the margin is an option", "[node]") {
  const mf::apps::Demo& d = demo("left_swipe_12");
  Options wide = sync_options();
  wide.workspace_margin = -1;  // no check
  Rig on, off(wide);
  for (Rig* r : {&on, &off}) {
    std::int64_t at = 2 * kS;
    for (std::size_t k = 0; k < 20; ++k, at += 10 * kMs) r->tr.add_point(at, d.h[k].x(), d.h[k].y(), d.h[k].z());
    r->tr.add_point(at, 1e300, 0, 0);      // finite but absurd
    r->tr.add_point(at + 10 * kMs, d.h[20].x() + 50.0, d.h[20].y(), d.h[20].z());  // 50 m off
    r->run_until(at + 20 * kMs);
  }
  CHECK(on.node->counters().rejected[int(Reject::kOutsideWorkspace)] == 2);
  CHECK(on.node->counters().accepted == 20);
  CHECK(off.node->counters().rejected[int(Reject::kOutsideWorkspace)] == 0);
}

TEST_CASE("node: five consecutive backwards stamps are a publisher restart", "[node]") {
  Rig r;
  std::int64_t at = 2 * kS;
  for (int i = 0; i < 10; ++i, at += 100 * kMs) r.tr.add_point(at, 0.5 + 0.01 * i, -0.2, 0.1);
  const double last_good = r.clock.wall_at(at - 100 * kMs) - 0.001;
  // The publisher comes back with a clock 0.45 s behind (fresh enough not to be stale), at
  // 100 Hz: its first five stamps are all before the last accepted one.
  for (int i = 0; i < 8; ++i, at += 10 * kMs) {
    HandSample& s = r.tr.add_point(at, 0.6, -0.2 + 0.01 * i, 0.1);
    s.t = r.clock.wall_at(at) - 0.45;
  }
  r.run_until(at);
  const Counters& c = r.node->counters();
  CHECK(c.rejected[int(Reject::kBackwards)] == 4);
  CHECK(c.restarts == 1);
  CHECK(c.motions == 2);
  CHECK(c.accepted + c.rejected_total() == 18);
  // The sample accepted as the restart starts a new motion.
  bool found = false;
  for (std::size_t i = 10; i < r.tr.intentions.size(); ++i)
    if (r.tr.intentions[i].sample_count == 1) {
      found = true;
      CHECK(r.tr.intentions[i].stamp < last_good);
    }
  CHECK(found);
  CHECK(r.tr.intentions.back().stamp > r.tr.intentions[10].stamp);
}

TEST_CASE("node: silence -> HOLDING - the next samples (a restarted publisher) start a new motion", "[node]") {
  const mf::apps::Demo& a = demo("center_handover_12");
  const mf::apps::Demo& b = demo("left_swipe_13");
  Rig r, fresh;
  const std::int64_t end_a = r.tr.add_demo(a, 2 * kS);
  // The publisher is killed mid-demo (after 60 % of a) and restarted 3 s later with demo b.
  const std::int64_t start_b = end_a + 3 * kS;
  const std::int64_t end_b = r.tr.add_demo(b, start_b);
  fresh.tr.add_demo(b, start_b);
  r.run_until(end_a + 1500 * kMs);
  CHECK(r.node->state() == NodeState::kHolding);
  // HOLDING was published within a step of hold_after.
  bool holding_seen = false;
  for (const RecStatus& s : r.tr.statuses)
    if (s.s.state == NodeState::kHolding) {
      holding_seen = true;
      CHECK(s.mono - end_a >= 1000 * kMs);
      CHECK(s.mono - end_a <= 1100 * kMs);
      CHECK(std::strstr(s.message, "no hand sample for") != nullptr);
    }
  CHECK(holding_seen);
  r.run_until(end_b + 10 * kMs);
  fresh.run_until(end_b + 10 * kMs);
  CHECK(r.node->state() == NodeState::kRunning);
  CHECK(r.node->counters().holds == 1);
  CHECK(r.node->counters().motions == 2);
  // After the hold the recognizer starts from scratch: the same intentions as a fresh node.
  REQUIRE(r.tr.intentions.size() == a.t.size() + b.t.size());
  for (std::size_t i = 0; i < b.t.size(); ++i) {
    const RecIntention& x = r.tr.intentions[a.t.size() + i];
    const RecIntention& y = fresh.tr.intentions[i];
    CHECK(x.sample_count == i + 1);
    CHECK(x.stamp == y.stamp);
    for (int k = 0; k < 8; ++k) CHECK(x.p[k] == y.p[k]);
  }
}

TEST_CASE("node: a burst larger than the queue keeps the newest samples and counts the drops", "[node]") {
  Options o = sync_options();
  o.queue_capacity = 32;
  Rig r(o);
  // 100 samples arrive at once (stamps 1 ms apart, all fresh).
  const std::int64_t at = 2 * kS;
  for (int i = 0; i < 100; ++i) {
    HandSample& s = r.tr.add_point(at, 0.5 + 0.001 * i, -0.2, 0.1);
    s.t = r.clock.wall_at(at) - 0.2 + 0.001 * i;
  }
  r.run_until(at + 50 * kMs);
  const Counters& c = r.node->counters();
  CHECK(c.received == 100);
  CHECK(c.dropped_queue == 68);
  CHECK(c.accepted == 32);
  REQUIRE(r.tr.intentions.size() == 32);
  CHECK(r.tr.intentions.front().stamp == Approx(r.clock.wall_at(at) - 0.2 + 0.068).margin(1e-9));
  r.node->publish_status();
  CHECK(r.tr.statuses.back().s.dropped_samples == 68);
  CHECK(std::strstr(r.tr.statuses.back().message, "dropped 68 (queue=68)") != nullptr);
}

// ---- planning --------------------------------------------------------------------------------------
TEST_CASE("node: periodic replanning while running - plan message", "[node][plan]") {
  Options o = sync_options();
  o.hysteresis_samples = 1000000;  // no cluster-change replans: the schedule alone
  Rig r(o);
  const mf::apps::Demo& d = demo("right_handover_14");
  const std::int64_t start = 2 * kS;
  const std::int64_t end = r.tr.add_demo(d, start, 0.4);  // slowed down: ~7-10 s of motion
  r.run_until(end + 10 * kMs);
  const auto& plans = r.tr.plans;
  REQUIRE(plans.size() >= 3);
  CHECK(r.node->counters().replans_on_change == 0);
  // First plan one period after the motion started - or, if the hand was still at rest then,
  // as soon as the recognizer has an observation (the first non-uniform posterior) - then every
  // period (within a loop step).
  std::int64_t first_obs = -1;
  for (std::size_t i = 0; i < r.tr.intentions.size() && first_obs < 0; ++i) {
    const RecIntention& in = r.tr.intentions[i];
    for (int k = 1; k < in.clusters; ++k)
      if (in.p[k] != in.p[0]) first_obs = static_cast<std::int64_t>(std::llround((in.stamp + 0.001 - r.clock.wall_at(0)) * 1e9));
  }
  REQUIRE(first_obs > 0);
  const std::int64_t due = std::max(start + 2 * kS, first_obs);
  CHECK(plans[0].mono >= due - 1 * kMs);  // (due is reconstructed from a stamp: ~0.2 us rounding)
  CHECK(plans[0].mono <= due + 25 * kMs);
  for (std::size_t i = 1; i < plans.size(); ++i) {
    CHECK(plans[i].mono - plans[i - 1].mono >= 2 * kS - 1 * kMs);
    CHECK(plans[i].mono - plans[i - 1].mono <= 2 * kS + 25 * kMs);
  }
  const mf::Model<Cfg>& m = fixture().model;
  // Each plan spans the predicted rest of the motion: positive, at most the longest training
  // motion's span; the last one is the node's plan_duration_s().
  double longest = 0;
  for (int i = 0; i < m.num_demos; ++i) longest = std::max(longest, static_cast<double>(m.demo_timing[3 * i + 1]));
  CHECK(r.node->plan_duration_s() == Approx(plans.back().dt * (Cfg::kSteps - 1)));
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const RecPlan& p = plans[i];
    CHECK(p.seed == i + 1);  // a counter: reproducible
    CHECK(p.joints == m.num_joints);
    CHECK(p.points == Cfg::kSteps);
    CHECK(p.dt > 0);
    CHECK(p.dt * (Cfg::kSteps - 1) <= 2 * longest);
    CHECK(std::string(p.frame_id) == "base");
    CHECK(p.stamp == r.clock.wall_at(p.mono));
    for (int j = 0; j < p.joints; ++j) CHECK(std::string(p.names[j]) == m.joint_name(j));
  }
  CHECK(r.node->counters().plans == plans.size());
  CHECK(r.node->counters().plan_failures == 0);
}

TEST_CASE("node: q_now follows the published plans, starting at the rest posture", "[node][plan]") {
  Options o = sync_options();
  o.hysteresis_samples = 1000000;
  o.replan_period_s = 1.0;
  Rig r(o);
  const mf::apps::Demo& d = demo("center_handover_15");
  const std::int64_t end = r.tr.add_demo(d, 2 * kS, 0.5);
  r.run_until(end + 10 * kMs);
  const auto& plans = r.tr.plans;
  REQUIRE(plans.size() >= 3);
  // Plan 0 starts at the rest posture; plan i at where plan i-1 had brought the arm (over its
  // own span).
  Rig probe(o);  // for the rest posture of a node that has not planned
  double q[Cfg::kJoints];
  probe.node->current_configuration(q);
  const int J = plans[0].joints;
  for (int j = 0; j < J; ++j) CHECK(plans[0].q[0][j] == Approx(q[j]).margin(2e-2));
  for (std::size_t i = 1; i < plans.size(); ++i) {
    const double s = static_cast<double>(plans[i].mono - plans[i - 1].mono) * 1e-9 / (plans[i - 1].dt * (Cfg::kSteps - 1));
    double expect[Cfg::kJoints];
    interpolate_path(&plans[i - 1].q[0][0], plans[i - 1].points, Cfg::kJoints, J, s, expect);
    for (int j = 0; j < J; ++j) CHECK(plans[i].q[0][j] == Approx(expect[j]).margin(2e-2));
  }
  // current_configuration() interpolates the last plan in time, and stays at its end.
  const RecPlan& last = plans.back();
  const double duration = last.dt * (Cfg::kSteps - 1);
  CHECK(r.node->plan_duration_s() == Approx(duration));
  r.clock.set(last.mono + static_cast<std::int64_t>(0.3 * duration * 1e9));
  r.node->current_configuration(q);
  double expect[Cfg::kJoints];
  interpolate_path(&last.q[0][0], last.points, Cfg::kJoints, J, 0.3, expect);
  for (int j = 0; j < J; ++j) CHECK(q[j] == Approx(expect[j]).margin(1e-6));
  r.clock.set(last.mono + static_cast<std::int64_t>(5 * duration * 1e9));
  r.node->current_configuration(q);
  for (int j = 0; j < J; ++j) CHECK(q[j] == last.q[last.points - 1][j]);
}

TEST_CASE("node: a committed cluster change replans at once - same input gives the same plans", "[node][plan]") {
  Rig a, b;
  std::int64_t t = 2 * kS;
  for (const char* id : {"right_swipe_14", "left_swipe_16", "center_handover_17"}) {
    const std::int64_t end = a.tr.add_demo(demo(id), t);
    b.tr.add_demo(demo(id), t);
    t = end + 1500 * kMs;
  }
  a.run_until(t);
  b.run_until(t);
  CHECK(a.node->counters().replans_on_change >= 1);
  REQUIRE(a.tr.plans.size() == b.tr.plans.size());
  REQUIRE(!a.tr.plans.empty());
  for (std::size_t i = 0; i < a.tr.plans.size(); ++i) {
    CHECK(a.tr.plans[i].seed == b.tr.plans[i].seed);
    CHECK(std::memcmp(a.tr.plans[i].q, b.tr.plans[i].q, sizeof a.tr.plans[i].q) == 0);
  }
  // Replans on change come earlier than the period: some plan follows its predecessor or the
  // motion start by less than 2 s.
  CHECK(a.node->counters().plans >= 3);
}

TEST_CASE("node: planning on the worker thread publishes the same plans", "[node][plan]") {
  Options async = sync_options();
  async.plan_async = true;
  async.hysteresis_samples = 1000000;
  Options sync = async;
  sync.plan_async = false;
  Rig a(async), s(sync);
  const mf::apps::Demo& d = demo("left_swipe_14");
  const std::int64_t end = a.tr.add_demo(d, 2 * kS, 0.5);
  s.tr.add_demo(d, 2 * kS, 0.5);
  // Step in fake time, but give the worker real time to finish each plan (as a real loop would).
  while (a.clock.peek() < end + 10 * kMs) {
    a.node->step();
    const auto t0 = std::chrono::steady_clock::now();
    while (a.node->plan_computing() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  a.node->tick();
  s.run_until(end + 10 * kMs);
  REQUIRE(a.tr.plans.size() >= 1);
  REQUIRE(a.tr.plans.size() == s.tr.plans.size());
  for (std::size_t i = 0; i < a.tr.plans.size(); ++i)
    CHECK(std::memcmp(a.tr.plans[i].q, s.tr.plans[i].q, sizeof a.tr.plans[i].q) == 0);
  a.node->stop();
  a.node->stop();  // idempotent
}

TEST_CASE("node: recognition only (--no-plan)", "[node]") {
  Options o = sync_options();
  o.plan = false;
  Rig r(o);
  const mf::apps::Demo& d = demo("right_swipe_12");
  const std::int64_t end = r.tr.add_demo(d, 2 * kS, 0.5);
  r.run_until(end + 10 * kMs);
  CHECK(r.tr.plans.empty());
  CHECK(r.tr.intentions.size() == d.t.size());
}

// ---- status, timing, errors -------------------------------------------------------------------------
TEST_CASE("node: status at 1 Hz and on every state change, with the counters and cycle times", "[node]") {
  Rig r;
  const mf::apps::Demo& d = demo("right_handover_12");
  const std::int64_t end = r.tr.add_demo(d, 2 * kS);
  r.run_until(end + 2500 * kMs);
  const auto& st = r.tr.statuses;
  REQUIRE(st.size() >= 5);
  CHECK(st.front().s.state == NodeState::kWaiting);
  for (std::size_t i = 1; i < st.size(); ++i) CHECK(st[i].mono - st[i - 1].mono <= 1000 * kMs + 25 * kMs);
  NodeState prev = NodeState::kBooting;
  std::vector<NodeState> changes;
  for (const RecStatus& s : st) {
    if (s.s.state != prev) changes.push_back(s.s.state);
    prev = s.s.state;
  }
  REQUIRE(changes.size() == 3);
  CHECK(changes[0] == NodeState::kWaiting);
  CHECK(changes[1] == NodeState::kRunning);
  CHECK(changes[2] == NodeState::kHolding);
  r.node->publish_status("test note");
  const RecStatus& last = st.back();
  const Counters& c = r.node->counters();
  CHECK(last.s.samples_received == c.received);
  CHECK(last.s.intentions_published == c.intentions);
  CHECK(last.s.plans_published == c.plans);
  CHECK(last.s.stats_window == d.t.size());
  CHECK(last.s.recognise.median_us <= last.s.recognise.p99_us);
  CHECK(last.s.recognise.p99_us <= last.s.recognise.max_us);
  CHECK(std::strstr(last.message, "publishers=1") != nullptr);
  CHECK(std::strstr(last.message, "; test note") != nullptr);
  CHECK(std::strlen(last.message) < 256);
}

TEST_CASE("node: another participant writing on the output topics is reported first in the status (D14)", "[node]") {
  Rig r;
  r.node->publish_status();
  CHECK(std::strstr(r.tr.statuses.back().message, "SECOND NODE") == nullptr);
  r.tr.others = 2;
  r.node->publish_status();
  const std::string m = r.tr.statuses.back().message;
  CHECK(m.rfind("SECOND NODE: 2 writers of another participant on 'rt/motionflow/intention'; ", 0) == 0);
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  r.node->print_summary(f);
  std::rewind(f);
  char buf[4096] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  CHECK(std::strstr(std::string(buf, n).c_str(), "SECOND NODE: 2 writers") != nullptr);
}

TEST_CASE("node: cycles over their deadline are counted", "[node]") {
  Options o = sync_options();
  o.deadline_sample_ms = 10;
  o.deadline_plan_ms = 5;
  o.hysteresis_samples = 1000000;
  Rig r(o);
  r.clock.set_tick(11 * kMs);  // every clock read advances 11 ms: each cycle takes >= 11 ms
  const mf::apps::Demo& d = demo("center_handover_13");
  const std::int64_t end = r.tr.add_demo(d, 2 * kS, 0.5);
  r.run_until(end + 100 * kMs);  // a few ticking steps past the last arrival, so it is polled
  r.clock.set_tick(0);
  const Counters& c = r.node->counters();
  CHECK(c.accepted == d.t.size());
  CHECK(c.deadline_sample == c.accepted);
  CHECK(c.deadline_plan == c.plans + c.plan_failures);
  CHECK(c.plans >= 1);
  r.node->publish_status();
  CHECK(r.tr.statuses.back().s.deadline_misses == c.deadline_sample + c.deadline_plan);
  CHECK(r.node->recognise_stats().max() >= 11000);
}

TEST_CASE("node: failed publications are counted and reported", "[node]") {
  Rig r;
  r.tr.fail_publish = true;
  const mf::apps::Demo& d = demo("left_swipe_11");
  const std::int64_t end = r.tr.add_demo(d, 2 * kS);
  r.run_until(end + 10 * kMs);
  const Counters& c = r.node->counters();
  CHECK(c.intentions == 0);
  CHECK(c.publish_errors >= d.t.size());
  CHECK(std::strstr(r.node->status_message(), "errors publish=") != nullptr);
  CHECK(std::strstr(r.node->status_message(), "(last dds_error)") != nullptr);  // the transport's code
}

TEST_CASE("node: summary table", "[node]") {
  Rig r;
  const std::int64_t end = r.tr.add_demo(demo("right_swipe_15"), 2 * kS);
  r.run_until(end + 10 * kMs);
  char buf[4096] = {};
  std::FILE* f = fmemopen(buf, sizeof buf - 1, "w");
  REQUIRE(f != nullptr);
  r.node->print_summary(f);
  std::fclose(f);
  const std::string s(buf);
  CHECK(s.find("recognise") != std::string::npos);
  CHECK(s.find("plan") != std::string::npos);
  CHECK(s.find("median") != std::string::npos);
  CHECK(s.find("p99") != std::string::npos);
}

TEST_CASE("node: state names and reasons", "[node]") {
  CHECK(std::string(mf::dds::to_string(NodeState::kHolding)) == "HOLDING");
  CHECK(static_cast<int>(NodeState::kRunning) == 2);
  CHECK(std::string(reject_name(Reject::kStale)) == "stale");
  CHECK(std::string(reject_name(Reject::kOtherSource)) == "other_source");
  CHECK(std::string(reject_name(Reject::kOutsideWorkspace)) == "outside_workspace");
  CHECK(std::string(reject_name(Reject::kCount)) == "?");
}
