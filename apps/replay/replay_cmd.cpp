// `motionflow replay`: a motion-capture stand-in. Publishes the human hand of demonstrations
// (a demonstrations CSV) as geometry_msgs/PointStamped over DDS at their recorded rate (times
// scaled by 1 / --speed), stamped with the wall clock at publication (docs/node.md).
#include <CLI/CLI.hpp>

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "motionflow/dds/dds.hpp"
#include "motionflow/port/clock.hpp"
#include "motionflow/port/stop_signal.hpp"

namespace mfd = mf::dds;

namespace mf::apps {
namespace {

struct ReplayArgs {
  std::string csv;
  std::vector<std::string> demos;
  bool all = false;
  double speed = 1.0;
  bool loop = false;
  int domain = 0;
  std::string topic = mfd::kDefaultHandTopic;
  std::string frame_id = "base";
  int inject_bad = 0;
  double gap_s = 1.5;
  double wait_s = 10.0;
  double settle_s = 0.25;
  std::string log;
  bool loopback = false;
  std::string security;  // --security DIR ("" = none)
  bool verbose = false;
};

enum class Kind { kGood, kNan, kBackwards, kMalformed };
const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kGood: return "good";
    case Kind::kNan: return "nan";
    case Kind::kBackwards: return "backwards";
    case Kind::kMalformed: return "malformed";
  }
  return "?";
}

struct Item {
  int demo = 0;        // index into the selected demos
  int sample = 0;      // index into the demo
  double offset_s = 0; // wall time from the start of the pass
  Kind kind = Kind::kGood;
};

std::string dds_topic_name(const std::string& v) {
  std::string out;
  const mfd::Result r = mfd::dds_topic_name(v, &out);
  if (!r.ok()) throw Error("--topic '" + v + "': " + r.message());
  return out;
}

// Sleeps until monotonic time t_ns (absolute); false if a signal asked us to stop.
bool sleep_until(std::int64_t t_ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (!mf::port::stop_requested()) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) return true;
  }
  return false;
}

