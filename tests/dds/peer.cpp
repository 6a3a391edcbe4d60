// mf_dds_test_peer: the other process of the DDS tests (test_dds_wire spawns it).
//
// Every mode forces the loopback configuration for its domain, prints "ready" once its
// endpoints are matched, "done" when finished, and ends by itself (bounded in time).
//
//   echo <domain> <hand|plan|intention|status> <timeout_ms>
//       Republishes each sample of rt/test/<type>/ping on rt/test/<type>/pong (reliable, keep
//       last 64) until a sample with header.stamp.sec == -1 or timeout_ms without data.
//   publish-hand <domain> <topic> <best_effort|reliable> <count> <first_seq> <period_us> [linger_ms [settle_ms]]
//       Once matched, waits settle_ms (default 0), publishes count PointStamped samples with
//       header.stamp.sec = first_seq, first_seq+1, ..., says "done", then keeps its writer
//       linger_ms (default 0) before it ends. (Discovery is not symmetric: samples written before
//       the reader's side has matched this writer are not delivered, and samples still on their
//       way when a writer is deleted may be discarded; settle and linger keep a count exact.)
//   publish-hand-now ...: the same, stamped with CLOCK_REALTIME when written (fresh samples).
//   publish-plans <domain> <topic> <count>
//       Publishes count 7x50 JointTrajectory messages back to back (reliable, keep last 64),
//       header.stamp.sec = 0..count-1, then waits for the acknowledgements.
//   publish-status <domain> <topic> <linger_ms>
//       Publishes three NodeStatus messages (latched QoS), prints "written", lingers.
//   flood-hand <domain> <topic> <count> <period_us>
//       Creates a best-effort hand writer, prints "ready" without waiting for a match, writes
//       count samples (point.x = kFloodMarker, y = index), prints "matched <n>" (readers matched
//       at the end) and "done". For the security tests: a refused writer never matches.
// Before the mode, `--security DIR` makes the participant with the secure profile in DIR
// (mf::dds::tool_config: loopback plus DIR's security files); "refused: <why>" and exit 3 when
// the writer cannot be created (e.g. its permissions do not allow the topic).
//   publish-bad-plans <domain> <topic>
//       Publishes JointTrajectory messages that are valid CDR but break motionflow's bounds or
//       rules (300 joints, 100-char names, wrong per-point lengths, NaN), then a good one
//       (header.stamp.sec = 99), reliable keep last 64; waits for the acknowledgements.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

#include "motionflow/dds/dds.hpp"

namespace mfd = mf::dds;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000LL;

void say(const char* what) {
  std::printf("%s\n", what);
  std::fflush(stdout);
}

int fail(const char* where, const mfd::Result& r) {
  std::fprintf(stderr, "mf_dds_test_peer: %s: %s\n", where, r.message());
  return 1;
}

template <typename T>
int echo(const mfd::Participant& p, const std::string& type, std::int64_t timeout_ns) {
  const std::string ping = "rt/test/" + type + "/ping", pong = "rt/test/" + type + "/pong";
  mfd::Reader<T> in(p, ping.c_str(), mfd::QosProfile::reliable_latest(64), 64);
  mfd::Writer<T> out(p, pong.c_str(), mfd::QosProfile::reliable_latest(64));
  if (!in) return fail("echo reader", in.status());
  if (!out) return fail("echo writer", out.status());
  if (mfd::Result r = out.wait_for_readers(1, 10 * kSecond); !r) return fail("echo match", r);
  if (mfd::Result r = in.wait_for_writers(1, 10 * kSecond); !r) return fail("echo match", r);
  say("ready");
  for (;;) {
    if (mfd::Result r = in.wait(timeout_ns); !r) return fail("echo wait", r);
    if (mfd::Result r = in.take(); !r) return fail("echo take", r);
    for (std::size_t i = 0; i < in.count(); ++i) {
      if (in[i].header_.stamp_.sec_ == -1) {
        (void)out.wait_for_acks(5 * kSecond);
        say("done");
        return 0;
      }
      if (mfd::Result r = out.write(in[i]); !r) return fail("echo write", r);
    }
  }
}

