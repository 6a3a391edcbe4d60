// What the controller node reports (node.hpp): the status message, its publication, the summary.
#include <cmath>
#include <cstdio>

#include "motionflow/controller/node.hpp"

namespace mf::controller {

using port::kNsPerS;
using port::ns_from_s;

template <class Cfg>
const char* Node<Cfg>::status_message(const char* note) noexcept {
  char* m = message_;
  std::size_t left = sizeof message_;
  auto put = [&](int n) {
    if (n < 0) return;
    const std::size_t u = static_cast<std::size_t>(n);
    const std::size_t adv = u < left ? u : (left > 0 ? left - 1 : 0);
    m += adv;
    left -= adv;
  };
  *m = '\0';
  // First, so that it is never cut off: another participant writes on this node's output topics.
  if (const int others = tr_.other_writers(); others > 0)
    put(std::snprintf(m, left, "SECOND NODE: %d writer%s of another participant on '%.60s'; ", others,
                      others == 1 ? "" : "s", tr_.other_writer_topic()));
  if (state_ == NodeState::kHolding) {
    const double idle = static_cast<double>(clock_.mono_ns() - last_accept_ns_) / kNsPerS;
    put(std::snprintf(m, left, "no hand sample for %.1f s; ", idle));
  } else if (state_ == NodeState::kWaiting) {
    put(std::snprintf(m, left, "waiting for hand samples; "));
  }
  // Non-zero parts only: the message must fit NodeStatus.message (255 characters).
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  put(std::snprintf(m, left, "rejected %llu", u(c_.rejected_total())));
  const char* sep = " (";
  for (int i = 0; i < kRejectReasons; ++i)
    if (c_.rejected[i]) {
      put(std::snprintf(m, left, "%s%s=%llu", sep, reject_name(static_cast<Reject>(i)), u(c_.rejected[i])));
      sep = " ";
    }
  if (c_.rejected_total()) put(std::snprintf(m, left, ")"));
  put(std::snprintf(m, left, "; dropped %llu", u(c_.dropped_total())));
  const char* names[4] = {"queue", "reader", "transport", "kernel"};
  const std::uint64_t drops[4] = {c_.dropped_queue, c_.refused_reader, c_.lost_transport, c_.dropped_kernel};
  sep = " (";
  for (int i = 0; i < 4; ++i)
    if (drops[i]) {
      put(std::snprintf(m, left, "%s%s=%llu", sep, names[i], u(drops[i])));
      sep = " ";
    }
  if (c_.dropped_total()) put(std::snprintf(m, left, ")"));
  put(std::snprintf(m, left, "; motions=%llu restarts=%llu", u(c_.motions), u(c_.restarts)));
  if (c_.source_switches)
    put(std::snprintf(m, left, "; source_switches=%llu", static_cast<unsigned long long>(c_.source_switches)));
  if (c_.plan_failures)
    put(std::snprintf(m, left, "; plan_failures=%llu (last %s)", static_cast<unsigned long long>(c_.plan_failures),
                      mf::status_name(last_plan_status_)));
  if (c_.plans_superseded)
    put(std::snprintf(m, left, "; plans_superseded=%llu", static_cast<unsigned long long>(c_.plans_superseded)));
  if (c_.publish_errors || c_.transport_errors)
    put(std::snprintf(m, left, "; errors publish=%llu (last %s) transport=%llu",
                      static_cast<unsigned long long>(c_.publish_errors), mf::dds::to_string(last_publish_error_),
                      static_cast<unsigned long long>(c_.transport_errors)));
  const int pubs = tr_.publishers();
  if (pubs >= 0) put(std::snprintf(m, left, "; publishers=%d", pubs));
  if (note && *note) put(std::snprintf(m, left, "; %s", note));
  return message_;
}

template <class Cfg>
void Node<Cfg>::publish_status(const char* note) noexcept {
  mf::dds::NodeStatusView s;
  s.stamp_s = clock_.wall_s();
  s.state = state_;
  s.frame_id = "";
  s.model_id = model_id_;
  s.samples_received = c_.received;
  s.rejected_samples = c_.rejected_total();
  s.dropped_samples = c_.dropped_total();
  s.deadline_misses = c_.deadline_total();
  s.intentions_published = c_.intentions;
  s.plans_published = c_.plans;
  s.stats_window = rec_stats_.window();
  s.recognise = {rec_stats_.last(), rec_stats_.window_quantile(0.5), rec_stats_.window_quantile(0.99),
                 rec_stats_.max()};
  s.plan = {plan_stats_.last(), plan_stats_.window_quantile(0.5), plan_stats_.window_quantile(0.99),
            plan_stats_.max()};
  s.message = status_message(note);
  count_publication(tr_.publish_status(s), nullptr);
  next_status_ns_ = clock_.mono_ns() + ns_from_s(opt_.status_period_s);
}

template <class Cfg>
void Node<Cfg>::print_summary(std::FILE* f) noexcept {
  const Counters& c = c_;
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::fprintf(f, "motionflow-node: summary (model %s, final state %s)\n", model_id_, mf::dds::to_string(state_));
  std::fprintf(f, "  samples: received %llu, accepted %llu, rejected %llu (", u(c.received), u(c.accepted),
               u(c.rejected_total()));
  for (int i = 0; i < kRejectReasons; ++i)
    std::fprintf(f, "%s%s %llu", i ? ", " : "", reject_name(static_cast<Reject>(i)), u(c.rejected[i]));
  std::fprintf(f, "), dropped %llu (queue %llu, reader %llu, transport %llu, kernel %llu); source switches %llu\n",
               u(c.dropped_total()), u(c.dropped_queue), u(c.refused_reader), u(c.lost_transport), u(c.dropped_kernel),
               u(c.source_switches));
  std::fprintf(f,
               "  published: intentions %llu, plans %llu (plan failures %llu, superseded %llu); motions %llu, holds %llu, "
               "publisher restarts %llu; errors: publish %llu, transport %llu\n",
               u(c.intentions), u(c.plans), u(c.plan_failures), u(c.plans_superseded), u(c.motions), u(c.holds), u(c.restarts),
               u(c.publish_errors), u(c.transport_errors));
  if (const int others = tr_.other_writers(); others > 0)
    std::fprintf(f, "  SECOND NODE: %d writer%s of another participant on the output topics (e.g. '%s')\n", others,
                 others == 1 ? "" : "s", tr_.other_writer_topic());
  std::fprintf(f, "  cycle times over the run (us):\n");
  std::fprintf(f, "    %-10s %8s %10s %10s %10s %10s %10s %8s\n", "cycle", "count", "median", "p99", "max", "mean",
               "deadline", "misses");
  TimingStats* st[2] = {&rec_stats_, &plan_stats_};
  const char* names[2] = {"recognise", "plan"};
  const double dl[2] = {opt_.deadline_sample_ms * 1e3, opt_.deadline_plan_ms * 1e3};
  const std::uint64_t miss[2] = {c.deadline_sample, c.deadline_plan};
  for (int i = 0; i < 2; ++i)
    std::fprintf(f, "    %-10s %8llu %10.1f %10.1f %10.1f %10.1f %10.0f %8llu\n", names[i], u(st[i]->count()),
                 st[i]->run_quantile(0.5), st[i]->run_quantile(0.99), st[i]->max(), st[i]->mean(), dl[i], u(miss[i]));
  std::fflush(f);
}

template class Node<SbcDouble>;
template class Node<SbcFloat>;

}  // namespace mf::controller
