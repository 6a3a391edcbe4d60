// mf_dds_pingpong: round-trip latency over Cyclone DDS on loopback, two processes.
//
// The process forks before any DDS call: the child echoes every "ping" sample back on "pong";
// the parent sends one ping at a time, waits for its echo and records the round trip.
// Traffic stays on 127.0.0.1 (the loopback configuration is forced into CYCLONEDDS_URI and
// handed to the participants).
//
//   mf_dds_pingpong [--domain N] [--count N] [--warmup N] [--type point|plan]
//                   [--qos reliable|best_effort] [--security DIR]
// --security DIR: DIR is what toolchains/make-security.sh made; the ping side runs with the
// secure profile DIR/bench, the echo side with DIR/bench-peer (allowed on rt/motionflow/bench/*).
// The ping side also prints how long its participant took from creation to matching both
// endpoints (discovery, and with security the authentication handshake).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "motionflow/dds/dds.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace mfd = mf::dds;

struct Options {
  int domain = 231;
  int count = 1000;
  int warmup = 100;
  std::string type = "point";
  std::string qos = "reliable";
  std::string security;  // --security DIR ("" = none)
};

constexpr std::int32_t kStop = -1;  // header.stamp.sec of the message that ends the pong side
constexpr int kPlanJoints = 7;      // SbcCapacity: 7 joints, 50 steps
constexpr int kPlanPoints = 50;

mfd::QosProfile profile(const Options& o) {
  return o.qos == "best_effort" ? mfd::QosProfile::sensor_data(16) : mfd::QosProfile::reliable_latest(16);
}

