// Matching against the ROS 2 vocabulary from outside: a peer process (ros2_peer.cpp) whose types
// idlc compiled from IDL written as rosidl_generator_dds_idl generates it from the official
// ROS 2 .msg files (tests/dds/ros2_idl/), talking to motionflow's own Reader/Writer over
// loopback. Each direction runs twice: the peer with XTypes type information (idlc's default;
// Cyclone then checks the two types for assignability, member names included) and without it
// (idlc -t; Cyclone matches on the type name alone, as it does with rmw_cyclonedds).
//
//   ROS 2 PointStamped_ writer -> our Reader<PointStamped>: 100 samples, every one checked.
//   our Writer<JointTrajectory> (JointTrajectoryBuffer) -> ROS 2 JointTrajectory_ reader:
//     20 plans of 7 joints x 50 points, every field checked by the peer.
//
// A test fails when the endpoints do not match within 10 s or a sample is missing or wrong.
// Domain ids 161..164; loopback configuration forced in both processes.
#include <catch2/catch.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "motionflow/dds/dds.hpp"

namespace mfd = mf::dds;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000LL;
constexpr int kTimeoutMs = 10000;

struct PeerKind {
  const char* exe;
  const char* typeinfo_line;  // what the peer says about its descriptor
};
const PeerKind kWithTypeInfo{MF_DDS_ROS2_PEER, "typeinfo yes"};
const PeerKind kWithoutTypeInfo{MF_DDS_ROS2_PEER_NO_TYPEINFO, "typeinfo no"};

mfd::Participant loopback_participant(int domain) {
  REQUIRE(mfd::set_loopback_env(domain));  // inherited by the peer, which also forces its own
  const std::string cfg = mfd::loopback_config(domain);
  mfd::Participant p(domain, cfg.c_str());
  INFO(p.status().message());
  REQUIRE(p.valid());
  return p;
}

// Reliable, keep all: every sample is delivered, so the counts below are exact.
constexpr mfd::QosProfile kAll{mfd::Reliability::kReliable, mfd::Durability::kVolatile, mfd::History::kKeepAll, 0,
                               1'000'000'000};

void ros2_hand_to_our_reader(int domain, const PeerKind& kind) {
  constexpr int kCount = 100;
  mfd::Participant p = loopback_participant(domain);
  mfd::Reader<mfd::msg::PointStamped> r(p, "rt/test/ros2/hand", kAll, 32);
  INFO(r.status().message());
  REQUIRE(r);
  mf::test::ChildProcess peer(kind.exe, {"publish-hand", std::to_string(domain), "rt/test/ros2/hand",
                                         std::to_string(kCount), std::to_string(kTimeoutMs)});
  REQUIRE(peer.started());
  REQUIRE(peer.wait_line(kind.typeinfo_line, kTimeoutMs));
  // The matched-count checks, on both sides.
  const mfd::Result m = r.wait_for_writers(1, kTimeoutMs * 1'000'000LL);
  INFO("our reader: " << m.message() << "; incompatible QoS " << r.incompatible_qos_count());
  CHECK(m.ok());
  const bool peer_matched = peer.wait_line("matched", kTimeoutMs);
  INFO("peer said:\n" << peer.lines());
  REQUIRE(peer_matched);
  REQUIRE(m.ok());
  // The sample-count check: all kCount, in order, each one as written.
  int received = 0, wrong = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kTimeoutMs);
  while (received < kCount && std::chrono::steady_clock::now() < deadline) {
    if (!r.wait(kSecond)) continue;
    REQUIRE(r.take());
    for (std::size_t i = 0; i < r.count(); ++i) {
      mfd::HandSample s;
      const int k = received++;
      if (!mfd::to_hand_sample(r[i], s) || s.t != k + static_cast<double>(1000 * k) / 1e9 || s.x != k || s.y != -k || s.z != 0.5 * k) ++wrong;
    }
  }
  CHECK(received == kCount);
  CHECK(wrong == 0);
  CHECK(peer.wait_line("done " + std::to_string(kCount), kTimeoutMs));
  CHECK(peer.wait_exit(kTimeoutMs) == 0);
  CHECK(r.incompatible_qos_count() == 0);
}