void run(const ReplayArgs& a) {
  if (!(a.speed > 0) || !std::isfinite(a.speed)) throw Error("--speed must be positive");
  if (a.all && !a.demos.empty()) throw Error("--all and --demo exclude each other");
  ReadOptions ro;
  ro.require_robot = false;
  const DemoSet set = read_demos_csv(a.csv, ro);
  std::vector<const Demo*> sel;
  if (a.demos.empty()) {
    for (const Demo& d : set.demos) sel.push_back(&d);
  } else {
    for (const std::string& id : a.demos) {
      const Demo* found = nullptr;
      for (const Demo& d : set.demos)
        if (d.id == id) found = &d;
      if (!found) throw Error("no demo '" + id + "' in " + a.csv + " (" + std::to_string(set.demos.size()) + " demos there)");
      sel.push_back(found);
    }
  }
  if (sel.empty()) throw Error(a.csv + " holds no demos");

  // Schedule of one pass: good samples at their recorded times / speed, a gap between demos.
  // A pass is at most kMaxPassS of wall time: a far-off stamp (t = 1e300) or a tiny --speed
  // would otherwise make the sleeps' nanosecond offsets overflow (no pacing at all).
  constexpr double kMaxPassS = 86400;
  std::vector<Item> items;
  double base = 0;
  for (std::size_t d = 0; d < sel.size(); ++d) {
    const Demo& dm = *sel[d];
    const double span = (dm.t.back() - dm.t.front()) / a.speed;
    if (!(base + a.gap_s + span <= kMaxPassS)) {
      char msg[256];
      std::snprintf(msg, sizeof msg, "demo '%s' spans %g s (at --speed %g: %g s of wall time): a pass longer than %g s is refused",
                    dm.id.c_str(), dm.t.back() - dm.t.front(), a.speed, span, kMaxPassS);
      throw Error(a.csv + ": " + msg);
    }
    if (d > 0) base += a.gap_s;
    for (std::size_t k = 0; k < dm.t.size(); ++k)
      items.push_back({static_cast<int>(d), static_cast<int>(k), base + (dm.t[k] - dm.t.front()) / a.speed, Kind::kGood});
    base = items.back().offset_s;
  }
  // Bad samples, spread evenly: bad b goes right after good sample floor((b + 1) G / (N + 1)).
  const std::size_t good_count = items.size();
  if (a.inject_bad > 0) {
    std::vector<Item> mixed;
    mixed.reserve(items.size() + static_cast<std::size_t>(a.inject_bad));
    const Kind kinds[3] = {Kind::kNan, Kind::kBackwards, Kind::kMalformed};
    int b = 0;
    for (std::size_t i = 0; i < items.size(); ++i) {
      mixed.push_back(items[i]);
      while (b < a.inject_bad &&
             static_cast<std::size_t>((static_cast<double>(b + 1) * static_cast<double>(good_count)) /
                                      static_cast<double>(a.inject_bad + 1)) <= i) {
        Item bad = items[i];
        bad.kind = kinds[b % 3];
        mixed.push_back(bad);
        ++b;
      }
    }
    items.swap(mixed);
  }

  const std::string topic = dds_topic_name(a.topic);
  // The log before DDS: a refused one costs no DDS start.
  std::FILE* log = nullptr;
  if (!a.log.empty()) {
    std::string err;
    log = open_stream_output(a.log, &err);
    if (!log) throw Error("--log: " + err);
    std::setvbuf(log, nullptr, _IOLBF, 0);
    std::fprintf(log, "pass,kind,demo,label,index,stamp,x,y,z\n");
  }

  // DDS.
  mfd::Participant p;  // CYCLONEDDS_URI kept, then loopback, then the secure profile
  std::string dds_error, dds_warnings;
  const int dds_code = mfd::open_tool_participant(a.domain, a.loopback, a.security.c_str(), &p, &dds_error, &dds_warnings);
  std::fputs(mf::dds::warning_lines("motionflow replay", dds_warnings).c_str(), stderr);
  if (dds_code) throw Error(dds_error, dds_code);
  mfd::Writer<mfd::msg::PointStamped> w(p, topic.c_str(), mfd::hand_qos());
  if (!w) throw Error("writer on '" + topic + "': " + w.status().message(), 3);

  mf::port::install_stop_signals();

  if (a.wait_s > 0) {
    const mfd::Result r = w.wait_for_readers(1, static_cast<std::int64_t>(a.wait_s * 1e9));
    if (!r.ok())
      std::fprintf(stderr, "motionflow replay: warning: no reader on '%s' within %.1f s; publishing anyway\n",
                   topic.c_str(), a.wait_s);
    else if (a.settle_s > 0)  // the reader may learn of this writer a little after we learnt of it
      sleep_until(mf::port::monotonic_ns() + static_cast<std::int64_t>(a.settle_s * 1e9));
  }
  std::printf("motionflow replay: publishing %zu demos (%zu samples per pass) on '%s', domain %d, speed %g\n",
              sel.size(), good_count, topic.c_str(), a.domain, a.speed);
  std::fflush(stdout);

  mfd::PointStampedBuffer buf;
  std::size_t sent[4] = {0, 0, 0, 0};
  std::size_t write_errors = 0;
  double last_good = std::numeric_limits<double>::quiet_NaN();
  const std::int64_t t_begin = mf::port::monotonic_ns();
  int pass = 0, passes = 0;  // index of the current pass; passes started
  for (; !mf::port::stop_requested(); ++pass) {
    ++passes;
    const std::int64_t t0 = mf::port::monotonic_ns();
    int demo_seen = -1;
    for (const Item& it : items) {
      if (pass > 0 && it.kind != Kind::kGood) continue;  // bad samples in the first pass only
      if (!sleep_until(t0 + static_cast<std::int64_t>(it.offset_s * 1e9))) break;
      const Demo& dm = *sel[static_cast<std::size_t>(it.demo)];
      const Eigen::Vector3d& h = dm.h[static_cast<std::size_t>(it.sample)];
      if (a.verbose && it.demo != demo_seen) {
        std::printf("motionflow replay: demo %s (%s), %zu samples\n", dm.id.c_str(), dm.label.c_str(), dm.t.size());
        std::fflush(stdout);
      }
      demo_seen = it.demo;
      const double now = mf::port::realtime_s();
      double stamp = now;
      if (it.kind == Kind::kBackwards) stamp = (std::isfinite(last_good) ? last_good : now) - 0.05;
      if (const mfd::Result r = buf.fill(stamp, h.x(), h.y(), h.z(), a.frame_id.c_str()); !r.ok())
        throw Error(std::string("sample: ") + r.message());
      mfd::msg::PointStamped m = buf.msg();
      if (it.kind == Kind::kNan) m.point_.y_ = std::numeric_limits<double>::quiet_NaN();
      if (it.kind == Kind::kMalformed) m.header_.stamp_.nanosec_ = 1500000000u;  // not a valid ROS 2 time
      if (!w.write(m).ok()) ++write_errors;
      if (it.kind == Kind::kGood) last_good = stamp;
      ++sent[static_cast<int>(it.kind)];
      if (log) {
        char st[48];
        mfd::format_time(m.header_.stamp_, st, sizeof st);
        std::fprintf(log, "%d,%s,%s,%s,%d,%s,%.9g,%.9g,%.9g\n", pass, kind_name(it.kind), csv_field(dm.id).c_str(),
                     csv_field(dm.label).c_str(), it.sample, st, m.point_.x_, m.point_.y_, m.point_.z_);
      }
    }
    if (!a.loop) break;
    if (!sleep_until(mf::port::monotonic_ns() + static_cast<std::int64_t>(a.gap_s * 1e9))) break;
  }
  if (log) std::fclose(log);
  const double secs = static_cast<double>(mf::port::monotonic_ns() - t_begin) * 1e-9;
  const std::size_t bad = sent[1] + sent[2] + sent[3];
  std::printf("motionflow replay: sent %zu samples (%zu good, %zu bad: %zu nan, %zu backwards, %zu malformed) from "
              "%zu demos in %d pass%s, %.2f s, on '%s' (domain %d)%s%s\n",
              sent[0] + bad, sent[0], bad, sent[1], sent[2], sent[3], sel.size(), passes,
              passes == 1 ? "" : "es", secs, topic.c_str(), a.domain,
              mf::port::stop_requested() ? ", stopped by a signal" : "",
              write_errors ? (", " + std::to_string(write_errors) + " write errors").c_str() : "");
  std::fflush(stdout);
}

}  // namespace

