// motionflow::dds without a second process: configuration, topic names, converters, bounds,
// validation, and the entity wrappers within one process (Cyclone's local delivery).
//
// Domain ids 101..119 (one per test case); loopback configuration forced everywhere.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <dds/ddsi/ddsi_serdata.h>

#include "motionflow/dds/dds.hpp"

namespace mfd = mf::dds;
using mfd::Errc;
using mfd::msg::JointTrajectory;
using mfd::msg::PointStamped;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000LL;

mfd::Participant loopback_participant(int domain) {
  REQUIRE(mfd::set_loopback_env(domain));
  const std::string cfg = mfd::loopback_config(domain);
  mfd::Participant p(domain, cfg.c_str());
  INFO(p.status().message());
  REQUIRE(p.valid());
  return p;
}

bool contains(const char* hay, const char* needle) { return std::strstr(hay, needle) != nullptr; }

}  // namespace

TEST_CASE("loopback configuration", "[dds][config]") {
  const std::string cfg = mfd::loopback_config(7);
  CHECK(cfg.find("<Domain Id=\"7\">") != std::string::npos);
  CHECK(cfg.find("<NetworkInterface address=\"127.0.0.1\"/>") != std::string::npos);
  CHECK(cfg.find("<AllowMulticast>false</AllowMulticast>") != std::string::npos);
  CHECK(cfg.find("<DontRoute>true</DontRoute>") != std::string::npos);
  CHECK(cfg.find("<Peer address=\"127.0.0.1\"/>") != std::string::npos);
  CHECK(mfd::loopback_config(-1).empty());
  CHECK(mfd::loopback_config(mfd::kMaxDomainId + 1).empty());
  CHECK_FALSE(mfd::loopback_config(mfd::kMaxDomainId).empty());

  char small[32];
  CHECK(mfd::loopback_config(7, small, sizeof small).code() == Errc::kCapacityExceeded);
  CHECK(mfd::loopback_config(300, small, sizeof small).code() == Errc::kBadParameter);

  const std::string path = std::string(MF_TEST_TMP_DIR) + "/loopback-7.xml";
  REQUIRE(mfd::write_loopback_config_file(7, path.c_str()));
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == cfg + "\n");
  CHECK(mfd::write_loopback_config_file(7, "/nonexistent-dir/x.xml").code() == Errc::kBadParameter);
  // A symlink at the path is refused, its target untouched (port/output_file.hpp).
  const std::string victim = std::string(MF_TEST_TMP_DIR) + "/loopback-victim", link = path + ".link";
  std::ofstream(victim) << "precious";
  std::remove(link.c_str());
  REQUIRE(symlink(victim.c_str(), link.c_str()) == 0);
  const mfd::Result lr = mfd::write_loopback_config_file(7, link.c_str());
  CHECK(lr.code() == Errc::kBadParameter);
  CHECK(std::string(lr.message()).find("is a symbolic link") != std::string::npos);
  std::ifstream vin(victim);
  std::stringstream vs;
  vs << vin.rdbuf();
  CHECK(vs.str() == "precious");

  REQUIRE(mfd::set_loopback_env(7));
  REQUIRE(std::getenv("CYCLONEDDS_URI") != nullptr);
  CHECK(std::string(std::getenv("CYCLONEDDS_URI")) == cfg);
}

TEST_CASE("topic names follow the ROS 2 rt/ convention", "[dds][topics]") {
  char buf[128];
  REQUIRE(mfd::ros_topic_to_dds("/motionflow/hand", buf, sizeof buf));
  CHECK(std::string(buf) == "rt/motionflow/hand");
  REQUIRE(mfd::ros_topic_to_dds("chatter", buf, sizeof buf));
  CHECK(std::string(buf) == "rt/chatter");
  for (const char* bad : {"", "/", "a//b", "a/b/", "a b", "1abc", "a/2b", "a-b"}) {
    INFO(bad);
    CHECK(mfd::ros_topic_to_dds(bad, buf, sizeof buf).code() == Errc::kBadParameter);
  }
  CHECK(mfd::ros_topic_to_dds("/abcdef", buf, 6).code() == Errc::kCapacityExceeded);
  // As users give them: a DDS name is kept, a ROS 2 name mapped; both checked.
  std::string t = "unchanged";
  REQUIRE(mfd::dds_topic_name("rt/robot1/hand", &t));
  CHECK(t == "rt/robot1/hand");
  REQUIRE(mfd::dds_topic_name("/robot1/hand", &t));
  CHECK(t == "rt/robot1/hand");
  REQUIRE(mfd::dds_topic_name("robot1/hand", &t));
  CHECK(t == "rt/robot1/hand");
  for (const char* bad : {"rt/", "rt//a", "rt/a b", "a/", ""}) {
    INFO(bad);
    CHECK(mfd::dds_topic_name(bad, &t).code() == Errc::kBadParameter);
    CHECK(t == "rt/robot1/hand");
  }

  const mfd::TopicNames d;
  CHECK(d.hand == "rt/motionflow/hand");
  CHECK(d.intention == "rt/motionflow/intention");
  CHECK(d.plan == "rt/motionflow/plan");
  CHECK(d.status == "rt/motionflow/status");
  mfd::Result r;
  const mfd::TopicNames ns = mfd::TopicNames::in_namespace("/robot1/", &r);
  REQUIRE(r);
  CHECK(ns.hand == "rt/robot1/motionflow/hand");
  CHECK(ns.status == "rt/robot1/motionflow/status");
  CHECK(mfd::TopicNames::in_namespace("").plan == "rt/motionflow/plan");
  const mfd::TopicNames bad = mfd::TopicNames::in_namespace("9lives", &r);
  CHECK(r.code() == Errc::kBadParameter);
  CHECK(bad.hand == "rt/motionflow/hand");
}

