// DDS over the wire: a second process (mf_dds_test_peer) on 127.0.0.1, so every sample goes
// through Cyclone's serialisation, UDP on loopback, and deserialisation - twice for the echo
// round trips (the peer deserialises, re-serialises and sends back).
//
// Domain ids 121..139 (one per test case); loopback configuration forced everywhere.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "motionflow/dds/dds.hpp"
#include "motionflow/port/socket_drops.hpp"

namespace mfd = mf::dds;
using mfd::msg::Intention;
using mfd::msg::JointTrajectory;
using mfd::msg::NodeStatus;
using mfd::msg::PointStamped;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000LL;

// ---- the peer process -------------------------------------------------------------------------
class Peer : public mf::test::ChildProcess {
 public:
  explicit Peer(const std::vector<std::string>& args) : ChildProcess(MF_DDS_TEST_PEER, args) {}
};

// Loopback only for this process (and every child it spawns) and the participant.
mfd::Participant loopback_participant(int domain) {
  REQUIRE(mfd::set_loopback_env(domain));
  const std::string cfg = mfd::loopback_config(domain);
  mfd::Participant p(domain, cfg.c_str());
  INFO(p.status().message());
  REQUIRE(p.valid());
  return p;
}

// ---- echo round trips ------------------------------------------------------------------------
// An empty message: strings point at "" (Cyclone needs non-null strings to write).
char g_empty[] = "";
void fill_empty(PointStamped& m) { m.header_.frame_id_ = g_empty; }
void fill_empty(JointTrajectory& m) { m.header_.frame_id_ = g_empty; }
void fill_empty(Intention& m) {
  m.header_.frame_id_ = g_empty;
  m.model_id_ = g_empty;
}
void fill_empty(NodeStatus& m) {
  m.header_.frame_id_ = g_empty;
  m.model_id_ = g_empty;
  m.message_ = g_empty;
}

template <typename T>
class Echo {
 public:
  Echo(const mfd::Participant& p, int domain, const std::string& type)
      : peer_({"echo", std::to_string(domain), type, "10000"}),
        w_(p, ("rt/test/" + type + "/ping").c_str(), mfd::QosProfile::reliable_latest(64)),
        r_(p, ("rt/test/" + type + "/pong").c_str(), mfd::QosProfile::reliable_latest(64), 64) {
    REQUIRE(peer_.started());
    INFO(w_.status().message() << " / " << r_.status().message());
    REQUIRE(w_.valid());
    REQUIRE(r_.valid());
    REQUIRE(w_.wait_for_readers(1, 10 * kSecond));
    REQUIRE(r_.wait_for_writers(1, 10 * kSecond));
    REQUIRE(peer_.wait_line("ready", 10000));
  }

  /// Sends m to the peer and returns what came back.
  const T& roundtrip(const T& m) {
    mfd::Result wr = w_.write(m);
    INFO(wr.message());
    REQUIRE(wr);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (;;) {
      REQUIRE(std::chrono::steady_clock::now() < deadline);
      mfd::Result r = r_.wait(kSecond);
      if (r.code() == mfd::Errc::kTimeout) continue;
      INFO(r.message());
      REQUIRE(r);
      REQUIRE(r_.take());
      if (r_.count() > 0) break;
    }
    REQUIRE(r_.count() == 1);
    return r_[0];
  }

  ~Echo() {
    // Stop marker: an empty message with header.stamp.sec = -1.
    T stop{};
    fill_empty(stop);
    stop.header_.stamp_.sec_ = -1;
    (void)w_.write(stop);
    CHECK(peer_.wait_line("done", 10000));
    CHECK(peer_.wait_exit(10000) == 0);
  }

 private:
  Peer peer_;
  mfd::Writer<T> w_;
  mfd::Reader<T> r_;
};

std::string repeat_char(char c, std::size_t n) { return std::string(n, c); }

void check_header(const mfd::msg::Header& a, const mfd::msg::Header& b) {
  CHECK(a.stamp_.sec_ == b.stamp_.sec_);
  CHECK(a.stamp_.nanosec_ == b.stamp_.nanosec_);
  REQUIRE(a.frame_id_ != nullptr);
  CHECK(std::string(a.frame_id_) == std::string(b.frame_id_));
}

void check_seq(const dds_sequence_double& a, const dds_sequence_double& b) {
  REQUIRE(a._length == b._length);
  for (std::uint32_t i = 0; i < a._length; ++i) CHECK(std::memcmp(&a._buffer[i], &b._buffer[i], sizeof(double)) == 0);
}