int publish_hand(const mfd::Participant& p, const char* topic, const std::string& qos, int count, int first,
                 int period_us, int linger_ms, int settle_ms, bool stamp_now = false) {
  const mfd::QosProfile q = qos == "reliable" ? mfd::QosProfile::reliable_latest(64) : mfd::QosProfile::sensor_data();
  mfd::Writer<mfd::msg::PointStamped> w(p, topic, q);
  if (!w) return fail("publish-hand writer", w.status());
  if (mfd::Result r = w.wait_for_readers(1, 10 * kSecond); !r) return fail("publish-hand match", r);
  say("ready");
  if (settle_ms > 0) usleep(static_cast<useconds_t>(settle_ms) * 1000u);
  mfd::PointStampedBuffer b;
  for (int i = 0; i < count; ++i) {
    const int seq = first + i;
    timespec ts{};
    if (stamp_now) clock_gettime(CLOCK_REALTIME, &ts);
    const double stamp = stamp_now ? static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec) : seq + 0.25;
    if (mfd::Result r = b.fill(stamp, 0.001 * seq, -0.5, 1.25, "hand_frame"); !r) return fail("fill", r);
    if (mfd::Result r = w.write(b.msg()); !r) return fail("publish-hand write", r);
    if (period_us > 0) usleep(static_cast<useconds_t>(period_us));
  }
  if (qos == "reliable")
    if (mfd::Result r = w.wait_for_acks(10 * kSecond); !r) return fail("publish-hand acks", r);
  say("done");
  if (linger_ms > 0) usleep(static_cast<useconds_t>(linger_ms) * 1000u);
  return 0;
}

int flood_hand(const mfd::Participant& p, const char* topic, int count, int period_us) {
  mfd::Writer<mfd::msg::PointStamped> w(p, topic, mfd::QosProfile::sensor_data());
  if (!w) {
    std::printf("refused: %s\n", w.status().message());
    std::fflush(stdout);
    return 3;
  }
  say("ready");
  mfd::PointStampedBuffer b;
  for (int i = 0; i < count; ++i) {
    // kFloodMarker: 8 distinctive bytes that the wire test looks for in the captured packets.
    if (mfd::Result r = b.fill(i + 0.25, 31415.926535897932, i, 1.25, "hand_frame"); !r) return fail("fill", r);
    if (mfd::Result r = w.write(b.msg()); !r) return fail("flood-hand write", r);
    if (period_us > 0) usleep(static_cast<useconds_t>(period_us));
  }
  std::printf("matched %u\n", w.matched_readers());
  say("done");
  return 0;
}

int publish_plans(const mfd::Participant& p, const char* topic, int count) {
  mfd::Writer<mfd::msg::JointTrajectory> w(p, topic, mfd::QosProfile::reliable_latest(64));
  if (!w) return fail("publish-plans writer", w.status());
  if (mfd::Result r = w.wait_for_readers(1, 10 * kSecond); !r) return fail("publish-plans match", r);
  say("ready");
  constexpr int J = 7, T = 50;
  const char* names[J] = {"j0", "j1", "j2", "j3", "j4", "j5", "j6"};
  static double pos[J * T];
  auto b = std::make_unique<mfd::JointTrajectoryBuffer>();
  for (int i = 0; i < count; ++i) {
    for (int k = 0; k < J * T; ++k) pos[k] = i + 0.001 * k;
    mfd::PlanView v;
    v.joints = J;
    v.points = T;
    v.joint_names = names;
    v.positions = pos;
    v.dt_s = 0.02;
    if (mfd::Result r = b->fill(i, "base", v); !r) return fail("plan fill", r);
    if (mfd::Result r = w.write(b->msg()); !r) return fail("publish-plans write", r);
  }
  if (mfd::Result r = w.wait_for_acks(10 * kSecond); !r) return fail("publish-plans acks", r);
  say("done");
  return 0;
}

int publish_status(const mfd::Participant& p, const char* topic, int linger_ms) {
  mfd::Writer<mfd::msg::NodeStatus> w(p, topic, mfd::status_qos());
  if (!w) return fail("publish-status writer", w.status());
  mfd::NodeStatusBuffer b;
  const mfd::NodeState states[3] = {mfd::NodeState::kBooting, mfd::NodeState::kWaiting, mfd::NodeState::kRunning};
  for (int i = 0; i < 3; ++i) {
    mfd::NodeStatusView v;
    v.stamp_s = 100 + i;
    v.state = states[i];
    v.model_id = "peer-model";
    v.samples_received = static_cast<std::uint64_t>(1000 * i);
    v.message = i == 2 ? "running since 102 s" : "starting";
    if (mfd::Result r = b.fill(v); !r) return fail("status fill", r);
    if (mfd::Result r = w.write(b.msg()); !r) return fail("publish-status write", r);
  }
  say("written");
  usleep(static_cast<useconds_t>(linger_ms) * 1000u);
  say("done");
  return 0;
}