TEST_CASE("ROS 2 time conversion", "[dds][convert]") {
  mfd::msg::Time t{};
  REQUIRE(mfd::to_ros_time(1.5, t));
  CHECK(t.sec_ == 1);
  CHECK(t.nanosec_ == 500000000u);
  REQUIRE(mfd::to_ros_time(-0.25, t));
  CHECK(t.sec_ == -1);
  CHECK(t.nanosec_ == 750000000u);
  REQUIRE(mfd::to_ros_time(0.9999999999, t));  // rounds up to the next second
  CHECK(t.sec_ == 1);
  CHECK(t.nanosec_ == 0u);
  CHECK(mfd::to_seconds(t) == 1.0);
  CHECK(mfd::to_ros_time(std::nan(""), t).code() == Errc::kBadParameter);
  CHECK(mfd::to_ros_time(3e9, t).code() == Errc::kBadParameter);
  CHECK(mfd::to_ros_time(std::numeric_limits<double>::infinity(), t).code() == Errc::kBadParameter);
  mfd::msg::Duration d{};
  REQUIRE(mfd::to_ros_duration(2.000000001, d));
  CHECK(d.sec_ == 2);
  CHECK(d.nanosec_ == 1u);
}

TEST_CASE("PointStamped converter", "[dds][convert]") {
  mfd::PointStampedBuffer b;
  REQUIRE(b.fill(3.25, 1.0, 2.0, 3.0, "world"));
  CHECK(b.msg().header_.stamp_.sec_ == 3);
  CHECK(b.msg().header_.stamp_.nanosec_ == 250000000u);
  CHECK(std::string(b.msg().header_.frame_id_) == "world");
  CHECK(b.msg().point_.z_ == 3.0);
  REQUIRE(b.fill(0, 0, 0, 0, nullptr));  // null frame = ""
  CHECK(std::string(b.msg().header_.frame_id_).empty());
  const std::string f64(64, 'f'), f65(65, 'f');
  REQUIRE(b.fill(1, 0, 0, 0, f64.c_str()));
  const mfd::Result r = b.fill(2, 0, 0, 0, f65.c_str());
  CHECK(r.code() == Errc::kCapacityExceeded);
  CHECK(contains(r.message(), "frame_id"));
  CHECK(b.msg().header_.stamp_.sec_ == 1);  // unchanged by the refused fill
  CHECK(b.fill(1, std::nan(""), 0, 0, "w").code() == Errc::kBadParameter);

  mfd::HandSample s;
  REQUIRE(mfd::to_hand_sample(b.msg(), s));
  CHECK(s.t == 1.0);
}