void check_equal(const JointTrajectory& got, const JointTrajectory& want) {
  check_header(got.header_, want.header_);
  REQUIRE(got.joint_names_._length == want.joint_names_._length);
  for (std::uint32_t j = 0; j < want.joint_names_._length; ++j)
    CHECK(std::string(got.joint_names_._buffer[j]) == std::string(want.joint_names_._buffer[j]));
  REQUIRE(got.points_._length == want.points_._length);
  for (std::uint32_t p = 0; p < want.points_._length; ++p) {
    const auto& a = got.points_._buffer[p];
    const auto& b = want.points_._buffer[p];
    check_seq(a.positions_, b.positions_);
    check_seq(a.velocities_, b.velocities_);
    check_seq(a.accelerations_, b.accelerations_);
    check_seq(a.effort_, b.effort_);
    CHECK(a.time_from_start_.sec_ == b.time_from_start_.sec_);
    CHECK(a.time_from_start_.nanosec_ == b.time_from_start_.nanosec_);
  }
}

void check_equal(const Intention& got, const Intention& want) {
  check_header(got.header_, want.header_);
  CHECK(std::string(got.model_id_) == std::string(want.model_id_));
  CHECK(got.sequence_number_ == want.sequence_number_);
  CHECK(got.sample_count_ == want.sample_count_);
  check_seq(got.probabilities_, want.probabilities_);
  CHECK(got.most_likely_ == want.most_likely_);
  CHECK(got.confidence_ == want.confidence_);
  CHECK(got.goal_valid_ == want.goal_valid_);
  CHECK(got.goal_.x_ == want.goal_.x_);
  CHECK(got.goal_.y_ == want.goal_.y_);
  CHECK(got.goal_.z_ == want.goal_.z_);
}

void check_equal(const NodeStatus& got, const NodeStatus& want) {
  check_header(got.header_, want.header_);
  CHECK(got.state_ == want.state_);
  CHECK(std::string(got.model_id_) == std::string(want.model_id_));
  CHECK(got.samples_received_ == want.samples_received_);
  CHECK(got.rejected_samples_ == want.rejected_samples_);
  CHECK(got.dropped_samples_ == want.dropped_samples_);
  CHECK(got.deadline_misses_ == want.deadline_misses_);
  CHECK(got.intentions_published_ == want.intentions_published_);
  CHECK(got.plans_published_ == want.plans_published_);
  CHECK(got.stats_window_ == want.stats_window_);
  CHECK(got.last_recognise_us_ == want.last_recognise_us_);
  CHECK(got.median_recognise_us_ == want.median_recognise_us_);
  CHECK(got.p99_recognise_us_ == want.p99_recognise_us_);
  CHECK(got.max_recognise_us_ == want.max_recognise_us_);
  CHECK(got.last_plan_us_ == want.last_plan_us_);
  CHECK(got.median_plan_us_ == want.median_plan_us_);
  CHECK(got.p99_plan_us_ == want.p99_plan_us_);
  CHECK(got.max_plan_us_ == want.max_plan_us_);
  CHECK(std::string(got.message_) == std::string(want.message_));
}

}  // namespace

TEST_CASE("wire: PointStamped round trip through a second process", "[dds][wire]") {
  constexpr int kDomain = 121;
  mfd::Participant p = loopback_participant(kDomain);
  Echo<PointStamped> echo(p, kDomain, "hand");
  mfd::PointStampedBuffer b;
  const std::string full_frame = repeat_char('f', mfd::kMaxFrameIdLength);
  struct Case {
    double t, x, y, z;
    std::string frame;
  };
  const Case cases[] = {
      {12.5, 0.1, -0.2, 0.3, "world"},
      {-1.75, 1e300, -0.0, 4.9e-324, ""},  // negative time: sec -2, nanosec 250000000
      {1700000000.123456789, -3.25, 2.5, 1.0 / 3.0, full_frame},
  };
  for (const Case& c : cases) {
    REQUIRE(b.fill(c.t, c.x, c.y, c.z, c.frame.c_str()));
    const PointStamped& got = echo.roundtrip(b.msg());
    check_header(got.header_, b.msg().header_);
    CHECK(std::memcmp(&got.point_, &b.msg().point_, sizeof got.point_) == 0);
    mfd::HandSample s;
    REQUIRE(mfd::to_hand_sample(got, s));
    CHECK(s.t == Approx(c.t).margin(1e-9));
    CHECK(s.x == c.x);
  }
  CHECK(b.msg().header_.stamp_.sec_ == 1700000000);
}

