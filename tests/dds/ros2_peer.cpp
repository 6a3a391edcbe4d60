// mf_dds_ros2_peer / mf_dds_ros2_peer_no_typeinfo: a peer that knows nothing of motionflow. It
// uses only Cyclone's C API and the types idlc generates from tests/dds/ros2_idl/ (IDL written
// as rosidl_generator_dds_idl generates it from the official ROS 2 .msg files), so its member
// names are ROS 2's (header_, stamp_, point_, x_, joint_names_, ...). The two executables differ
// only in how idlc compiled that IDL: with XTypes type information (idlc's default) or without
// it (idlc -t: the topic is then matched on its type name alone, as rmw_cyclonedds does).
// test_dds_ros2 spawns it.
//
// It never uses Cyclone's default configuration: the domain is created from a loopback-only XML.
// Prints "typeinfo yes|no", "matched" once its endpoint has matched the other side, and ends by
// itself (bounded in time). Exit 0 = success, 2 = no match within the timeout, 3 = wrong data,
// 1 = usage or DDS error.
//
//   publish-hand <domain> <topic> <count> <timeout_ms>
//       Writes count PointStamped_ samples (reliable, keep all): header_.stamp_ = (i, 1000 * i),
//       header_.frame_id_ = "hand", point_ = (i, -i, 0.5 i) for i = 0..count-1, then waits for
//       the acknowledgements and prints "done <count>".
//   read-plans <domain> <topic> <count> <timeout_ms>
//       Takes JointTrajectory_ samples (reliable, keep all) until count have arrived or
//       timeout_ms passed without one; checks every field against what test_dds_ros2 writes
//       (plan_value() below) and prints "received <n>" (and "bad <reason>" for a wrong one).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "dds/dds.h"
#include "geometry_msgs/msg/PointStamped_.h"
#include "trajectory_msgs/msg/JointTrajectory_.h"