TEST_CASE("JointTrajectory converter: layout, strides, and capacity errors", "[dds][convert][bounds]") {
  auto b = std::make_unique<mfd::JointTrajectoryBuffer>();
  const char* names3[3] = {"j0", "j1", "j2"};
  // Column-major 4 x 3 (points x joints), as an Eigen matrix stores it: value = 10 p + j.
  double colmajor[12];
  for (int p = 0; p < 4; ++p)
    for (int j = 0; j < 3; ++j) colmajor[j * 4 + p] = 10.0 * p + j;
  mfd::PlanView v;
  v.joints = 3;
  v.points = 4;
  v.joint_names = names3;
  v.positions = colmajor;
  v.point_stride = 1;
  v.joint_stride = 4;
  v.t0_s = 0.5;
  v.dt_s = 0.25;
  REQUIRE(b->fill(7.0, "base", v));
  const JointTrajectory& m = b->msg();
  REQUIRE(m.joint_names_._length == 3);
  CHECK(std::string(m.joint_names_._buffer[2]) == "j2");
  CHECK_FALSE(m.joint_names_._release);
  REQUIRE(m.points_._length == 4);
  CHECK_FALSE(m.points_._release);
  for (std::uint32_t p = 0; p < 4; ++p) {
    REQUIRE(m.points_._buffer[p].positions_._length == 3);
    CHECK_FALSE(m.points_._buffer[p].positions_._release);
    for (std::uint32_t j = 0; j < 3; ++j) CHECK(m.points_._buffer[p].positions_._buffer[j] == 10.0 * p + j);
    CHECK(m.points_._buffer[p].velocities_._length == 0);
    CHECK(m.points_._buffer[p].effort_._length == 0);
  }
  CHECK(m.points_._buffer[3].time_from_start_.sec_ == 1);
  CHECK(m.points_._buffer[3].time_from_start_.nanosec_ == 250000000u);
  CHECK(mfd::validate(m));

  // Bounds: each violation is a clear capacity error and leaves the message as it was.
  std::vector<std::string> store;
  for (int j = 0; j < 17; ++j) store.push_back("joint_" + std::to_string(j));
  std::vector<const char*> names;
  for (const std::string& s : store) names.push_back(s.c_str());
  std::vector<double> big(17 * 257, 0.0);
  mfd::PlanView too;
  too.joint_names = names.data();
  too.positions = big.data();
  too.dt_s = 0.01;

  too.joints = 17;
  too.points = 10;
  mfd::Result r = b->fill(8.0, "base", too);
  CHECK(r.code() == Errc::kCapacityExceeded);
  CHECK(contains(r.message(), "17 joints"));
  CHECK(contains(r.message(), "kMaxJoints"));

  too.joints = 7;
  too.points = 257;
  r = b->fill(8.0, "base", too);
  CHECK(r.code() == Errc::kCapacityExceeded);
  CHECK(contains(r.message(), "257 points"));
  CHECK(contains(r.message(), "kMaxPoints"));

  const std::string long_name(65, 'n');
  const char* bad_names[3] = {"a", long_name.c_str(), "c"};
  too.joints = 3;
  too.points = 2;
  too.joint_names = bad_names;
  r = b->fill(8.0, "base", too);
  CHECK(r.code() == Errc::kCapacityExceeded);
  CHECK(contains(r.message(), "kMaxNameLength"));

  too.joint_names = names.data();
  r = b->fill(8.0, std::string(65, 'x').c_str(), too);
  CHECK(r.code() == Errc::kCapacityExceeded);

  big[5] = std::nan("");
  too.joints = 3;
  r = b->fill(8.0, "base", too);
  CHECK(r.code() == Errc::kBadParameter);
  CHECK(contains(r.message(), "not finite"));
  too.positions = nullptr;
  CHECK(b->fill(8.0, "base", too).code() == Errc::kBadParameter);
  too.joints = -1;
  CHECK(b->fill(8.0, "base", too).code() == Errc::kBadParameter);

  // Nothing above changed the message.
  CHECK(b->msg().header_.stamp_.sec_ == 7);
  CHECK(b->msg().points_._length == 4);
  CHECK(b->msg().points_._buffer[3].positions_._buffer[2] == 32.0);

  // Exactly at capacity is fine.
  std::vector<double> full(mfd::kMaxJoints * mfd::kMaxPoints, 1.0);
  mfd::PlanView cap;
  cap.joints = mfd::kMaxJoints;
  cap.points = mfd::kMaxPoints;
  cap.joint_names = names.data();
  cap.positions = full.data();
  cap.velocities = full.data();
  cap.accelerations = full.data();
  REQUIRE(b->fill(9.0, "base", cap));
  CHECK(b->msg().points_._length == 256u);
  CHECK(mfd::validate(b->msg()));
}