TEST_CASE("wire: JointTrajectory round trip - empty, typical, full capacity, effort", "[dds][wire]") {
  constexpr int kDomain = 122;
  mfd::Participant p = loopback_participant(kDomain);
  Echo<JointTrajectory> echo(p, kDomain, "plan");
  auto b = std::make_unique<mfd::JointTrajectoryBuffer>();

  {  // empty: 0 joints, 0 points
    mfd::PlanView v;
    REQUIRE(b->fill(3.0, "", v));
    const JointTrajectory& got = echo.roundtrip(b->msg());
    check_equal(got, b->msg());
    CHECK(got.joint_names_._length == 0);
    CHECK(got.points_._length == 0);
  }
  {  // the default preset's plan: 7 joints x 50 steps, positions + velocities
    constexpr int J = 7, T = 50;
    const char* names[J] = {"right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"};
    std::vector<double> pos(J * T), vel(J * T);
    for (int k = 0; k < J * T; ++k) {
      pos[static_cast<std::size_t>(k)] = std::sin(0.01 * k);
      vel[static_cast<std::size_t>(k)] = std::cos(0.01 * k);
    }
    mfd::PlanView v;
    v.joints = J;
    v.points = T;
    v.joint_names = names;
    v.positions = pos.data();
    v.velocities = vel.data();
    v.t0_s = 0.0;
    v.dt_s = 0.04;
    REQUIRE(b->fill(12.75, "base", v));
    const JointTrajectory& got = echo.roundtrip(b->msg());
    check_equal(got, b->msg());
    CHECK(got.points_._buffer[49].time_from_start_.sec_ == 1);
    CHECK(got.points_._buffer[49].time_from_start_.nanosec_ == 960000000u);
    CHECK(got.points_._buffer[0].accelerations_._length == 0);
    CHECK(got.points_._buffer[0].effort_._length == 0);
    CHECK(mfd::validate(got));
  }
  {  // full capacity: 16 joints x 256 points, all three arrays, 64-char names (~100 KB, fragmented)
    constexpr int J = mfd::kMaxJoints, T = mfd::kMaxPoints;
    std::vector<std::string> name_store;
    std::vector<const char*> names;
    for (int j = 0; j < J; ++j) {
      std::string s = repeat_char(static_cast<char>('a' + j), mfd::kMaxNameLength);
      name_store.push_back(s);
    }
    for (const std::string& s : name_store) names.push_back(s.c_str());
    std::vector<double> pos(J * T), vel(J * T), acc(J * T), tfs(T);
    for (int k = 0; k < J * T; ++k) {
      pos[static_cast<std::size_t>(k)] = k * 1e-3;
      vel[static_cast<std::size_t>(k)] = -k * 1e-4;
      acc[static_cast<std::size_t>(k)] = k % 7 - 3.0;
    }
    for (int t = 0; t < T; ++t) tfs[static_cast<std::size_t>(t)] = 0.5 + t * 0.01;
    mfd::PlanView v;
    v.joints = J;
    v.points = T;
    v.joint_names = names.data();
    v.positions = pos.data();
    v.velocities = vel.data();
    v.accelerations = acc.data();
    v.time_from_start_s = tfs.data();
    REQUIRE(b->fill(99.0, repeat_char('F', mfd::kMaxFrameIdLength).c_str(), v));
    const JointTrajectory& got = echo.roundtrip(b->msg());
    check_equal(got, b->msg());
    CHECK(got.joint_names_._length == 16);
    CHECK(got.points_._length == 256);
    CHECK(std::strlen(got.joint_names_._buffer[15]) == 64);
    CHECK(mfd::validate(got));
  }
  {  // effort (our buffers never write it): a hand-built message with the writer-side trick
    char n0[] = "a", n1[] = "b";
    char* names[2] = {n0, n1};
    double pos[2] = {1.0, 2.0}, eff[2] = {1.5, -2.5};
    char frame[] = "tool";
    JointTrajectory m{};
    m.header_.stamp_.sec_ = 5;
    m.header_.stamp_.nanosec_ = 999999999u;
    m.header_.frame_id_ = frame;
    m.joint_names_ = {2, 2, names, false};
    mfd::msg::JointTrajectoryPoint pt{};
    pt.positions_ = {2, 2, pos, false};
    pt.effort_ = {2, 2, eff, false};
    pt.time_from_start_ = {-1, 5u};
    m.points_ = {1, 1, &pt, false};
    const JointTrajectory& got = echo.roundtrip(m);
    check_equal(got, m);
    CHECK(got.points_._buffer[0].effort_._buffer[1] == -2.5);
    CHECK(got.points_._buffer[0].time_from_start_.sec_ == -1);
  }
}

