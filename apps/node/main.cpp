// motionflow-node: the controller's run-time node (docs/node.md).
//
// Boot: parse arguments, load and validate the model file (exit 2 with one line naming the
// file and the reason on any problem), create the node state and the DDS endpoints, optionally
// lock memory, then loop until SIGINT/SIGTERM or --duration: Node::step() (wait <= 20 ms for
// hand samples, process them, timers). At exit: a final status, the timing summary, exit 0.
#include <CLI/CLI.hpp>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>

#include "motionflow/controller/dds_transport.hpp"
#include "motionflow/controller/node.hpp"
#include "motionflow/dds/dds.hpp"
#include "motionflow/port/clock.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/port/stop_signal.hpp"

namespace {

struct Args {
  std::string model;
  int domain = 0;
  std::string ns;
  std::string hand_topic, intention_topic, plan_topic, status_topic;
  mf::controller::Options opt;
  std::string plan_frame = "base";
  double wait_ms = 20;
  bool lock_memory = false;
  int rt_priority = 0;
  double duration_s = 0;
  bool loopback = false;
  std::string security;  // --security DIR ("" = none)
  bool verbose = false;
};

constexpr const char* kProg = "motionflow-node";


template <class Cfg>
int run(const Args& a, const mf::Model<Cfg>& model) {
  using namespace mf::controller;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);

  // Topics.
  mf::dds::Result ns_status;
  mf::dds::TopicNames topics = mf::dds::TopicNames::in_namespace(a.ns.c_str(), &ns_status);
  if (!ns_status.ok()) {
    std::fprintf(stderr, "%s: error: --namespace '%s': %s\n", kProg, a.ns.c_str(), ns_status.message());
    return 1;
  }
  const std::pair<const std::string*, std::string*> overrides[4] = {{&a.hand_topic, &topics.hand},
                                                                    {&a.intention_topic, &topics.intention},
                                                                    {&a.plan_topic, &topics.plan},
                                                                    {&a.status_topic, &topics.status}};
  for (const auto& o : overrides)
    if (!o.first->empty())
      if (const mf::dds::Result r = mf::dds::dds_topic_name(*o.first, o.second); !r.ok()) {
        std::fprintf(stderr, "%s: error: topic '%s': %s\n", kProg, o.first->c_str(), r.message());
        return 1;
      }

  // Node state (allocated here, at boot) and the model.
  Options opt = a.opt;
  opt.plan_frame_id = a.plan_frame.c_str();
  opt.wait_timeout_ns = static_cast<std::int64_t>(a.wait_ms * 1e6);

  std::string dds_cfg, dds_warnings;  // CYCLONEDDS_URI kept, then loopback, then the secure profile
  const mf::dds::Result dds_r = mf::dds::tool_config(a.domain, a.loopback, a.security.c_str(), &dds_cfg, &dds_warnings);
  std::fputs(mf::dds::warning_lines(kProg, dds_warnings).c_str(), stderr);
  if (const mf::dds::Result& r = dds_r; !r.ok()) {
    std::fprintf(stderr, "%s: error: DDS configuration: %s\n", kProg, r.message());
    return 1;
  }
  DdsTransportConfig tc;
  tc.domain = a.domain;
  tc.dds_config = dds_cfg.empty() ? nullptr : dds_cfg.c_str();
  tc.topics = topics;
  tc.queue_capacity = opt.queue_capacity;
  auto transport = std::make_unique<DdsTransport>(tc);
  if (!transport->error().empty()) {
    std::fprintf(stderr, "%s: error: DDS (domain %d): %s%s\n", kProg, a.domain, transport->error().c_str(),
                 a.security.empty() ? "" : mf::dds::kSecurityFailureHint);
    return 3;
  }
  mf::port::SystemClock clock;
  auto node = std::make_unique<Node<Cfg>>(opt, *transport, clock);
  if (const mf::Status s = node->bind(model); s != mf::Status::kOk) {
    std::fprintf(stderr, "%s: error: %s: %s: %s\n", kProg, a.model.c_str(), mf::status_name(s), mf::status_message(s));
    return 2;
  }