TEST_CASE("Intention and NodeStatus converters: bounds and truncation", "[dds][convert][bounds]") {
  mfd::IntentionBuffer ib;
  double probs[65];
  for (double& p : probs) p = 1.0 / 65;
  mfd::IntentionView iv;
  iv.probabilities = probs;
  iv.clusters = 65;
  mfd::Result r = ib.fill(iv);
  CHECK(r.code() == Errc::kCapacityExceeded);
  CHECK(contains(r.message(), "kMaxClusters"));
  iv.clusters = 5;
  iv.most_likely = 5;
  CHECK(ib.fill(iv).code() == Errc::kBadParameter);
  iv.most_likely = 4;
  const std::string long_id(65, 'm');
  iv.model_id = long_id.c_str();
  CHECK(ib.fill(iv).code() == Errc::kCapacityExceeded);
  iv.model_id = "m1";
  iv.confidence = probs[4];
  REQUIRE(ib.fill(iv));
  CHECK(ib.msg().probabilities_._length == 5);
  CHECK_FALSE(ib.msg().probabilities_._release);
  CHECK(ib.msg().most_likely_ == 4);
  CHECK(mfd::validate(ib.msg()));
  // A refused fill leaves the message as it was (ids included).
  iv.model_id = long_id.c_str();
  iv.frame_id = "other";
  CHECK(ib.fill(iv).code() == Errc::kCapacityExceeded);
  CHECK(std::string(ib.msg().model_id_) == "m1");
  CHECK(std::string(ib.msg().header_.frame_id_).empty());
  iv.model_id = "m1";
  iv.frame_id = "";

  mfd::NodeStatusBuffer sb;
  mfd::NodeStatusView sv;
  sv.state = mfd::NodeState::kFault;
  const std::string longmsg(300, 'e');
  sv.message = longmsg.c_str();
  REQUIRE(sb.fill(sv));
  const std::string got = sb.msg().message_;
  CHECK(got.size() == static_cast<std::size_t>(mfd::kMaxMessageLength));
  CHECK(got.substr(got.size() - 3) == "...");
  sv.state = static_cast<mfd::NodeState>(9);
  CHECK(sb.fill(sv).code() == Errc::kBadParameter);
  sv.state = mfd::NodeState::kRunning;
  sv.model_id = "m2";
  REQUIRE(sb.fill(sv));
  sv.model_id = long_id.c_str();
  CHECK(sb.fill(sv).code() == Errc::kCapacityExceeded);
  CHECK(std::string(sb.msg().model_id_) == "m2");
  CHECK(sb.msg().state_ == static_cast<std::uint8_t>(mfd::NodeState::kRunning));
  CHECK(std::string(mfd::to_string(mfd::NodeState::kHolding)) == "HOLDING");
  CHECK(static_cast<int>(mfd::NodeState::kFault) == 4);
}

TEST_CASE("validate() rejects bad received messages without crashing", "[dds][validate]") {
  char frame[] = "w";
  PointStamped ps{};
  ps.header_.frame_id_ = frame;
  ps.point_.x_ = std::nan("");
  CHECK(mfd::validate(ps).code() == Errc::kBadSample);
  ps.point_.x_ = 0;
  ps.header_.stamp_.nanosec_ = 1000000000u;
  CHECK(mfd::validate(ps).code() == Errc::kBadSample);
  ps.header_.stamp_.nanosec_ = 0;
  ps.header_.frame_id_ = nullptr;
  CHECK(mfd::validate(ps).code() == Errc::kBadSample);
  ps.header_.frame_id_ = frame;
  CHECK(mfd::validate(ps));

  char n0[] = "a", n1[] = "b";
  char* names[2] = {n0, n1};
  double pos[3] = {1, 2, 3};
  JointTrajectory jt{};
  jt.header_.frame_id_ = frame;
  jt.joint_names_ = {2, 2, names, false};
  mfd::msg::JointTrajectoryPoint pt{};
  pt.positions_ = {3, 3, pos, false};  // 3 positions for 2 joints
  jt.points_ = {1, 1, &pt, false};
  mfd::Result r = mfd::validate(jt);
  CHECK(r.code() == Errc::kBadSample);
  CHECK(contains(r.message(), "3 positions for 2 joints"));
  pt.positions_._length = 2;
  CHECK(mfd::validate(jt));
  pt.velocities_ = {1, 1, pos, false};
  CHECK(mfd::validate(jt).code() == Errc::kBadSample);
  pt.velocities_ = {0, 0, nullptr, false};
  jt.joint_names_._length = 17;  // claims more names than the bound
  CHECK(mfd::validate(jt).code() == Errc::kBadSample);
  jt.joint_names_._length = 2;
  jt.points_._buffer = nullptr;
  CHECK(mfd::validate(jt).code() == Errc::kBadSample);

  mfd::msg::Intention in{};
  char model[] = "m";
  in.header_.frame_id_ = frame;
  in.model_id_ = model;
  double p2[2] = {0.5, 0.5};
  in.probabilities_ = {2, 2, p2, false};
  in.most_likely_ = 2;
  CHECK(mfd::validate(in).code() == Errc::kBadSample);
  in.most_likely_ = 1;
  CHECK(mfd::validate(in));

  mfd::msg::NodeStatus st{};
  char text[] = "";
  st.header_.frame_id_ = frame;
  st.model_id_ = model;
  st.message_ = text;
  st.state_ = 7;
  CHECK(mfd::validate(st).code() == Errc::kBadSample);
  st.state_ = 2;
  CHECK(mfd::validate(st));
}