TEST_CASE("wire: Intention round trip - no clusters, some, full capacity", "[dds][wire]") {
  constexpr int kDomain = 123;
  mfd::Participant p = loopback_participant(kDomain);
  Echo<Intention> echo(p, kDomain, "intention");
  mfd::IntentionBuffer b;
  {
    mfd::IntentionView v;  // nothing recognised yet
    v.stamp_s = 1.0;
    v.model_id = "";
    REQUIRE(b.fill(v));
    const Intention& got = echo.roundtrip(b.msg());
    check_equal(got, b.msg());
    CHECK(got.most_likely_ == -1);
    CHECK(got.probabilities_._length == 0);
  }
  {
    const double probs[5] = {0.05, 0.1, 0.7, 0.1, 0.05};
    mfd::IntentionView v;
    v.stamp_s = 20.125;
    v.frame_id = "vicon";
    v.model_id = "handover-2024-05";
    v.sequence_number = 4000000000u;
    v.sample_count = 37;
    v.probabilities = probs;
    v.clusters = 5;
    v.most_likely = 2;
    v.confidence = 0.7;
    v.goal_valid = true;
    v.goal[0] = 0.6;
    v.goal[1] = -0.25;
    v.goal[2] = 1.1;
    REQUIRE(b.fill(v));
    const Intention& got = echo.roundtrip(b.msg());
    check_equal(got, b.msg());
    CHECK(mfd::validate(got));
  }
  {
    double probs[mfd::kMaxClusters];
    for (int k = 0; k < mfd::kMaxClusters; ++k) probs[k] = 1.0 / mfd::kMaxClusters;
    mfd::IntentionView v;
    v.stamp_s = 21.0;
    const std::string model = repeat_char('m', mfd::kMaxModelIdLength);
    v.model_id = model.c_str();
    v.probabilities = probs;
    v.clusters = mfd::kMaxClusters;
    v.most_likely = 63;
    v.confidence = probs[63];
    REQUIRE(b.fill(v));
    const Intention& got = echo.roundtrip(b.msg());
    check_equal(got, b.msg());
    CHECK(got.probabilities_._length == 64);
  }
}

TEST_CASE("wire: NodeStatus round trip - every state, extreme counters, long message", "[dds][wire]") {
  constexpr int kDomain = 124;
  mfd::Participant p = loopback_participant(kDomain);
  Echo<NodeStatus> echo(p, kDomain, "status");
  mfd::NodeStatusBuffer b;
  const mfd::NodeState states[] = {mfd::NodeState::kBooting, mfd::NodeState::kWaiting, mfd::NodeState::kRunning,
                                   mfd::NodeState::kHolding, mfd::NodeState::kFault};
  const std::string long_msg = repeat_char('x', mfd::kMaxMessageLength);
  int i = 0;
  for (mfd::NodeState s : states) {
    mfd::NodeStatusView v;
    v.stamp_s = 500 + i;
    v.frame_id = i % 2 ? "" : "base";
    v.state = s;
    v.model_id = "model-a";
    v.samples_received = std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(i);
    v.rejected_samples = 1;
    v.dropped_samples = 2;
    v.deadline_misses = 3;
    v.intentions_published = 4;
    v.plans_published = 5;
    v.stats_window = 1000;
    v.recognise = {12.5, 10.25, 40.0, 95.5};
    v.plan = {1500.0, 1400.0, 2100.5, 3000.0};
    v.message = s == mfd::NodeState::kFault ? long_msg.c_str() : "";
    REQUIRE(b.fill(v));
    const NodeStatus& got = echo.roundtrip(b.msg());
    check_equal(got, b.msg());
    CHECK(got.state_ == static_cast<std::uint8_t>(s));
    CHECK(mfd::validate(got));
    ++i;
  }
}