void register_replay_command(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* sub = app.add_subcommand(
      "replay",
      "Publish the human hand of demonstrations (demonstrations CSV) as geometry_msgs/PointStamped over DDS at "
      "their recorded rate, stamped with the wall clock: a motion-capture stand-in for motionflow-node "
      "(docs/node.md)");
  name_errors(sub, 2);  // "motionflow <name>: error: ...", exit 2
  sub->add_option("demos", a->csv, "demonstrations CSV")->required()->type_name("DEMOS.csv");
  sub->add_option("--demo", a->demos, "demo id to play (repeatable, played in the given order; default: all)")
      ->type_name("ID");
  sub->add_flag("--all", a->all, "play every demo of the file in file order (the default)");
  sub->add_option("--speed", a->speed, "play X times faster than recorded")->capture_default_str()->type_name("X");
  sub->add_flag("--loop", a->loop, "start again after the last demo, until SIGINT");
  sub->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, mfd::kMaxDomainId));
  sub->add_option("--topic", a->topic, "DDS topic (rt/...) or ROS 2 topic name")->capture_default_str();
  sub->add_option("--frame-id", a->frame_id, "header.frame_id of the samples")->capture_default_str();
  sub->add_option("--inject-bad", a->inject_bad,
                  "also publish N bad samples spread over the first pass, cycling NaN coordinate, time going "
                  "backwards (50 ms before the previous sample), nanosec >= 1e9")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--gap", a->gap_s, "pause between demos, s (wall time, not scaled by --speed)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  sub->add_option("--wait", a->wait_s, "wait up to S s for a matched reader before starting (0 = do not wait)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  sub->add_option("--settle", a->settle_s,
                  "after a reader matched, wait S s more (discovery completes in both directions)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 60.0));
  sub->add_option("--log", a->log, "write every sent sample to FILE (CSV: pass,kind,demo,label,index,stamp,x,y,z); an existing regular FILE is "
                  "overwritten, a symlink or any other kind of file is refused")
      ->type_name("FILE");
  sub->add_flag("--loopback", a->loopback, "add the loopback-only Cyclone DDS configuration to CYCLONEDDS_URI's");
  sub->add_option("--security", a->security,
                  "DDS Security with the files in DIR (as toolchains/make-security.sh writes them; docs/transport.md)")
      ->type_name("DIR");
  sub->add_flag("-v,--verbose", a->verbose, "print each demo as it starts");
  sub->callback([a]() { run(*a); });
}

}  // namespace mf::apps