  if (a.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      std::fprintf(stderr,
                   "%s: warning: --lock-memory: mlockall failed: %s (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK, "
                   "see `ulimit -l`); continuing without locked memory\n",
                   kProg, std::strerror(errno));
    else if (a.verbose)
      std::fprintf(stderr, "%s: memory locked (mlockall MCL_CURRENT|MCL_FUTURE)\n", kProg);
  }

  if (a.rt_priority > 0) {  // the loop thread only; the plan worker (started in bind) stays SCHED_OTHER
    sched_param sp{};
    sp.sched_priority = a.rt_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc != 0)
      std::fprintf(stderr,
                   "%s: warning: --rt-priority %d: SCHED_FIFO refused: %s (needs CAP_SYS_NICE or RLIMIT_RTPRIO); "
                   "continuing with the default scheduler\n",
                   kProg, a.rt_priority, std::strerror(rc));
    else if (a.verbose)
      std::fprintf(stderr, "%s: loop thread SCHED_FIFO priority %d\n", kProg, a.rt_priority);
  }

  mf::port::install_stop_signals();

  std::printf("%s: ready: model %s (id %s, %d clusters, %d joints, plans span the predicted rest of the motion), domain %d, "
              "hand '%s', intention '%s', plan '%s', status '%s', queue %zu (DDS history %d)\n",
              kProg, a.model.c_str(), node->model_id(), model.num_clusters, model.num_joints, a.domain, topics.hand.c_str(), topics.intention.c_str(), topics.plan.c_str(),
              topics.status.c_str(), opt.queue_capacity, transport->hand_history_depth());
  if (a.verbose)
    for (int k = 0; k < model.num_clusters; ++k)
      std::printf("%s: cluster %d: %s\n", kProg, k, model.cluster_label(k));

  const std::int64_t t_start = clock.mono_ns();
  const std::int64_t t_end = a.duration_s > 0 ? t_start + static_cast<std::int64_t>(a.duration_s * 1e9) : 0;
  NodeState last = node->state();
  std::uint64_t plans_seen = 0;
  int others_seen = 0;
  while (!mf::port::stop_requested()) {
    node->step();
    if (const int others = transport->other_writers(); others != others_seen) {  // a second node (docs/node.md)
      if (others > 0)
        std::fprintf(stderr,
                     "%s: warning: %d writer%s of another participant on this node's output topics (e.g. '%s'): a second "
                     "node on the same topics? Subscribers would mix its intentions and plans with these\n",
                     kProg, others, others == 1 ? "" : "s", transport->other_writer_topic());
      else
        std::fprintf(stderr, "%s: no writer of another participant on this node's output topics any more\n", kProg);
      others_seen = others;
    }
    if (a.verbose) {
      if (node->state() != last) {
        std::fprintf(stderr, "%s: state %s -> %s\n", kProg, mf::dds::to_string(last), mf::dds::to_string(node->state()));
        last = node->state();
      }
      if (node->counters().plans != plans_seen) {
        plans_seen = node->counters().plans;
        std::fprintf(stderr, "%s: plan %llu (cluster %d '%s', %.0f us)\n", kProg,
                     static_cast<unsigned long long>(plans_seen), node->recognizer().most_likely(),
                     model.cluster_label(node->recognizer().most_likely()), node->plan_stats().last());
      }
    }
    if (t_end && clock.mono_ns() >= t_end) break;
  }
  node->drain();  // what the reader still holds, and the transport's final counts
  node->stop();   // finishes (and publishes) a plan in flight
  node->publish_status(mf::port::stop_requested() ? "shutting down (signal)" : "shutting down (--duration)");
  transport->flush(1'000'000'000);
  node->print_summary(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"motionflow-node: recognises the human's intention from hand samples and plans the cooperating "
               "arm motion; DDS in and out, ROS 2 compatible (docs/node.md)"};
  app.add_option("--model", a.model, "model file (motionflow train)")->required();
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, mf::dds::kMaxDomainId));
  app.add_option("--namespace", a.ns, "ROS 2 namespace of the default topics (rt/<ns>/motionflow/...)");
  app.add_option("--hand-topic", a.hand_topic, std::string("hand samples in (default ") + mf::dds::kDefaultHandTopic + ")");
  app.add_option("--intention-topic", a.intention_topic,
                 std::string("intentions out (default ") + mf::dds::kDefaultIntentionTopic + ")");
  app.add_option("--plan-topic", a.plan_topic, std::string("plans out (default ") + mf::dds::kDefaultPlanTopic + ")");
  app.add_option("--status-topic", a.status_topic,
                 std::string("status out (default ") + mf::dds::kDefaultStatusTopic + ")");
  app.add_option("--replan-period", a.opt.replan_period_s, "periodic replanning while running, s")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--hold", a.opt.hold_after_s, "no sample this long: HOLDING, the next one starts a new motion, s")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--stale", a.opt.stale_s, "reject samples whose stamp is older than this at receipt, s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 3600.0));
  app.add_option("--future", a.opt.future_s, "reject samples whose stamp is this far ahead of the clock, s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 3600.0));
  app.add_option("--source-timeout", a.opt.source_timeout_s,
                 "one hand writer at a time: another writer's samples are rejected until the current one "
                 "has been silent this long, s")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--workspace-margin", a.opt.workspace_margin,
                 "reject samples farther outside the training positions' box than this many times its "
                 "diagonal; negative: no check")
      ->capture_default_str()
      ->check(CLI::Range(-1.0, 1000.0));
  app.add_option("--queue", a.opt.queue_capacity, "sample queue capacity (newest kept)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--hysteresis-samples", a.opt.hysteresis_samples,
                 "a new most likely cluster must persist this many samples to trigger a replan")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--hysteresis-margin", a.opt.hysteresis_margin,
                 "... and beat the committed cluster's probability by this margin")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--restart-after", a.opt.restart_after_backwards,
                 "this many consecutive backwards stamps are taken as a publisher restart")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--status-period", a.opt.status_period_s, "status publication period, s")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3600.0));
  app.add_option("--deadline-sample-ms", a.opt.deadline_sample_ms, "per-sample processing deadline, ms")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--deadline-plan-ms", a.opt.deadline_plan_ms, "per-plan deadline, ms")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--wait-ms", a.wait_ms, "longest wait for samples per loop iteration, ms")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--frame-id", a.plan_frame, "header.frame_id of the plans")->capture_default_str();
  app.add_flag("--no-plan", [&a](std::int64_t) { a.opt.plan = false; }, "recognition only (no planning)");
  app.add_flag("--sync-plan", [&a](std::int64_t) { a.opt.plan_async = false; },
               "plan inline in the loop instead of on the worker thread (samples wait while planning)");
  app.add_flag("--lock-memory", a.lock_memory, "mlockall(MCL_CURRENT|MCL_FUTURE) after boot (warns if refused)");
  app.add_option("--rt-priority", a.rt_priority,
                 "run the loop thread SCHED_FIFO at this priority (1-99; 0 = default scheduler; warns if refused)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
  app.add_option("--duration", a.duration_s, "exit after this many seconds (0 = until SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  app.add_flag("--loopback", a.loopback,
               "add the loopback-only Cyclone DDS configuration to CYCLONEDDS_URI's (tests, one machine)");
  app.add_option("--security", a.security,
                 "DDS Security: authenticate, check permissions and encrypt with the files in DIR (identity_ca.pem, "
                 "identity.pem, identity_key.pem, permissions_ca.pem, governance.p7s, permissions.p7s; "
                 "toolchains/make-security.sh makes test ones; docs/transport.md)")
      ->type_name("DIR");
  app.add_flag("-v,--verbose", a.verbose, "log state changes and plans to stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (a.plan_frame.size() > static_cast<std::size_t>(mf::dds::kMaxFrameIdLength)) {
    std::fprintf(stderr, "%s: error: --frame-id longer than %d characters\n", kProg, mf::dds::kMaxFrameIdLength);
    return 1;
  }

  // Model: mapped and validated before anything else starts (double or float).
  mf::port::ModelFile file;
  std::string err;
  int rc = 2;
  if (!mf::port::with_sbc_model_file(
          a.model, &file, [&](const auto& model) { rc = run<typename std::decay_t<decltype(model)>::Config>(a, model); },
          &err)) {
    std::fprintf(stderr, "%s: error: %s\n", kProg, err.c_str());
    return 2;
  }
  return rc;
}