TEST_CASE("wire: best-effort reader receives from a best-effort writer in another process", "[dds][wire][qos]") {
  constexpr int kDomain = 125;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Reader<PointStamped> r(p, "rt/test/hand_be", mfd::hand_qos(), 16);
  REQUIRE(r.valid());
  Peer peer({"publish-hand", std::to_string(kDomain), "rt/test/hand_be", "best_effort", "50", "0", "2000"});
  REQUIRE(peer.wait_line("ready", 10000));
  std::vector<int> seqs;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((seqs.empty() || seqs.back() != 49) && std::chrono::steady_clock::now() < deadline) {
    if (!r.wait(kSecond)) continue;
    REQUIRE(r.take());
    for (std::size_t i = 0; i < r.count(); ++i) {
      CHECK(mfd::validate(r[i]));
      CHECK(std::string(r[i].header_.frame_id_) == "hand_frame");
      seqs.push_back(r[i].header_.stamp_.sec_);
    }
  }
  CHECK(peer.wait_exit(10000) == 0);
  INFO("received " << seqs.size() << " of 50 best-effort samples");
  REQUIRE(seqs.size() >= 5);  // keep last 5: at least the newest five even if this thread slept
  CHECK(seqs.back() == 49);
  for (std::size_t i = 1; i < seqs.size(); ++i) CHECK(seqs[i] > seqs[i - 1]);
  WARN("best effort over loopback: " << seqs.size() << " of 50 samples (2 ms apart) received");
}

TEST_CASE("wire: a burst into a keep-all reader that is not taken is received, refused or lost - all counted",
          "[dds][wire][qos][burst]") {
  // The node's hand reader (sensor_data_counted) while its loop is busy: nothing is taken until
  // the burst is over. Every sample must be accounted for: taken afterwards, refused at the full
  // reader (rejected_samples) or reported lost on the way (lost_samples).
  constexpr int kDomain = 130;
  constexpr int kSent = 20000;
  constexpr std::int32_t kHeld = 64;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Reader<PointStamped> r(p, "rt/test/hand_burst", mfd::QosProfile::sensor_data_counted(kHeld), 256);
  INFO(r.status().message());
  REQUIRE(r.valid());
  mf::port::UdpDropCounter kernel;
  REQUIRE(kernel.refresh());
  const std::uint64_t kernel0 = kernel.drops();
  Peer peer({"publish-hand", std::to_string(kDomain), "rt/test/hand_burst", "best_effort", std::to_string(kSent), "0", "0", "3000", "500"});
  REQUIRE(peer.wait_line("ready", 10000));
  REQUIRE(peer.wait_line("done", 30000));
  // The writer starts 0.5 s after its match (so this side has matched it too) and lingers 3 s
  // (what is still on its way is delivered or refused meanwhile).
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  std::uint64_t taken = 0;
  int last = -1, first = -1;
  for (;;) {
    REQUIRE(r.take());
    if (r.count() == 0) break;
    for (std::size_t i = 0; i < r.count(); ++i) {
      CHECK(r[i].header_.stamp_.sec_ > last);
      last = r[i].header_.stamp_.sec_;
      if (first < 0) first = last;
    }
    taken += r.count();
  }
  CHECK(peer.wait_exit(10000) == 0);
  REQUIRE(kernel.refresh());
  const std::uint64_t refused = r.rejected_samples(), lost = r.lost_samples(), dropped = kernel.drops() - kernel0;
  INFO("sent " << kSent << ": taken " << taken << ", refused " << refused << ", lost " << lost
               << ", dropped by the kernel " << dropped << " (" << kernel.sockets() << " UDP sockets); first taken "
               << first);
  CHECK(first == 0);
  CHECK(taken <= static_cast<std::uint64_t>(kHeld));
  CHECK(refused > 0);
  CHECK(taken + refused + lost + dropped == static_cast<std::uint64_t>(kSent));
}

TEST_CASE("wire: reliable plan topic delivers all of N plans written back to back", "[dds][wire][qos]") {
  constexpr int kDomain = 126;
  constexpr int N = 50;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Reader<JointTrajectory> r(p, "rt/test/plans", mfd::QosProfile::reliable_latest(64), 64);
  REQUIRE(r.valid());
  Peer peer({"publish-plans", std::to_string(kDomain), "rt/test/plans", std::to_string(N)});
  REQUIRE(peer.wait_line("done", 20000));  // the writer saw every plan acknowledged
  REQUIRE(peer.wait_exit(10000) == 0);
  std::vector<int> seqs;
  REQUIRE(r.take());
  for (std::size_t i = 0; i < r.count(); ++i) {
    REQUIRE(mfd::validate(r[i]));
    CHECK(r[i].points_._length == 50);
    CHECK(r[i].points_._buffer[0].positions_._buffer[0] == static_cast<double>(r[i].header_.stamp_.sec_));
    seqs.push_back(r[i].header_.stamp_.sec_);
  }
  REQUIRE(seqs.size() == static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) CHECK(seqs[static_cast<std::size_t>(i)] == i);
}