TEST_CASE("entities that failed to be created report it and refuse work", "[dds][entities]") {
  mfd::Participant bad(-1);
  CHECK_FALSE(bad.valid());
  CHECK(bad.status().code() == Errc::kBadParameter);
  CHECK(contains(bad.status().message(), "domain id -1"));
  mfd::Participant bad2(mfd::kMaxDomainId + 1);
  CHECK_FALSE(bad2);

  mfd::Writer<PointStamped> w(bad, "rt/x", mfd::hand_qos());
  CHECK_FALSE(w.valid());
  CHECK(w.status().code() == Errc::kNotValid);
  mfd::PointStampedBuffer b;
  REQUIRE(b.fill(1, 2, 3, 4, "w"));
  CHECK(w.write(b.msg()).code() == Errc::kNotValid);
  CHECK(w.matched_readers() == 0);

  mfd::Reader<PointStamped> r;
  CHECK_FALSE(r.valid());
  CHECK(r.take().code() == Errc::kNotValid);
  CHECK(r.wait(0).code() == Errc::kNotValid);
  CHECK(r.count() == 0);

  // A broken configuration is an error, not a crash.
  constexpr int kDomain = 104;
  REQUIRE(mfd::set_loopback_env(kDomain));
  mfd::Participant broken(kDomain, "<CycloneDDS><Domain><General><NoSuchElement>1</NoSuchElement>");
  CHECK_FALSE(broken.valid());
  CHECK(broken.status().code() == Errc::kDdsError);

  // A bad QoS and a bad capacity are refused.
  mfd::Participant p = loopback_participant(kDomain);
  mfd::QosProfile q = mfd::QosProfile::reliable_latest(0);
  CHECK(mfd::Writer<PointStamped>(p, "rt/x", q).status().code() == Errc::kBadParameter);
  CHECK(mfd::Reader<PointStamped>(p, "rt/x", mfd::hand_qos(), 0).status().code() == Errc::kBadParameter);
  CHECK(mfd::Writer<PointStamped>(p, "", mfd::hand_qos()).status().code() == Errc::kNotValid);
}