// The echo side: runs until the stop message or 10 s without data.
template <typename T>
int pong(const Options& o, const std::string& config) {
  mfd::Participant p(o.domain, config.c_str());
  mfd::Reader<T> in(p, "rt/motionflow/bench/ping", profile(o), 16);
  mfd::Writer<T> out(p, "rt/motionflow/bench/pong", profile(o));
  if (!in || !out) {
    std::fprintf(stderr, "pong: %s %s\n", in.status().message(), out.status().message());
    return 1;
  }
  // Echo only once the ping side's reader is matched, or the first echoes could go nowhere.
  if (!out.wait_for_readers(1, 10'000'000'000LL) || !in.wait_for_writers(1, 10'000'000'000LL)) return 1;
  for (;;) {
    if (!in.wait(10'000'000'000LL)) return 2;
    if (!in.take()) return 3;
    for (std::size_t i = 0; i < in.count(); ++i) {
      if (in[i].header_.stamp_.sec_ == kStop) return 0;
      (void)out.write(in[i]);
    }
  }
}

void set_seq(mfd::PointStampedBuffer& b, std::int32_t seq) {
  (void)b.fill(static_cast<double>(seq), 0.1, 0.2, 0.3, "world");
}

template <typename T, typename Buf>
int ping(const Options& o, const std::string& config, Buf& buf, void (*set)(Buf&, std::int32_t)) {
  const auto created = Clock::now();
  mfd::Participant p(o.domain, config.c_str());
  mfd::Writer<T> out(p, "rt/motionflow/bench/ping", profile(o));
  mfd::Reader<T> in(p, "rt/motionflow/bench/pong", profile(o), 16);
  if (!out || !in) {
    std::fprintf(stderr, "ping: %s %s\n", out.status().message(), in.status().message());
    return 1;
  }
  if (!out.wait_for_readers(1, 10'000'000'000LL) || !in.wait_for_writers(1, 10'000'000'000LL)) {
    std::fprintf(stderr, "ping: no pong side within 10 s\n");
    return 1;
  }
  const double match_ms = std::chrono::duration<double, std::milli>(Clock::now() - created).count();
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(o.count));
  int lost = 0;
  const int total = o.warmup + o.count;
  for (int i = 0; i < total; ++i) {
    set(buf, i);
    const auto t0 = Clock::now();
    if (!out.write(buf.msg())) {
      ++lost;
      continue;
    }
    bool got = false;
    while (!got) {
      if (!in.wait(1'000'000'000LL)) break;  // 1 s: count it lost
      (void)in.take();
      for (std::size_t k = 0; k < in.count(); ++k)
        if (in[k].header_.stamp_.sec_ == i) got = true;
    }
    const auto t1 = Clock::now();
    if (!got) {
      ++lost;
      continue;
    }
    if (i >= o.warmup) rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  set(buf, kStop);
  for (int k = 0; k < 3; ++k) (void)out.write(buf.msg());
  if (rtt_us.empty()) {
    std::fprintf(stderr, "ping: no round trip completed\n");
    return 1;
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  auto pct = [&](double q) {
    const std::size_t idx = static_cast<std::size_t>(q * static_cast<double>(rtt_us.size() - 1) + 0.5);
    return rtt_us[std::min(idx, rtt_us.size() - 1)];
  };
  double sum = 0;
  for (double v : rtt_us) sum += v;
  std::printf("mf_dds_pingpong: type=%s qos=%s domain=%d security=%s round trips=%zu lost=%d\n", o.type.c_str(),
              o.qos.c_str(), o.domain, o.security.empty() ? "off" : o.security.c_str(), rtt_us.size(), lost);
  std::printf("  participant created -> both endpoints matched: %.1f ms\n", match_ms);
  std::printf("  round trip us: min %.1f  median %.1f  mean %.1f  p90 %.1f  p99 %.1f  max %.1f\n", rtt_us.front(),
              pct(0.5), sum / static_cast<double>(rtt_us.size()), pct(0.9), pct(0.99), rtt_us.back());
  return lost == 0 ? 0 : 4;
}

struct PlanBuf {
  std::unique_ptr<mfd::JointTrajectoryBuffer> b = std::make_unique<mfd::JointTrajectoryBuffer>();
  std::vector<double> pos = std::vector<double>(kPlanJoints * kPlanPoints, 0.25);
  std::vector<double> vel = std::vector<double>(kPlanJoints * kPlanPoints, 0.5);
  const char* names[kPlanJoints] = {"right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"};
  const mfd::msg::JointTrajectory& msg() const { return b->msg(); }
};

void set_plan_seq(PlanBuf& pb, std::int32_t seq) {
  mfd::PlanView v;
  v.joints = kPlanJoints;
  v.points = kPlanPoints;
  v.joint_names = pb.names;
  v.positions = pb.pos.data();
  v.velocities = pb.vel.data();
  v.dt_s = 0.04;
  (void)pb.b->fill(static_cast<double>(seq), "base", v);
}

int usage() {
  std::fprintf(stderr,
               "usage: mf_dds_pingpong [--domain N] [--count N] [--warmup N] [--type point|plan] "
               "[--qos reliable|best_effort] [--security DIR]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--domain" && has_value) o.domain = std::atoi(argv[++i]);
    else if (a == "--count" && has_value) o.count = std::atoi(argv[++i]);
    else if (a == "--warmup" && has_value) o.warmup = std::atoi(argv[++i]);
    else if (a == "--type" && has_value) o.type = argv[++i];
    else if (a == "--qos" && has_value) o.qos = argv[++i];
    else if (a == "--security" && has_value) o.security = argv[++i];
    else return usage();
  }
  if (o.domain < 1 || o.domain > mfd::kMaxDomainId || o.count < 1 || o.warmup < 0 ||
      (o.type != "point" && o.type != "plan") || (o.qos != "reliable" && o.qos != "best_effort"))
    return usage();

  // Loopback only, for this process and the child, before anything touches DDS.
  if (!mfd::set_loopback_env(o.domain)) return 1;
  std::string config = mfd::loopback_config(o.domain), peer_config = config;
  if (!o.security.empty()) {
    std::string sec[2];
    const char* who[2] = {"/bench", "/bench-peer"};
    for (int k = 0; k < 2; ++k) {
      mfd::SecurityFiles files;
      mfd::Result r = mfd::security_files_in((o.security + who[k]).c_str(), &files);
      if (r) r = mfd::security_config(files, &sec[k]);
      if (!r) {
        std::fprintf(stderr, "mf_dds_pingpong: %s\n", r.message());
        return 1;
      }
    }
    config += "," + sec[0];
    peer_config += "," + sec[1];
  }

  std::fflush(nullptr);
  const pid_t child = fork();
  if (child < 0) {
    std::perror("fork");
    return 1;
  }
  if (child == 0) {
    const int rc = o.type == "plan" ? pong<mfd::msg::JointTrajectory>(o, peer_config)
                                : pong<mfd::msg::PointStamped>(o, peer_config);
    std::fflush(nullptr);
    _exit(rc);
  }

  int rc = 0;
  if (o.type == "plan") {
    PlanBuf pb;
    rc = ping<mfd::msg::JointTrajectory>(o, config, pb, &set_plan_seq);
  } else {
    mfd::PointStampedBuffer b;
    rc = ping<mfd::msg::PointStamped>(o, config, b, &set_seq);
  }

  // Reap the child: it stops on the stop message or after its own 10 s timeout.
  int status = 0;
  for (int k = 0; k < 150; ++k) {
    if (waitpid(child, &status, WNOHANG) == child) return rc;
    usleep(100'000);
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return rc;
}