TEST_CASE("wire: latched status reaches a reader that joins after it was written", "[dds][wire][qos]") {
  constexpr int kDomain = 127;
  mfd::Participant p = loopback_participant(kDomain);
  Peer peer({"publish-status", std::to_string(kDomain), "rt/test/status", "8000"});
  REQUIRE(peer.wait_line("written", 10000));
  mfd::Reader<NodeStatus> r(p, "rt/test/status", mfd::status_qos(), 8);
  REQUIRE(r.valid());
  std::size_t got = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(8);
  while (got == 0 && std::chrono::steady_clock::now() < deadline) {
    if (!r.wait(kSecond)) continue;
    REQUIRE(r.take());
    got = r.count();
  }
  REQUIRE(got == 1);  // keep last 1: only the newest of the three
  CHECK(r[0].state_ == static_cast<std::uint8_t>(mfd::NodeState::kRunning));
  CHECK(r[0].samples_received_ == 2000u);
  CHECK(std::string(r[0].message_) == "running since 102 s");
  CHECK(std::string(r[0].model_id_) == "peer-model");
}

TEST_CASE("wire: a reader survives its writer's process ending and a new one starting", "[dds][wire]") {
  constexpr int kDomain = 128;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Reader<PointStamped> r(p, "rt/test/rejoin", mfd::QosProfile::reliable_latest(64), 64);
  REQUIRE(r.valid());

  auto run_writer = [&](int first) {
    std::vector<int> seqs;
    Peer peer({"publish-hand", std::to_string(kDomain), "rt/test/rejoin", "reliable", "10", std::to_string(first), "0"});
    REQUIRE(peer.wait_line("done", 10000));
    REQUIRE(peer.wait_exit(10000) == 0);  // its participant is gone now
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (seqs.size() < 10 && std::chrono::steady_clock::now() < deadline) {
      if (!r.wait(kSecond)) continue;
      REQUIRE(r.take());
      for (std::size_t i = 0; i < r.count(); ++i) seqs.push_back(r[i].header_.stamp_.sec_);
    }
    return seqs;
  };

  const std::vector<int> first = run_writer(0);
  REQUIRE(first.size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(first[static_cast<std::size_t>(i)] == i);
  // The writer's end is noticed (its participant said goodbye): no writer matched any more.
  const bool gone = r.wait_for_writers(0, 0).ok() && [&] {
    for (int k = 0; k < 500; ++k) {
      if (r.matched_writers() == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }();
  CHECK(gone);
  (void)r.take();  // drops the "no writers" notification, if any

  const std::vector<int> second = run_writer(100);
  REQUIRE(second.size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(second[static_cast<std::size_t>(i)] == 100 + i);
}

TEST_CASE("wire: messages that break motionflow's bounds arrive, are flagged by validate(), crash nothing",
          "[dds][wire][validate]") {
  constexpr int kDomain = 129;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Reader<JointTrajectory> r(p, "rt/test/bad_plans", mfd::QosProfile::reliable_latest(64), 8);
  REQUIRE(r.valid());
  Peer peer({"publish-bad-plans", std::to_string(kDomain), "rt/test/bad_plans"});
  REQUIRE(peer.wait_line("done", 20000));
  REQUIRE(peer.wait_exit(10000) == 0);
  REQUIRE(r.take());
  REQUIRE(r.count() == 5);
  const char* expect[4] = {"300 joints", "2 positions for 3 joints", "not finite", "nanosec"};
  for (std::size_t i = 0; i < 4; ++i) {
    const mfd::Result v = mfd::validate(r[i]);
    INFO("sample " << i << ": " << v.message());
    CHECK(v.code() == mfd::Errc::kBadSample);
    CHECK(std::strstr(v.message(), expect[i]) != nullptr);
  }
  CHECK(r[0].joint_names_._length == 300);  // Cyclone grew the slot's buffers to fit
  CHECK(std::strlen(r[0].joint_names_._buffer[299]) == 100);
  CHECK(r[4].header_.stamp_.sec_ == 99);
  CHECK(mfd::validate(r[4]));
}