int publish_bad_plans(const mfd::Participant& p, const char* topic) {
  mfd::Writer<mfd::msg::JointTrajectory> w(p, topic, mfd::QosProfile::reliable_latest(64));
  if (!w) return fail("publish-bad-plans writer", w.status());
  if (mfd::Result r = w.wait_for_readers(1, 10 * kSecond); !r) return fail("publish-bad-plans match", r);
  say("ready");
  // Built by hand with the writer-side trick (_release = false, our arrays).
  static char long_name[101];
  std::memset(long_name, 'n', 100);
  static char* names[300];
  for (char*& n : names) n = long_name;
  static double vals[300];
  for (int i = 0; i < 300; ++i) vals[i] = 0.5 * i;
  char frame[] = "base";
  mfd::msg::JointTrajectoryPoint pt{};
  mfd::msg::JointTrajectory m{};
  m.header_.frame_id_ = frame;
  // 1: 300 joints with 100-character names, one point with 300 positions.
  m.header_.stamp_.sec_ = 1;
  m.joint_names_ = {300, 300, names, false};
  pt.positions_ = {300, 300, vals, false};
  m.points_ = {1, 1, &pt, false};
  if (mfd::Result r = w.write(m); !r) return fail("write 1", r);
  // 2: 3 short-named joints, a point with 2 positions.
  static char n3[] = "j";
  static char* names3[3] = {n3, n3, n3};
  m.header_.stamp_.sec_ = 2;
  m.joint_names_ = {3, 3, names3, false};
  pt.positions_ = {2, 2, vals, false};
  if (mfd::Result r = w.write(m); !r) return fail("write 2", r);
  // 3: NaN position.
  static double nan_vals[3] = {0.0, std::nan(""), 1.0};
  m.header_.stamp_.sec_ = 3;
  pt.positions_ = {3, 3, nan_vals, false};
  if (mfd::Result r = w.write(m); !r) return fail("write 3", r);
  // 4: nanosec out of range in the header.
  m.header_.stamp_.sec_ = 4;
  m.header_.stamp_.nanosec_ = 2000000000u;
  pt.positions_ = {3, 3, vals, false};
  if (mfd::Result r = w.write(m); !r) return fail("write 4", r);
  // 99: a good one.
  m.header_.stamp_.sec_ = 99;
  m.header_.stamp_.nanosec_ = 0;
  if (mfd::Result r = w.write(m); !r) return fail("write 99", r);
  if (mfd::Result r = w.wait_for_acks(10 * kSecond); !r) return fail("publish-bad-plans acks", r);
  say("done");
  return 0;
}

int usage() {
  std::fprintf(stderr, "mf_dds_test_peer: bad arguments (see peer.cpp)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const char* security = nullptr;
  if (argc >= 3 && std::strcmp(argv[1], "--security") == 0) {
    security = argv[2];
    argc -= 2;
    argv += 2;
  }
  if (argc < 3) return usage();
  const std::string mode = argv[1];
  const int domain = std::atoi(argv[2]);
  // Loopback only, whatever the environment said.
  if (mfd::Result r = mfd::set_loopback_env(domain); !r) return fail("set_loopback_env", r);
  std::string config = mfd::loopback_config(domain);
  if (security != nullptr)
    if (mfd::Result r = mfd::tool_config(domain, true, security, &config); !r) return fail("security", r);
  mfd::Participant p(domain, config.c_str());
  if (!p) return fail("participant", p.status());

  if (mode == "echo" && argc == 5) {
    const std::string type = argv[3];
    const std::int64_t timeout_ns = std::atoll(argv[4]) * 1'000'000LL;
    if (type == "hand") return echo<mfd::msg::PointStamped>(p, type, timeout_ns);
    if (type == "plan") return echo<mfd::msg::JointTrajectory>(p, type, timeout_ns);
    if (type == "intention") return echo<mfd::msg::Intention>(p, type, timeout_ns);
    if (type == "status") return echo<mfd::msg::NodeStatus>(p, type, timeout_ns);
    return usage();
  }
  if ((mode == "publish-hand" || mode == "publish-hand-now") && argc >= 8 && argc <= 10)
    return publish_hand(p, argv[3], argv[4], std::atoi(argv[5]), std::atoi(argv[6]), std::atoi(argv[7]),
                        argc >= 9 ? std::atoi(argv[8]) : 0, argc == 10 ? std::atoi(argv[9]) : 0, mode == "publish-hand-now");
  if (mode == "flood-hand" && argc == 6) return flood_hand(p, argv[3], std::atoi(argv[4]), std::atoi(argv[5]));
  if (mode == "publish-plans" && argc == 5) return publish_plans(p, argv[3], std::atoi(argv[4]));
  if (mode == "publish-status" && argc == 5) return publish_status(p, argv[3], std::atoi(argv[4]));
  if (mode == "publish-bad-plans" && argc == 4) return publish_bad_plans(p, argv[3]);
  return usage();
}
