// End to end over a real Cyclone DDS on loopback only: motionflow-node, `motionflow record` and
// `motionflow replay` as separate processes, one DDS domain per test case (150-159, 180; the secure
// profile's cases 154-156, the burst 157, two writers 158), every
// process with CYCLONEDDS_URI = the loopback-only configuration of its domain (and --loopback).
//
// Waits are on conditions (files the recorder flushes every 100 ms) with generous deadlines, so
// a loaded 2-core machine only makes the tests slower. Children die with the driver
// (PR_SET_PDEATHSIG) and are killed at the end of each test case.
//
// The demos replayed are chosen by an offline run of the controller's recognizer on the test
// demos (at the replay speed): for each mode the first demo recognised correctly with a margin,
// so the tests do not depend on the exact numbers of the fixture model.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "dds/loopback_capture.hpp"
#include "e2e_support.hpp"
#include "motionflow/dds/loopback.hpp"
#include "motionflow/dds/security.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/recognizer.hpp"
#include "node/node_fixture.hpp"

using namespace mf::e2e;

namespace {

using mf::controller::test::fixture;
using mf::controller::test::fixture_model_path;
const std::string kDemos = mf::controller::test::fixture_demos_path();

struct Pick {
  std::string id, label;
};

// For each mode, the first test demo that the recognizer labels correctly, with a margin of
// 0.05 over the runner-up, when played at `speed`.
std::vector<Pick> pick_demos(double speed) {
  const mf::controller::test::Fixture& L = fixture();
  auto rec = std::make_unique<mf::Recognizer<mf::SbcDouble>>();
  REQUIRE(rec->bind(L.model) == mf::Status::kOk);
  std::vector<Pick> out;
  std::set<std::string> have;
  for (const mf::apps::Demo& d : L.demos.demos) {
    if (have.count(d.label)) continue;
    rec->reset();
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      const double x[3] = {d.h[k].x(), d.h[k].y(), d.h[k].z()};
      rec->push(1.7e9 + (d.t[k] - d.t.front()) / speed, x);
    }
    const int b = rec->most_likely();
    if (b < 0 || d.label != L.model.cluster_label(b)) continue;
    double second = 0;
    for (int k = 0; k < rec->clusters(); ++k)
      if (k != b) second = std::max(second, static_cast<double>(rec->descriptor()[k]));
    if (static_cast<double>(rec->descriptor()[b]) - second < 0.05) continue;
    out.push_back({d.id, d.label});
    have.insert(d.label);
  }
  return out;
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

struct Sent {
  std::vector<std::string> stamps;  // good samples, in order
  std::vector<std::string> demo;    // their demo ids
  std::vector<std::string> label;
  std::vector<double> x, y, z;
  std::size_t bad = 0;
};

Sent read_sent(const std::string& path) {
  const Csv c = read_csv(path);
  Sent s;
  const int kind = c.col("kind"), demo = c.col("demo"), label = c.col("label"), stamp = c.col("stamp");
  REQUIRE(kind >= 0);
  for (const auto& r : c.rows) {
    if (r[static_cast<std::size_t>(kind)] != "good") {
      ++s.bad;
      continue;
    }
    s.stamps.push_back(r[static_cast<std::size_t>(stamp)]);
    s.demo.push_back(r[static_cast<std::size_t>(demo)]);
    s.label.push_back(r[static_cast<std::size_t>(label)]);
    s.x.push_back(std::stod(r[6]));
    s.y.push_back(std::stod(r[7]));
    s.z.push_back(std::stod(r[8]));
  }
  return s;
}

// One test case's processes: the node and the recorder (started and seen to talk), replays.
class Session {
 public:
  /// security: a directory made by toolchains/make-security.sh: the node, the recorder and
  /// replay() then run with --security security/{node,record,replay} ("" = no security).
  explicit Session(int domain, const std::vector<std::string>& node_args = {}, const std::string& security = "")
      : domain_(domain), security_(security) {
    REQUIRE(mf::dds::set_loopback_env(domain).ok());  // inherited by every child
    dir_ = std::string(MF_TEST_TMP_DIR) + "/e2e-" + std::to_string(domain);
    make_clean_dir(dir_);
    std::vector<std::string> n = {MF_NODE_EXE, "--model", fixture_model_path(), "--domain", std::to_string(domain),
                                  "--loopback", "--verbose"};
    n.insert(n.end(), node_args.begin(), node_args.end());
    std::vector<std::string> r = {MF_TOOL_EXE, "record", "--out", dir_ + "/rec", "--domain", std::to_string(domain),
                                  "--loopback", "--model", fixture_model_path()};
    if (!security.empty()) {
      n.insert(n.end(), {"--security", security + "/node"});
      r.insert(r.end(), {"--security", security + "/record"});
    }
    node_ = std::make_unique<Proc>(n, dir_ + "/node.log");
    rec_ = std::make_unique<Proc>(r, dir_ + "/record.log");
    REQUIRE(node_->started());
    REQUIRE(rec_->started());
    // The recorder has the node's (latched) status: both are up and matched.
    const bool up = wait_for([this] { return csv_rows(status_csv()) >= 1 || !node_->running(); }, 90);
    INFO("node log:\n" << node_->log() << "\nrecord log:\n" << rec_->log());
    REQUIRE(up);
    REQUIRE(node_->running());
  }
  ~Session() = default;

  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string status_csv() const { return dir_ + "/rec/status.csv"; }
  std::string intentions_csv() const { return dir_ + "/rec/intentions.csv"; }
  std::string plans_csv() const { return dir_ + "/rec/plans.csv"; }
  Proc& node() { return *node_; }