TEST_CASE("in-process write/take: order, capacity, compaction, moves", "[dds][entities]") {
  constexpr int kDomain = 101;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Writer<PointStamped> w(p, "rt/test/local", mfd::QosProfile::reliable_latest(64));
  mfd::Reader<PointStamped> r(p, "rt/test/local", mfd::QosProfile::reliable_latest(64), 4);
  REQUIRE(w);
  REQUIRE(r);
  REQUIRE(w.wait_for_readers(1, 5 * kSecond));
  CHECK(r.capacity() == 4);
  mfd::PointStampedBuffer b;
  for (int i = 0; i < 10; ++i) {
    REQUIRE(b.fill(i, i, 0, 0, i % 2 ? "odd" : "even-frame"));
    REQUIRE(w.write(b.msg()));
  }
  std::vector<int> seqs;
  for (int k = 0; k < 3; ++k) {
    REQUIRE(r.take());
    CHECK(r.count() == (k < 2 ? 4u : 2u));
    for (std::size_t i = 0; i < r.count(); ++i) {
      seqs.push_back(r[i].header_.stamp_.sec_);
      CHECK(r.info(i).valid_data);
      CHECK(std::string(r[i].header_.frame_id_) == (r[i].header_.stamp_.sec_ % 2 ? "odd" : "even-frame"));
    }
  }
  REQUIRE(seqs.size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(seqs[static_cast<std::size_t>(i)] == i);
  REQUIRE(r.take());
  CHECK(r.count() == 0);
  CHECK(r.wait(10'000'000).code() == Errc::kTimeout);

  // Moved-to endpoints keep working; moved-from ones are not valid.
  mfd::Writer<PointStamped> w2 = std::move(w);
  CHECK_FALSE(w.valid());
  REQUIRE(w2.valid());
  mfd::Reader<PointStamped> r2(std::move(r));
  REQUIRE(r2.valid());
  REQUIRE(b.fill(42, 0, 0, 0, "x"));
  REQUIRE(w2.write(b.msg()));
  REQUIRE(r2.wait(5 * kSecond));
  REQUIRE(r2.take());
  REQUIRE(r2.count() == 1);
  CHECK(r2[0].header_.stamp_.sec_ == 42);

  // A writer's end shows as an invalid sample, which take() counts but does not return.
  { mfd::Writer<PointStamped> gone = std::move(w2); }
  bool saw_invalid = false;
  for (int k = 0; k < 200 && !saw_invalid; ++k) {
    (void)r2.wait(10'000'000);
    REQUIRE(r2.take());
    CHECK(r2.count() == 0);
    saw_invalid = r2.invalid_count() > 0;
  }
  CHECK(saw_invalid);
}

TEST_CASE("incompatible QoS: a reliable reader does not match a best-effort writer", "[dds][qos]") {
  constexpr int kDomain = 102;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Writer<PointStamped> w(p, "rt/test/qos", mfd::QosProfile::sensor_data());
  mfd::Reader<PointStamped> reliable(p, "rt/test/qos", mfd::QosProfile::reliable_latest());
  mfd::Reader<PointStamped> best_effort(p, "rt/test/qos", mfd::QosProfile::sensor_data());
  REQUIRE(w);
  REQUIRE(reliable);
  REQUIRE(best_effort);
  REQUIRE(best_effort.wait_for_writers(1, 5 * kSecond));
  for (int k = 0; k < 200 && reliable.incompatible_qos_count() == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(reliable.incompatible_qos_count() >= 1);
  CHECK(w.incompatible_qos_count() >= 1);
  CHECK(reliable.matched_writers() == 0);
  CHECK(w.matched_readers() == 1);
  // And the other way round is fine: a best-effort reader takes from a reliable writer.
  mfd::Writer<PointStamped> rw(p, "rt/test/qos", mfd::QosProfile::reliable_latest());
  REQUIRE(rw);
  CHECK(best_effort.wait_for_writers(2, 5 * kSecond));
  CHECK(reliable.wait_for_writers(1, 5 * kSecond));
}

TEST_CASE("WaitSet: tokens, timeout, interrupt", "[dds][waitset]") {
  constexpr int kDomain = 103;
  mfd::Participant p = loopback_participant(kDomain);
  mfd::Writer<PointStamped> wa(p, "rt/test/a", mfd::QosProfile::reliable_latest());
  mfd::Writer<PointStamped> wb(p, "rt/test/b", mfd::QosProfile::reliable_latest());
  mfd::Reader<PointStamped> ra(p, "rt/test/a", mfd::QosProfile::reliable_latest());
  mfd::Reader<PointStamped> rb(p, "rt/test/b", mfd::QosProfile::reliable_latest());
  REQUIRE(wa.wait_for_readers(1, 5 * kSecond));
  REQUIRE(wb.wait_for_readers(1, 5 * kSecond));
  mfd::WaitSet ws;
  REQUIRE(ws.valid());
  REQUIRE(ws.attach(ra, 1));
  REQUIRE(ws.attach(rb, 2));
  CHECK(ws.attach(ra, mfd::WaitSet::kInterrupted).code() == Errc::kBadParameter);

  std::intptr_t tokens[4];
  std::size_t n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(ws.wait(50'000'000, tokens, 4, n).code() == Errc::kTimeout);
  CHECK(std::chrono::steady_clock::now() - t0 >= std::chrono::milliseconds(45));
  CHECK(n == 0);

  mfd::PointStampedBuffer b;
  REQUIRE(b.fill(1, 0, 0, 0, "w"));
  REQUIRE(wb.write(b.msg()));
  REQUIRE(ws.wait(5 * kSecond, tokens, 4, n));
  REQUIRE(n == 1);
  CHECK(tokens[0] == 2);
  REQUIRE(rb.take());
  CHECK(rb.count() == 1);

  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ws.interrupt();
  });
  REQUIRE(ws.wait(5 * kSecond, tokens, 4, n));
  t.join();
  REQUIRE(n == 1);
  CHECK(tokens[0] == mfd::WaitSet::kInterrupted);
  CHECK(ws.wait(10'000'000, tokens, 4, n).code() == Errc::kTimeout);  // the interrupt was cleared

  REQUIRE(ws.detach(rb));
  REQUIRE(wb.write(b.msg()));
  CHECK(ws.wait(50'000'000, tokens, 4, n).code() == Errc::kTimeout);
}