void our_plans_to_ros2_reader(int domain, const PeerKind& kind) {
  constexpr int kCount = 20, kJoints = 7, kPoints = 50;
  mfd::Participant p = loopback_participant(domain);
  mfd::Writer<mfd::msg::JointTrajectory> w(p, "rt/test/ros2/plan", kAll);
  INFO(w.status().message());
  REQUIRE(w);
  mf::test::ChildProcess peer(kind.exe, {"read-plans", std::to_string(domain), "rt/test/ros2/plan",
                                         std::to_string(kCount), std::to_string(kTimeoutMs)});
  REQUIRE(peer.started());
  REQUIRE(peer.wait_line(kind.typeinfo_line, kTimeoutMs));
  const mfd::Result m = w.wait_for_readers(1, kTimeoutMs * 1'000'000LL);
  INFO("our writer: " << m.message() << "; incompatible QoS " << w.incompatible_qos_count());
  CHECK(m.ok());
  const bool peer_matched = peer.wait_line("matched", kTimeoutMs);
  INFO("peer said:\n" << peer.lines());
  REQUIRE(peer_matched);
  REQUIRE(m.ok());

  std::vector<std::string> names;
  for (int j = 0; j < kJoints; ++j) names.push_back("joint_" + std::to_string(j + 1));
  std::vector<const char*> name_ptrs;
  for (const std::string& n : names) name_ptrs.push_back(n.c_str());
  auto buf = std::make_unique<mfd::JointTrajectoryBuffer>();
  std::vector<double> q(kPoints * kJoints), qd(kPoints * kJoints);
  for (int k = 0; k < kCount; ++k) {
    for (int pt = 0; pt < kPoints; ++pt)
      for (int j = 0; j < kJoints; ++j) {  // the peer's plan_value()
        q[pt * kJoints + j] = 0 * 1000.0 + k + 0.01 * pt + 0.1 * j;
        qd[pt * kJoints + j] = 1 * 1000.0 + k + 0.01 * pt + 0.1 * j;
      }
    mfd::PlanView v;
    v.joints = kJoints;
    v.points = kPoints;
    v.joint_names = name_ptrs.data();
    v.positions = q.data();
    v.velocities = qd.data();
    v.dt_s = 0.04;
    REQUIRE(buf->fill(k + 0.25, "base", v));
    REQUIRE(w.write(buf->msg()));
  }
  CHECK(w.wait_for_acks(kTimeoutMs * 1'000'000LL));
  // The sample-count check is the peer's: it prints how many arrived and exits 0 only for all
  // of them with every field as written.
  CHECK(peer.wait_line("received " + std::to_string(kCount), kTimeoutMs));
  CHECK(peer.wait_exit(kTimeoutMs) == 0);
  CHECK(w.incompatible_qos_count() == 0);
}

}  // namespace

TEST_CASE("ROS 2 IDL (with type information): a PointStamped_ writer reaches our hand reader", "[dds][ros2]") {
  ros2_hand_to_our_reader(161, kWithTypeInfo);
}

TEST_CASE("ROS 2 IDL (without type information): a PointStamped_ writer reaches our hand reader", "[dds][ros2]") {
  ros2_hand_to_our_reader(162, kWithoutTypeInfo);
}

TEST_CASE("ROS 2 IDL (with type information): our JointTrajectory writer reaches a JointTrajectory_ reader",
          "[dds][ros2]") {
  our_plans_to_ros2_reader(163, kWithTypeInfo);
}

TEST_CASE("ROS 2 IDL (without type information): our JointTrajectory writer reaches a JointTrajectory_ reader",
          "[dds][ros2]") {
  our_plans_to_ros2_reader(164, kWithoutTypeInfo);
}