  std::vector<std::string> replay_args(const std::vector<std::string>& extra, const std::string& sent_log) const {
    std::vector<std::string> a = {MF_TOOL_EXE, "replay", kDemos, "--domain", std::to_string(domain_), "--loopback",
                                  "--log", sent_log, "--wait", "60", "--settle", "1"};
    if (!security_.empty()) a.insert(a.end(), {"--security", security_ + "/replay"});
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  /// Runs a replay to its end; its exit code.
  int replay(const std::vector<std::string>& extra, const std::string& sent_log, double timeout_s = 180) {
    Proc p(replay_args(extra, sent_log), sent_log + ".out");
    const int rc = p.wait(timeout_s);
    INFO("replay output:\n" << p.log());
    CHECK(rc == 0);
    return rc;
  }

  /// The last status row, as fields (empty if none).
  std::vector<std::string> last_status() const {
    const Csv c = read_csv(status_csv());
    return c.rows.empty() ? std::vector<std::string>() : c.rows.back();
  }

  /// Stops the node (SIGINT: exit 0 with the summary), lets its final status reach the
  /// recorder, stops the recorder.
  void finish() {
    const int node_rc = node_->stop(SIGINT, 60);
    const std::string nlog = node_->log();
    INFO("node log:\n" << nlog);
    CHECK(node_rc == 0);
    CHECK(nlog.find("cycle times over the run") != std::string::npos);
    wait_for([this] {
      const auto s = last_status();
      return !s.empty() && s.back().find("shutting down") != std::string::npos;
    }, 10);
    const int rec_rc = rec_->stop(SIGINT, 30);
    INFO("record log:\n" << rec_->log());
    CHECK(rec_rc == 0);
  }

 private:
  int domain_;
  std::string security_;
  std::string dir_;
  std::unique_ptr<Proc> node_, rec_;
};

struct IntentionRow {
  double recv = 0, stamp = 0;
  std::uint32_t seq = 0, sample_count = 0;
  int most_likely = -1;
  std::string label;
  std::vector<double> p;
};

std::map<std::string, IntentionRow> intentions_by_stamp(const std::string& path, std::size_t* rows = nullptr) {
  const Csv c = read_csv(path);
  std::map<std::string, IntentionRow> m;
  const int p0 = c.col("p0");
  for (const auto& r : c.rows) {
    IntentionRow x;
    x.recv = std::stod(r[0]);
    x.stamp = std::stod(r[1]);
    x.seq = static_cast<std::uint32_t>(std::stoul(r[2]));
    x.sample_count = static_cast<std::uint32_t>(std::stoul(r[3]));
    x.most_likely = std::stoi(r[4]);
    x.label = r[5];
    for (std::size_t k = static_cast<std::size_t>(p0); p0 >= 0 && k < r.size(); ++k) x.p.push_back(std::stod(r[k]));
    m[r[1]] = x;
  }
  if (rows) *rows = c.rows.size();
  return m;
}

bool all_present(const std::map<std::string, IntentionRow>& m, const std::vector<std::string>& stamps) {
  for (const std::string& s : stamps)
    if (!m.count(s)) return false;
  return true;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  std::size_t r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  if (r < 1) r = 1;
  return v[std::min(r, v.size()) - 1];
}

// Plan stamps (one per plan) from plans.csv.
std::vector<double> plan_stamps(const std::string& path) {
  const Csv c = read_csv(path);
  std::vector<double> out;
  std::string last_plan;
  const int pc = c.col("plan");
  for (const auto& r : c.rows) {
    if (pc < 0 || r[static_cast<std::size_t>(pc)] == last_plan) continue;
    last_plan = r[static_cast<std::size_t>(pc)];
    out.push_back(std::stod(r[1]));
  }
  return out;
}

// Waits (up to 60 s) until the recorder has an intention for every sample sent; ints = them.
bool intentions_for_all(const Session& s, const Sent& sent, std::map<std::string, IntentionRow>* ints) {
  return wait_for([&] {
    *ints = intentions_by_stamp(s.intentions_csv());
    return all_present(*ints, sent.stamps);
  }, 60);
}

// A fresh secure profile (toolchains/make-security.sh) in the build dir's `name`: one per test
// case (ctest runs them in parallel).
std::string make_security(const std::string& name) {
  const std::string dir = std::string(MF_TEST_TMP_DIR) + "/" + name;
  const std::string cmd =
      "rm -rf '" + dir + "' && bash '" MF_SOURCE_DIR "/toolchains/make-security.sh' '" + dir + "' >/dev/null";
  INFO(cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dir;
}

}  // namespace

TEST_CASE("e2e: an intention for every sample, the demo's mode recognised, a plan within its period", "[e2e]") {
  const double speed = 2;
  const std::vector<Pick> picks = pick_demos(speed);
  REQUIRE(picks.size() >= 2);
  Session s(150);
  std::vector<std::string> extra = {"--speed", num(speed), "--gap", "1.5"};
  for (const Pick& p : picks) {
    extra.push_back("--demo");
    extra.push_back(p.id);
  }
  const std::string sent_path = s.path("sent.csv");
  s.replay(extra, sent_path);
  const Sent sent = read_sent(sent_path);
  REQUIRE(sent.stamps.size() > 20 * picks.size());
  REQUIRE(sent.bad == 0);

  // (1) Every sample gets an intention (matched by stamp), and nothing else does.
  std::map<std::string, IntentionRow> ints;
  const bool all = wait_for([&] {
    ints = intentions_by_stamp(s.intentions_csv());
    return all_present(ints, sent.stamps);
  }, 60);
  std::size_t rows = 0;
  ints = intentions_by_stamp(s.intentions_csv(), &rows);
  CHECK(all);
  CHECK(rows == sent.stamps.size());
  CHECK(ints.size() == sent.stamps.size());
  // Sequence numbers without gaps: no intention lost.
  std::vector<std::uint32_t> seqs;
  for (const auto& kv : ints) seqs.push_back(kv.second.seq);
  std::sort(seqs.begin(), seqs.end());
  for (std::size_t i = 0; i < seqs.size(); ++i) CHECK(seqs[i] == i + 1);

  // (2) The most likely cluster at the end of each demo is the demo's mode, and the node's
  // posterior is the offline recognizer's on the very samples that went over the wire.
  const mf::controller::test::Fixture& L = fixture();
  auto rec = std::make_unique<mf::Recognizer<mf::SbcDouble>>();
  REQUIRE(rec->bind(L.model) == mf::Status::kOk);
  std::vector<double> latency_ms;
  for (const Pick& p : picks) {
    rec->reset();
    std::string last;
    std::size_t first_index = sent.stamps.size(), n = 0;
    for (std::size_t i = 0; i < sent.stamps.size(); ++i) {
      if (sent.demo[i] != p.id) continue;
      if (first_index == sent.stamps.size()) first_index = i;
      ++n;
      const double x[3] = {sent.x[i], sent.y[i], sent.z[i]};
      rec->push(ints.count(sent.stamps[i]) ? ints[sent.stamps[i]].stamp : std::stod(sent.stamps[i]), x);
      last = sent.stamps[i];
    }
    REQUIRE(ints.count(last));
    const IntentionRow& end = ints[last];
    INFO("demo " << p.id);
    CHECK(end.label == p.label);
    CHECK(end.sample_count == n);
    CHECK(ints[sent.stamps[first_index]].sample_count == 1);  // a new motion per demo (gap > hold)
    REQUIRE(end.p.size() == static_cast<std::size_t>(rec->clusters()));
    for (int k = 0; k < rec->clusters(); ++k) CHECK(end.p[static_cast<std::size_t>(k)] == Approx(rec->descriptor()[k]).margin(2e-6));
  }
  for (const auto& kv : ints) latency_ms.push_back((kv.second.recv - kv.second.stamp) * 1e3);

  // (3) A plan arrives within replan period (2 s) + 1 s slack of each motion's start.
  const std::vector<double> plans = plan_stamps(s.plans_csv());
  CHECK(!plans.empty());
  for (const Pick& p : picks) {
    double first = 0;
    for (std::size_t i = 0; i < sent.stamps.size(); ++i)
      if (sent.demo[i] == p.id) {
        first = std::stod(sent.stamps[i]);
        break;
      }
    const bool planned = std::any_of(plans.begin(), plans.end(), [&](double t) { return t >= first && t <= first + 3.0; });
    INFO("demo " << p.id << " starts at " << num(first));
    CHECK(planned);
  }
  const std::vector<std::string> st = s.last_status();
  REQUIRE(st.size() > 7);
  CHECK(st[6] == "0");  // rejected
  std::printf("e2e latency hand sample -> intention over %zu samples (speed %g): median %.3f ms, p99 %.3f ms, "
              "max %.3f ms\n",
              latency_ms.size(), speed, quantile(latency_ms, 0.5), quantile(latency_ms, 0.99),
              quantile(latency_ms, 1.0));
  s.finish();
}

TEST_CASE("e2e: a replay killed mid-demo and started again is picked up", "[e2e]") {
  const std::vector<Pick> picks = pick_demos(2);
  REQUIRE(picks.size() >= 2);
  Session s(151);
  // First publisher: plays a demo over and over; killed (SIGKILL) once the node is busy with it.
  const std::string sent_a = s.path("sent-a.csv");
  {
    Proc a(s.replay_args({"--speed", "2", "--loop", "--gap", "0.2", "--demo", picks[0].id}, sent_a), sent_a + ".out");
    const bool busy = wait_for([&] { return csv_rows(s.intentions_csv()) >= 15 || !a.running(); }, 90);
    INFO("replay output:\n" << a.log());
    REQUIRE(busy);
    REQUIRE(a.running());
    a.signal(SIGKILL);
    CHECK(a.wait(30) == 128 + SIGKILL);
  }
  // The node notices the silence: HOLDING in its status.
  const bool holding = wait_for([&] {
    const auto st = s.last_status();
    return st.size() > 3 && st[3] == "HOLDING";
  }, 30);
  CHECK(holding);
  // Second publisher (a new process, a new DDS participant and writer), another mode.
  const std::string sent_b = s.path("sent-b.csv");
  s.replay({"--speed", "2", "--demo", picks[1].id}, sent_b);
  const Sent a = read_sent(sent_a), b = read_sent(sent_b);
  REQUIRE(!b.stamps.empty());
  std::map<std::string, IntentionRow> ints;
  const bool resumed = wait_for([&] {
    ints = intentions_by_stamp(s.intentions_csv());
    return all_present(ints, b.stamps);
  }, 60);
  CHECK(resumed);
  CHECK(all_present(ints, a.stamps));
  // A killed replay may have sent one sample it had no time to log.
  CHECK(ints.size() >= a.stamps.size() + b.stamps.size());
  CHECK(ints.size() <= a.stamps.size() + b.stamps.size() + 1);
  REQUIRE(ints.count(b.stamps.front()));
  CHECK(ints[b.stamps.front()].sample_count == 1);  // after the hold: a new motion
  CHECK(ints[b.stamps.back()].label == picks[1].label);
  const auto st = s.last_status();
  REQUIRE(st.size() > 7);
  CHECK(st[6] == "0");
  s.finish();
}

TEST_CASE("e2e: bad samples over the wire are rejected and counted - intentions still match", "[e2e]") {
  const std::vector<Pick> picks = pick_demos(2);
  REQUIRE(!picks.empty());
  Session s(152);
  const int n_bad = 6;
  const std::string sent_path = s.path("sent.csv");
  s.replay({"--speed", "2", "--inject-bad", std::to_string(n_bad), "--demo", picks[0].id}, sent_path);
  const Sent sent = read_sent(sent_path);
  CHECK(sent.bad == static_cast<std::size_t>(n_bad));
  std::map<std::string, IntentionRow> ints;
  const bool all = wait_for([&] {
    ints = intentions_by_stamp(s.intentions_csv());
    return all_present(ints, sent.stamps);
  }, 60);
  CHECK(all);
  CHECK(ints.size() == sent.stamps.size());
  // The node's status (1 Hz and on state changes) reports the rejections, per reason in its
  // message, once it has received everything that was sent.
  const std::size_t sent_total = sent.stamps.size() + static_cast<std::size_t>(n_bad);
  std::vector<std::string> st;
  const bool counted = wait_for([&] {
    st = s.last_status();
    return st.size() > 20 && std::stoull(st[5]) >= sent_total;
  }, 30);
  REQUIRE(counted);
  CHECK(std::stoull(st[5]) == sent_total);  // received
  CHECK(std::stoull(st[6]) == static_cast<unsigned long long>(n_bad));
  INFO("status message: " << st[20]);
  CHECK(st[20].find("non_finite=2") != std::string::npos);
  CHECK(st[20].find("backwards=2") != std::string::npos);
  CHECK(st[20].find("malformed=2") != std::string::npos);
  CHECK(ints[sent.stamps.back()].label == picks[0].label);
  s.finish();
}

// The node's run summary line "samples: received R, accepted A, rejected X (...), dropped D (queue
// q, reader r, transport t, kernel k); ..." as numbers (-1 where absent).
struct SampleCounts {
  long long received = -1, accepted = -1, rejected = -1, dropped = -1, queue = -1, reader = -1, transport = -1,
            kernel = -1, other_source = -1, outside = -1;
};
SampleCounts summary_counts(const std::string& log) {
  SampleCounts c;
  const auto num = [&](const std::string& key) -> long long {
    const std::size_t at = log.find(key);
    return at == std::string::npos ? -1 : std::stoll(log.substr(at + key.size()));
  };
  c.received = num("samples: received ");
  c.accepted = num(", accepted ");
  c.rejected = num(", rejected ");
  c.dropped = num("), dropped ");
  c.queue = num("(queue ");
  c.reader = num(", reader ");
  c.transport = num(", transport ");
  c.kernel = num(", kernel ");
  c.other_source = num("other_source ");
  c.outside = num("outside_workspace ");
  return c;
}

TEST_CASE("e2e: a burst at a known count is accounted for exactly - sent = accepted + rejected + dropped",
          "[e2e]") {
  // 30,000 samples back to back from a raw best-effort writer (stamps near 1970: all of them stale,
  // which costs the node least, so this measures the transport's accounting, not recognition).
  constexpr int kSent = 30000;
  Session s(157, {"--queue", "8"});
  Proc peer({MF_DDS_PEER_EXE, "publish-hand", "157", "rt/motionflow/hand", "best_effort", std::to_string(kSent), "0",
             "0", "3000", "500"},
            s.path("peer.log"));
  CHECK(peer.wait(120) == 0);
  INFO("peer log:\n" << peer.log());
  s.finish();
  const std::string log = s.node().log();
  INFO("node log:\n" << log);
  const SampleCounts c = summary_counts(log);
  REQUIRE(c.received >= 0);
  REQUIRE(c.kernel >= 0);
  CHECK(c.received == c.accepted + c.rejected + c.queue);
  CHECK(c.dropped == c.queue + c.reader + c.transport + c.kernel);
  CHECK(c.accepted + c.rejected + c.dropped == kSent);
  WARN("burst of " << kSent << ": accepted " << c.accepted << ", rejected " << c.rejected << ", dropped " << c.dropped
                   << " (queue " << c.queue << ", reader " << c.reader << ", transport " << c.transport << ", kernel "
                   << c.kernel << ")");
}

TEST_CASE("e2e: one hand writer at a time - a second writer's samples are refused and counted", "[e2e]") {
  // Fresh stamps and no workspace rule (the peer's points lie outside the model's workspace), so
  // that writer A's samples are accepted: a writer whose samples are all rejected never locks.
  Session s(158, {"--workspace-margin", "-1", "--stale", "60"});  // not stale on a loaded machine either
  // Writer A: 500 samples 10 ms apart (5 s). Once the node has taken A's first samples (its
  // status counts them), writer B sends 100 samples 5 ms apart while A is still going. Each
  // writer starts 1 s after its match (the node's side has matched it by then).
  Proc a({MF_DDS_PEER_EXE, "publish-hand-now", "158", "rt/motionflow/hand", "best_effort", "500", "0", "10000", "2000", "1000"},
         s.path("peer_a.log"));
  const bool locked = wait_for([&] {
    const auto st = s.last_status();
    return st.size() > 5 && std::stoull(st[5]) > 0;
  }, 30);
  REQUIRE(locked);
  Proc b({MF_DDS_PEER_EXE, "publish-hand-now", "158", "rt/motionflow/hand", "best_effort", "100", "100000", "5000",
          "2000", "1000"},
         s.path("peer_b.log"));
  CHECK(b.wait(60) == 0);
  CHECK(a.wait(60) == 0);
  s.finish();
  const std::string log = s.node().log();
  INFO("node log:\n" << log);
  const SampleCounts c = summary_counts(log);
  CHECK(c.other_source == 100);
  CHECK(c.accepted + c.rejected + c.dropped == 600);
  CHECK(c.rejected == c.other_source);
  CHECK(c.outside == 0);
}

TEST_CASE("e2e: a second node on the same topics is detected - in the status and on stderr (D14)", "[e2e]") {
  Session s(180);
  Proc second({MF_NODE_EXE, "--model", fixture_model_path(), "--domain", "180", "--loopback", "--duration", "30"},
              s.path("second.log"));
  // Each node sees the other's three writers (intention, plan, status) through discovery.
  CHECK(wait_for([&] { return second.log().find("3 writers of another participant") != std::string::npos; }, 30));
  CHECK(wait_for([&] { return s.node().log().find("3 writers of another participant") != std::string::npos; }, 30));
  CHECK(wait_for([&] {
    std::ifstream f(s.status_csv());
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return text.find("SECOND NODE: 3 writers of another participant") != std::string::npos;
  }, 30));
  CHECK(second.stop(SIGINT, 60) == 0);
  // The second node's writers go with it (deleted at exit): the first says so.
  CHECK(wait_for([&] { return s.node().log().find("no writer of another participant") != std::string::npos; }, 30));
  s.finish();
}

TEST_CASE("e2e: boot failures give one clear line and exit code 2 - --duration ends cleanly", "[e2e]") {
  REQUIRE(mf::dds::set_loopback_env(153).ok());
  const std::string dir = std::string(MF_TEST_TMP_DIR) + "/e2e-153";
  make_clean_dir(dir);
  {
    Proc p({MF_NODE_EXE, "--model", dir + "/missing.mfm", "--domain", "153", "--loopback"}, dir + "/missing.log");
    CHECK(p.wait(60) == 2);
    const std::string log = p.log();
    CHECK(log.find("missing.mfm") != std::string::npos);
    CHECK(std::count(log.begin(), log.end(), '\n') == 1);
  }
  // A truncated and a corrupted copy of the model.
  {
    std::ifstream in(fixture_model_path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(bytes.size() > 100000);
    std::ofstream(dir + "/truncated.mfm", std::ios::binary).write(bytes.data(), 4096);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
    std::ofstream(dir + "/corrupt.mfm", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  // A model that passes every structural check but runs at 1e300 Hz (params[kRate], valid CRC):
  // refused at boot, naming the parameter, its value and its valid range.
  {
    std::ifstream in(fixture_model_path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
    const std::uint32_t n = mf::format::read_u32(b + mf::format::kOffSectionCount);
    std::uint64_t params = 0;
    for (std::uint32_t i = 0; i < n; ++i)
      if (mf::format::read_u32(b + mf::format::kHeaderSize + i * mf::format::kEntrySize) ==
          static_cast<std::uint32_t>(mf::format::SectionId::kParams))
        params = mf::format::read_u64(b + mf::format::kHeaderSize + i * mf::format::kEntrySize + 8);
    REQUIRE(params > 0);
    const double rate = 1e300;
    std::memcpy(&bytes[params + 8 * mf::format::kRate], &rate, 8);
    std::memset(&bytes[mf::format::kOffCrc], 0, 4);
    const std::uint32_t crc = mf::format::crc32(bytes.data(), bytes.size());
    for (int i = 0; i < 4; ++i) bytes[mf::format::kOffCrc + static_cast<std::size_t>(i)] = static_cast<char>(crc >> (8 * i));
    std::ofstream(dir + "/rate.mfm", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    Proc p({MF_NODE_EXE, "--model", dir + "/rate.mfm", "--domain", "153", "--loopback"}, dir + "/rate.mfm.log");
    CHECK(p.wait(60) == 2);
    const std::string log = p.log();
    INFO(log);
    CHECK(log.find("rate.mfm: kModelBadParameter") != std::string::npos);
    CHECK(log.find("rate = 1.0000000000000001e+300") != std::string::npos);
    CHECK(log.find("valid range [1, 10000]") != std::string::npos);
    CHECK(std::count(log.begin(), log.end(), '\n') == 1);
  }
  for (const char* name : {"truncated.mfm", "corrupt.mfm"}) {
    Proc p({MF_NODE_EXE, "--model", dir + "/" + name, "--domain", "153", "--loopback"}, dir + "/" + name + ".log");
    CHECK(p.wait(60) == 2);
    const std::string log = p.log();
    INFO(log);
    CHECK(log.find(name) != std::string::npos);
    CHECK(log.find("kModel") != std::string::npos);
    CHECK(std::count(log.begin(), log.end(), '\n') == 1);
  }
  {
    Proc p({MF_NODE_EXE, "--model", fixture_model_path(), "--queue", "0"}, dir + "/badarg.log");
    const int rc = p.wait(60);
    CHECK(rc != 0);
    CHECK(rc != -1);
  }
  {
    Proc p({MF_NODE_EXE, "--model", fixture_model_path(), "--domain", "153", "--loopback", "--duration", "1"},
           dir + "/duration.log");
    CHECK(p.wait(90) == 0);
    const std::string log = p.log();
    INFO(log);
    CHECK(log.find("ready") != std::string::npos);
    CHECK(log.find("cycle times over the run") != std::string::npos);
  }
}

TEST_CASE("e2e security: only a permitted replay drives a secure node", "[e2e][security]") {
  const std::string sec = make_security("security-154");
  {  // A secure profile that cannot be loaded stops the node before DDS, naming the file.
    REQUIRE(std::system(("cp -r '" + sec + "/node' '" + sec + "/broken' && rm '" + sec + "/broken/identity_key.pem'")
                            .c_str()) == 0);
    Proc p({MF_NODE_EXE, "--model", fixture_model_path(), "--domain", "154", "--loopback", "--security", sec + "/broken"},
           sec + "/broken.log");
    CHECK(p.wait(60) == 1);
    const std::string log = p.log();
    INFO(log);
    CHECK(log.find("private key " + sec + "/broken/identity_key.pem: No such file or directory") != std::string::npos);
    CHECK(log.find("ready") == std::string::npos);
  }
  {  // Its own certificate with another identity's private key (D13): refused before DDS, naming
     // both (it used to print "ready" and hear nothing).
    REQUIRE(std::system(("cp -r '" + sec + "/node' '" + sec + "/mixed' && cp '" + sec + "/replay/identity_key.pem' '" + sec +
                         "/mixed/'")
                            .c_str()) == 0);
    Proc p({MF_NODE_EXE, "--model", fixture_model_path(), "--domain", "154", "--loopback", "--security", sec + "/mixed"},
           sec + "/mixed.log");
    CHECK(p.wait(60) == 1);
    const std::string log = p.log();
    INFO(log);
    CHECK(log.find("private key " + sec + "/mixed/identity_key.pem is not the key of identity.pem") != std::string::npos);
    CHECK(log.find("ready") == std::string::npos);
  }
  const std::vector<Pick> picks = pick_demos(4);
  REQUIRE(!picks.empty());
  Session s(154, {}, sec);  // node and recorder secure: the recorder got the node's status
  const std::vector<std::string> one = {"--demo", picks[0].id, "--speed", "4"};
  auto plain_replay = [&](const std::vector<std::string>& security, const std::string& name) {
    std::vector<std::string> a = {MF_TOOL_EXE, "replay", kDemos, "--domain", "154", "--loopback",
                                  "--log", s.path(name + ".csv"), "--wait", "3"};
    a.insert(a.end(), security.begin(), security.end());
    a.insert(a.end(), one.begin(), one.end());
    Proc p(a, s.path(name + ".out"));
    const int rc = p.wait(120);
    return std::make_pair(rc, p.log());
  };

  // (1) Unauthenticated: a replay without security publishes (no reader ever matches it).
  const auto unauth = plain_replay({}, "unauthenticated");
  INFO("unauthenticated replay:\n" << unauth.second);
  CHECK(unauth.first == 0);
  CHECK(unauth.second.find("no reader on 'rt/motionflow/hand'") != std::string::npos);
  CHECK(read_sent(s.path("unauthenticated.csv")).stamps.size() > 20);
  // (2) Authenticated without write permission on the hand topic: refused, exit 3, says why.
  const auto denied = plain_replay({"--security", sec + "/denied"}, "denied");
  INFO("denied replay:\n" << denied.second);
  CHECK(denied.first == 3);
  CHECK(denied.second.find("Not Allowed By Security") != std::string::npos);
  // The node saw none of their samples: no intention at all.
  CHECK(csv_rows(s.intentions_csv()) == 0);

  // (3) Permitted, with the secure profile in CYCLONEDDS_URI instead of --security (which
  // --loopback keeps): every sample gets an intention.
  mf::dds::SecurityFiles files;
  REQUIRE(mf::dds::security_files_in((sec + "/replay").c_str(), &files).ok());
  std::string sec_xml;
  REQUIRE(mf::dds::security_config(files, &sec_xml).ok());
  const std::string saved = std::getenv("CYCLONEDDS_URI");
  REQUIRE(::setenv("CYCLONEDDS_URI", (saved + "," + sec_xml).c_str(), 1) == 0);
  const std::string sent_path = s.path("sent.csv");
  std::vector<std::string> a = {MF_TOOL_EXE, "replay", kDemos, "--domain", "154", "--loopback", "--log", sent_path,
                                "--wait", "60", "--settle", "1"};
  a.insert(a.end(), one.begin(), one.end());
  Proc permitted(a, s.path("sent.out"));
  REQUIRE(::setenv("CYCLONEDDS_URI", saved.c_str(), 1) == 0);
  const int rc = permitted.wait(120);
  INFO("permitted replay:\n" << permitted.log());
  CHECK(rc == 0);
  CHECK(permitted.log().find("no reader") == std::string::npos);
  const Sent sent = read_sent(sent_path);
  REQUIRE(sent.stamps.size() > 20);
  std::map<std::string, IntentionRow> ints;
  CHECK(intentions_for_all(s, sent, &ints));
  CHECK(ints.size() == sent.stamps.size());
  CHECK(ints[sent.stamps.back()].label == picks[0].label);
  s.finish();
}

TEST_CASE("e2e security: the node's traffic is encrypted", "[e2e][security]") {
  const std::string sec = make_security("security-156");
  const std::vector<Pick> picks = pick_demos(4);
  REQUIRE(!picks.empty());
  for (const bool secure : {false, true}) {
    const int domain = secure ? 156 : 155;  // 155: the insecure control run
    INFO((secure ? "secure" : "insecure control") << " run, domain " << domain);
    mf::test::LoopbackCapture cap(domain);
    INFO(cap.error());
    REQUIRE(cap.error().empty());
    Session s(domain, {}, secure ? sec : "");
    const std::string sent_path = s.path("sent.csv");
    s.replay({"--demo", picks[0].id, "--speed", "4"}, sent_path);
    const Sent sent = read_sent(sent_path);
    REQUIRE(sent.stamps.size() > 20);
    std::map<std::string, IntentionRow> ints;
    CHECK(intentions_for_all(s, sent, &ints));
    const Csv c = read_csv(s.intentions_csv());
    const int model_col = c.col("model_id");
    REQUIRE(model_col >= 0);
    REQUIRE(!c.rows.empty());
    const std::string model_id = c.rows.front()[static_cast<std::size_t>(model_col)];
    s.finish();
    // The hand samples (the x coordinate of each, 8 bytes as on the wire) and the intentions'
    // and status' model id: in the packets in the clear, in none of them when secure. (Counted
    // as samples found, not packets: Cyclone may pack several messages into one packet.)
    std::size_t x_found = 0;
    for (const double x : sent.x) x_found += cap.packets_containing(&x, sizeof x) > 0 ? 1 : 0;
    const std::size_t id_hits = cap.packets_containing(model_id.data(), model_id.size());
    INFO(cap.packets() << " packets; " << x_found << " of " << sent.x.size() << " hand samples' x found; "
                       << id_hits << " packets with the model id " << model_id);
    CHECK(cap.packets() > sent.stamps.size());
    if (secure) {
      CHECK(x_found == 0);
      CHECK(id_hits == 0);
    } else {
      CHECK(x_found == sent.x.size());
      CHECK(id_hits > 0);
    }
  }
}

// Not run by ctest: `test_e2e "[measure]"` (MF_E2E_SPEED, default 1; MF_E2E_NODE_ARGS, e.g.
// "--rt-priority 10 --lock-memory"). Replays all 40 test demos and prints the hand sample ->
// intention latency and the node's cycle times.
TEST_CASE("e2e measure: latency over all test demos", "[.][measure]") {
  const char* sp = std::getenv("MF_E2E_SPEED");
  const double speed = sp && *sp ? std::atof(sp) : 1.0;
  std::vector<std::string> node_args;  // MF_E2E_NODE_ARGS: extra node arguments, space separated
  if (const char* na = std::getenv("MF_E2E_NODE_ARGS")) {
    std::istringstream is(na);
    for (std::string w; is >> w;) node_args.push_back(w);
  }
  Session s(159, node_args);
  const std::string sent_path = s.path("sent.csv");
  s.replay({"--speed", num(speed), "--gap", "1.5"}, sent_path, 1200);
  const Sent sent = read_sent(sent_path);
  std::map<std::string, IntentionRow> ints;
  CHECK(wait_for([&] {
    ints = intentions_by_stamp(s.intentions_csv());
    return all_present(ints, sent.stamps);
  }, 60));
  std::vector<double> lat;
  std::size_t correct = 0, demos = 0;
  for (std::size_t i = 0; i < sent.stamps.size(); ++i) {
    const auto it = ints.find(sent.stamps[i]);
    if (it == ints.end()) continue;
    lat.push_back((it->second.recv - it->second.stamp) * 1e3);
    if (i + 1 == sent.stamps.size() || sent.demo[i + 1] != sent.demo[i]) {
      ++demos;
      if (it->second.label == sent.label[i]) ++correct;
    }
  }
  std::printf("measure: %zu samples of %zu demos at speed %g: %zu intentions; latency hand sample -> intention "
              "median %.3f ms, p90 %.3f ms, p99 %.3f ms, max %.3f ms; final label correct %zu/%zu\n",
              sent.stamps.size(), demos, speed, ints.size(), quantile(lat, 0.5), quantile(lat, 0.9),
              quantile(lat, 0.99), quantile(lat, 1.0), correct, demos);
  const std::vector<double> plans = plan_stamps(s.plans_csv());
  std::printf("measure: %zu plans\n", plans.size());
  s.finish();
  const std::string log = s.node().log();
  const std::size_t at = log.find("motionflow-node: summary");
  std::printf("%s\n", at == std::string::npos ? log.c_str() : log.substr(at).c_str());
}