TEST_CASE("participants of one domain in one process share it, the domain lives while any does", "[dds][entities]") {
  constexpr int kDomain = 105;
  REQUIRE(mfd::set_loopback_env(kDomain));
  const std::string cfg = mfd::loopback_config(kDomain);
  auto first = std::make_unique<mfd::Participant>(kDomain, cfg.c_str());
  mfd::Participant second(kDomain, cfg.c_str());
  mfd::Participant third(kDomain);  // no config: joins the same domain
  REQUIRE(first->valid());
  REQUIRE(second.valid());
  REQUIRE(third.valid());
  mfd::Writer<PointStamped> w(second, "rt/test/share", mfd::QosProfile::reliable_latest());
  mfd::Reader<PointStamped> r(third, "rt/test/share", mfd::QosProfile::reliable_latest());
  REQUIRE(w.wait_for_readers(1, 5 * kSecond));
  first.reset();  // the participant that created the domain goes first
  mfd::PointStampedBuffer b;
  REQUIRE(b.fill(5, 0, 0, 0, "w"));
  REQUIRE(w.write(b.msg()));
  REQUIRE(r.wait(5 * kSecond));
  REQUIRE(r.take());
  REQUIRE(r.count() == 1);
  CHECK(r[0].header_.stamp_.sec_ == 5);
}

TEST_CASE("message type names are the ROS 2 ones", "[dds][types]") {
  CHECK(std::string(mfd::MsgTraits<PointStamped>::descriptor()->m_typename) == "geometry_msgs::msg::dds_::PointStamped_");
  CHECK(std::string(mfd::MsgTraits<JointTrajectory>::descriptor()->m_typename) ==
        "trajectory_msgs::msg::dds_::JointTrajectory_");
  CHECK(std::string(mfd::MsgTraits<mfd::msg::Intention>::descriptor()->m_typename) ==
        "motionflow_msgs::msg::dds_::Intention_");
  CHECK(std::string(mfd::MsgTraits<mfd::msg::NodeStatus>::descriptor()->m_typename) ==
        "motionflow_msgs::msg::dds_::NodeStatus_");
  CHECK(std::string(mfd::MsgTraits<mfd::msg::Time>::descriptor()->m_typename) == "builtin_interfaces::msg::dds_::Time_");
  CHECK(std::string(mfd::MsgTraits<mfd::msg::Header>::descriptor()->m_typename) == "std_msgs::msg::dds_::Header_");
  CHECK(mfd::MsgTraits<mfd::msg::JointTrajectoryPoint>::descriptor()->m_nkeys == 0u);
  CHECK(mfd::MsgTraits<PointStamped>::descriptor()->m_nkeys == 0u);
  CHECK(std::string(mfd::MsgTraits<mfd::msg::Duration>::ros_type_name) == "builtin_interfaces/msg/Duration");
}