namespace {

constexpr dds_duration_t kMs = DDS_MSECS(1);
constexpr int kJoints = 7;
constexpr int kPoints = 50;

void say(const std::string& what) {
  std::printf("%s\n", what.c_str());
  std::fflush(stdout);
}

int fail(const char* where, dds_return_t rc) {
  std::fprintf(stderr, "mf_dds_ros2_peer: %s: %s\n", where, dds_strretcode(rc));
  return 1;
}

// The same loopback-only configuration as port/dds/cyclonedds-loopback.xml, for one domain.
std::string loopback_xml(int domain) {
  return "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"" + std::to_string(domain) +
         "\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast><DontRoute>true</DontRoute></General>"
         "<Discovery><Peers><Peer address=\"127.0.0.1\"/></Peers><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex></Discovery></Domain></CycloneDDS>";
}

bool has_typeinfo(const dds_topic_descriptor_t& d) { return (d.m_flagset & DDS_TOPIC_XTYPES_METADATA) != 0; }

dds_qos_t* reliable_keep_all() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

// Polls a matched count until it reaches 1 or timeout_ms passes.
template <typename Get>
bool wait_matched(Get get, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (get() >= 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// What test_dds_ros2 writes: plan k, point p, joint j.
double plan_value(int k, int p, int j, int which) { return which * 1000.0 + k + 0.01 * p + 0.1 * j; }

int publish_hand(dds_entity_t pp, const char* topic_name, int count, int timeout_ms) {
  const dds_topic_descriptor_t& desc = geometry_msgs_msg_dds__PointStamped__desc;
  say(has_typeinfo(desc) ? "typeinfo yes" : "typeinfo no");
  const dds_entity_t tp = dds_create_topic(pp, &desc, topic_name, nullptr, nullptr);
  if (tp < 0) return fail("create topic", tp);
  dds_qos_t* q = reliable_keep_all();
  const dds_entity_t wr = dds_create_writer(pp, tp, q, nullptr);
  dds_delete_qos(q);
  if (wr < 0) return fail("create writer", wr);
  const bool matched = wait_matched(
      [&] {
        dds_publication_matched_status_t st{};
        return dds_get_publication_matched_status(wr, &st) == 0 ? st.current_count : 0u;
      },
      timeout_ms);
  if (!matched) {
    dds_offered_incompatible_qos_status_t st{};
    (void)dds_get_offered_incompatible_qos_status(wr, &st);
    say("no-match (incompatible qos " + std::to_string(st.total_count) + ", last policy " +
        std::to_string(st.last_policy_id) + ")");
    return 2;
  }
  say("matched");
  char frame[] = "hand";
  for (int i = 0; i < count; ++i) {
    geometry_msgs_msg_dds__PointStamped_ m{};
    m.header_.stamp_.sec_ = i;
    m.header_.stamp_.nanosec_ = 1000u * static_cast<std::uint32_t>(i);
    m.header_.frame_id_ = frame;
    m.point_.x_ = i;
    m.point_.y_ = -i;
    m.point_.z_ = 0.5 * i;
    if (dds_return_t rc = dds_write(wr, &m); rc != 0) return fail("write", rc);
  }
  if (dds_return_t rc = dds_wait_for_acks(wr, 10 * DDS_NSECS_IN_SEC); rc != 0) return fail("wait for acks", rc);
  say("done " + std::to_string(count));
  return 0;
}

// Empty string when the plan is what test_dds_ros2 wrote, else what differs.
std::string check_plan(const trajectory_msgs_msg_dds__JointTrajectory_& m) {
  const int k = m.header_.stamp_.sec_;
  if (m.header_.stamp_.nanosec_ != 250000000u) return "header_.stamp_.nanosec_";
  if (std::strcmp(m.header_.frame_id_, "base") != 0) return "header_.frame_id_";
  if (m.joint_names_._length != kJoints) return "joint_names_ length";
  for (int j = 0; j < kJoints; ++j)
    if (std::string(m.joint_names_._buffer[j]) != "joint_" + std::to_string(j + 1)) return "joint_names_ value";
  if (m.points_._length != kPoints) return "points_ length";
  for (int p = 0; p < kPoints; ++p) {
    const trajectory_msgs_msg_dds__JointTrajectoryPoint_& pt = m.points_._buffer[p];
    if (pt.positions_._length != kJoints || pt.velocities_._length != kJoints || pt.accelerations_._length != 0 ||
        pt.effort_._length != 0)
      return "point lengths";
    for (int j = 0; j < kJoints; ++j)
      if (pt.positions_._buffer[j] != plan_value(k, p, j, 0) || pt.velocities_._buffer[j] != plan_value(k, p, j, 1))
        return "positions_/velocities_ value";
    // time_from_start = 0.04 * p s.
    const std::int64_t ns = std::int64_t{pt.time_from_start_.sec_} * 1000000000 + pt.time_from_start_.nanosec_;
    if (ns != 40000000LL * p) return "time_from_start_";
  }
  return "";
}

int read_plans(dds_entity_t pp, const char* topic_name, int count, int timeout_ms) {
  const dds_topic_descriptor_t& desc = trajectory_msgs_msg_dds__JointTrajectory__desc;
  say(has_typeinfo(desc) ? "typeinfo yes" : "typeinfo no");
  const dds_entity_t tp = dds_create_topic(pp, &desc, topic_name, nullptr, nullptr);
  if (tp < 0) return fail("create topic", tp);
  dds_qos_t* q = reliable_keep_all();
  const dds_entity_t rd = dds_create_reader(pp, tp, q, nullptr);
  dds_delete_qos(q);
  if (rd < 0) return fail("create reader", rd);
  const bool matched = wait_matched(
      [&] {
        dds_subscription_matched_status_t st{};
        return dds_get_subscription_matched_status(rd, &st) == 0 ? st.current_count : 0u;
      },
      timeout_ms);
  if (!matched) {
    dds_requested_incompatible_qos_status_t st{};
    (void)dds_get_requested_incompatible_qos_status(rd, &st);
    say("no-match (incompatible qos " + std::to_string(st.total_count) + ", last policy " +
        std::to_string(st.last_policy_id) + ")");
    return 2;
  }
  say("matched");
  const dds_entity_t ws = dds_create_waitset(pp);
  const dds_entity_t rc_cond = dds_create_readcondition(rd, DDS_ANY_STATE);
  if (ws < 0 || rc_cond < 0) return fail("waitset", ws < 0 ? ws : rc_cond);
  (void)dds_waitset_attach(ws, rc_cond, 0);
  int received = 0;
  std::string bad;
  while (received < count) {
    const dds_return_t w = dds_waitset_wait(ws, nullptr, 0, timeout_ms * kMs);
    if (w < 0) return fail("wait", w);
    if (w == 0) break;  // timeout without data
    void* samples[8] = {nullptr};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(rd, samples, infos, 8, 8);  // loaned
    if (n < 0) return fail("take", n);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      ++received;
      const std::string why = check_plan(*static_cast<const trajectory_msgs_msg_dds__JointTrajectory_*>(samples[i]));
      if (!why.empty() && bad.empty()) bad = why;
    }
    if (n > 0) (void)dds_return_loan(rd, samples, n);
  }
  if (!bad.empty()) say("bad " + bad);
  say("received " + std::to_string(received));
  return received == count && bad.empty() ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s publish-hand|read-plans <domain> <topic> <count> <timeout_ms>\n", argv[0]);
    return 1;
  }
  const std::string mode = argv[1];
  const int domain = std::atoi(argv[2]);
  const char* topic = argv[3];
  const int count = std::atoi(argv[4]);
  const int timeout_ms = std::atoi(argv[5]);
  const std::string xml = loopback_xml(domain);
  const dds_entity_t dom = dds_create_domain(static_cast<dds_domainid_t>(domain), xml.c_str());
  if (dom < 0) return fail("create domain", dom);
  const dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  if (pp < 0) return fail("create participant", pp);
  int rc = 1;
  if (mode == "publish-hand")
    rc = publish_hand(pp, topic, count, timeout_ms);
  else if (mode == "read-plans")
    rc = read_plans(pp, topic, count, timeout_ms);
  else
    std::fprintf(stderr, "mf_dds_ros2_peer: unknown mode '%s'\n", mode.c_str());
  (void)dds_delete(dom);
  return rc;
}