namespace {
// Serialised bytes (with the 4-byte encapsulation header) of the one sample in raw reader rd.
std::vector<unsigned char> take_cdr(dds_entity_t rd) {
  struct ddsi_serdata* sd = nullptr;
  dds_sample_info_t si;
  for (int k = 0; k < 500; ++k) {
    const dds_return_t n = dds_takecdr(rd, &sd, 1, &si, DDS_ANY_STATE);
    REQUIRE(n >= 0);
    if (n == 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(sd != nullptr);
  std::vector<unsigned char> bytes(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
  ddsi_serdata_unref(sd);
  return bytes;
}

void put4(std::vector<unsigned char>& v, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<unsigned char>(x >> (8 * i)));
}
void put8d(std::vector<unsigned char>& v, double d) {
  std::uint64_t x;
  std::memcpy(&x, &d, 8);
  for (int i = 0; i < 8; ++i) v.push_back(static_cast<unsigned char>(x >> (8 * i)));
}
void pad(std::vector<unsigned char>& v, std::size_t align) {  // offsets count after the 4-byte header
  while ((v.size() - 4) % align != 0) v.push_back(0);
}
}  // namespace

TEST_CASE("bytes on the wire are XCDR1 little-endian, laid out as ROS 2's CDR", "[dds][types][wire-format]") {
  constexpr int kDomain = 106;
  mfd::Participant p = loopback_participant(kDomain);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);

  {  // PointStamped{stamp {1, 2}, "ab", (1, 2, 3)}
    mfd::Topic<PointStamped> topic(p, "rt/test/cdr_point");
    REQUIRE(topic);
    mfd::Writer<PointStamped> w(topic, mfd::QosProfile::reliable_latest());
    const dds_entity_t rd = dds_create_reader(p.handle(), topic.handle(), q, nullptr);
    REQUIRE(rd > 0);
    REQUIRE(w.wait_for_readers(1, 5 * kSecond));
    char frame[] = "ab";
    PointStamped m{};
    m.header_.stamp_ = {1, 2u};
    m.header_.frame_id_ = frame;
    m.point_ = {1.0, 2.0, 3.0};
    REQUIRE(w.write(m));
    std::vector<unsigned char> want = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, options 0
    put4(want, 1);
    put4(want, 2);
    put4(want, 3);  // string length including the NUL
    want.insert(want.end(), {'a', 'b', 0});
    pad(want, 8);
    put8d(want, 1.0);
    put8d(want, 2.0);
    put8d(want, 3.0);
    CHECK(take_cdr(rd) == want);
    dds_delete(rd);
  }
  {  // JointTrajectory: 1 joint "a", 1 point, positions {0.5}, time_from_start {3, 4}
    mfd::Topic<JointTrajectory> topic(p, "rt/test/cdr_plan");
    REQUIRE(topic);
    mfd::Writer<JointTrajectory> w(topic, mfd::QosProfile::reliable_latest());
    const dds_entity_t rd = dds_create_reader(p.handle(), topic.handle(), q, nullptr);
    REQUIRE(rd > 0);
    REQUIRE(w.wait_for_readers(1, 5 * kSecond));
    const char* names[1] = {"a"};
    const double pos[1] = {0.5};
    const double tfs[1] = {3.000000004};
    mfd::PlanView v;
    v.joints = 1;
    v.points = 1;
    v.joint_names = names;
    v.positions = pos;
    v.time_from_start_s = tfs;
    auto b = std::make_unique<mfd::JointTrajectoryBuffer>();
    REQUIRE(b->fill(0.0, "", v));
    REQUIRE(w.write(b->msg()));
    std::vector<unsigned char> want = {0x00, 0x01, 0x00, 0x00};
    put4(want, 0);  // stamp.sec
    put4(want, 0);  // stamp.nanosec
    put4(want, 1);  // frame_id "" = length 1, one NUL
    want.push_back(0);
    pad(want, 4);
    put4(want, 1);  // joint_names: 1
    put4(want, 2);
    want.insert(want.end(), {'a', 0});
    pad(want, 4);
    put4(want, 1);  // points: 1
    put4(want, 1);  // positions: 1
    pad(want, 8);
    put8d(want, 0.5);
    put4(want, 0);  // velocities
    put4(want, 0);  // accelerations
    put4(want, 0);  // effort
    put4(want, 3);  // time_from_start.sec
    put4(want, 4);  // time_from_start.nanosec
    CHECK(take_cdr(rd) == want);
    dds_delete(rd);
  }
  dds_delete_qos(q);
}

TEST_CASE("RemoteWriters: writers of other participants on the watched topics, from discovery (D14)", "[dds][discovery]") {
  constexpr int kDomain = 107;
  REQUIRE(mfd::set_loopback_env(kDomain));
  const std::string cfg = mfd::loopback_config(kDomain);
  mfd::Participant mine(kDomain, cfg.c_str()), other(kDomain, cfg.c_str());
  REQUIRE(mine.valid());
  REQUIRE(other.valid());
  const char* topics[2] = {"rt/d14/intention", "rt/d14/status"};
  mfd::RemoteWriters rw(mine, topics, 2);
  INFO(rw.status().message());
  REQUIRE(rw.valid());
  const auto settles_at = [&](int n) {
    for (int i = 0; i < 200; ++i) {
      rw.refresh();
      if (rw.count() == n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  // Our own writers, a reader of the other participant and its writer on an unwatched topic:
  // none of them counts.
  mfd::Writer<mfd::msg::Intention> own(mine, topics[0], mfd::intention_qos());
  mfd::Reader<mfd::msg::Intention> their_reader(other, topics[0], mfd::intention_qos());
  mfd::Writer<mfd::msg::Intention> unwatched(other, "rt/d14/plan_elsewhere", mfd::intention_qos());
  REQUIRE(own.valid());
  REQUIRE(unwatched.valid());
  REQUIRE(own.wait_for_readers(1, 10 * kSecond).ok());  // the two participants discovered each other
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  rw.refresh();
  CHECK(rw.count() == 0);
  {
    // The other participant writes on a watched topic: counted, with its topic; gone when deleted.
    mfd::Writer<mfd::msg::NodeStatus> theirs(other, topics[1], mfd::status_qos());
    REQUIRE(theirs.valid());
    CHECK(settles_at(1));
    CHECK(std::string(rw.topic()) == topics[1]);
    mfd::Writer<mfd::msg::Intention> second(other, topics[0], mfd::intention_qos());
    CHECK(settles_at(2));
  }
  CHECK(settles_at(0));
  const char* too_many[5] = {"a", "b", "c", "d", "e"};
  CHECK_FALSE(mfd::RemoteWriters(mine, too_many, 5).valid());
}
