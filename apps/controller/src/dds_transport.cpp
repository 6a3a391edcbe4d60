#include "motionflow/controller/dds_transport.hpp"

#include <array>

#include "motionflow/port/clock.hpp"

namespace mfd = mf::dds;

namespace mf::controller {

namespace {
std::int32_t history_depth(std::size_t queue_capacity) {
  const std::size_t d = 4 * queue_capacity;
  return static_cast<std::int32_t>(d < 64 ? 64 : (d > 100000 ? 100000 : d));
}
}  // namespace

DdsTransport::DdsTransport(const DdsTransportConfig& cfg)
    : depth_(history_depth(cfg.queue_capacity)),
      participant_(cfg.domain, cfg.dds_config),
      hand_(participant_, cfg.topics.hand.c_str(), mfd::QosProfile::sensor_data_counted(depth_),
            cfg.queue_capacity > 0 ? cfg.queue_capacity : 1),
      intention_(participant_, cfg.topics.intention.c_str(), mfd::intention_qos()),
      plan_(participant_, cfg.topics.plan.c_str(), mfd::plan_qos()),
      status_(participant_, cfg.topics.status.c_str(), mfd::status_qos()),
      others_(participant_,
              std::array<const char*, 3>{cfg.topics.intention.c_str(), cfg.topics.plan.c_str(), cfg.topics.status.c_str()}
                  .data(),
              3),
      plan_buf_(std::make_unique<mfd::JointTrajectoryBuffer>()) {
  auto check = [this](const char* what, const std::string& topic, const mfd::Result& r) {
    if (error_.empty() && !r.ok()) error_ = std::string(what) + (topic.empty() ? "" : " '" + topic + "'") + ": " + r.message();
  };
  check("participant", "", participant_.status());
  check("hand reader", cfg.topics.hand, hand_.status());
  check("intention writer", cfg.topics.intention, intention_.status());
  check("plan writer", cfg.topics.plan, plan_.status());
  check("status writer", cfg.topics.status, status_.status());
  check("waitset", "", waitset_.status());
  check("discovery reader", "", others_.status());
  if (error_.empty()) check("waitset attach", "", waitset_.attach(hand_, 1));
  if (error_.empty() && kernel_.refresh()) kernel_seen_ = kernel_.drops();  // what others' traffic caused before
}

PollResult DdsTransport::poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept {
  PollResult out;
  std::intptr_t tokens[2];
  std::size_t n = 0;
  const mfd::Result w = waitset_.wait(timeout_ns, tokens, 2, n);
  if (!w.ok() && w.code() != mfd::Errc::kTimeout) out.error = true;
  for (; w.ok();) {
    const mfd::Result r = hand_.take();
    if (!r.ok()) {
      out.error = true;
      break;
    }
    const std::size_t c = hand_.count();
    for (std::size_t i = 0; i < c; ++i) {
      // Numbers, frame id and validity (bounds, nanosec); non-finite numbers are classified by the node.
      HandSample& s = queue.push_slot();
      (void)mfd::to_hand_sample(hand_[i], s);
      s.source = hand_.info(i).publication_handle;
      ++out.taken;
    }
    if (c < hand_.capacity()) break;  // the reader is empty
  }
  const auto since = [](std::uint64_t now, std::uint64_t& seen) {
    const std::uint64_t d = now > seen ? now - seen : 0;
    seen = now > seen ? now : seen;
    return d;
  };
  out.lost = since(hand_.lost_samples(), lost_seen_);
  out.refused = since(hand_.rejected_samples(), refused_seen_);
  const std::int64_t now = mf::port::monotonic_ns();
  if (timeout_ns == 0 || now >= kernel_next_ns_) {
    kernel_next_ns_ = now + 100'000'000;
    if (kernel_.refresh()) out.kernel_drops = since(kernel_.drops(), kernel_seen_);
    (void)others_.refresh();  // a second node on the output topics (other_writers())
  }
  return out;
}

mfd::Result DdsTransport::publish_intention(const mfd::IntentionView& m) noexcept {
  if (mfd::Result r = intention_buf_.fill(m); !r) return r;
  return intention_.write(intention_buf_.msg());
}

mfd::Result DdsTransport::publish_plan(double stamp_s, const char* frame_id, const mfd::PlanView& m) noexcept {
  if (mfd::Result r = plan_buf_->fill(stamp_s, frame_id, m); !r) return r;
  return plan_.write(plan_buf_->msg());
}

mfd::Result DdsTransport::publish_status(const mfd::NodeStatusView& m) noexcept {
  if (mfd::Result r = status_buf_.fill(m); !r) return r;
  return status_.write(status_buf_.msg());
}

int DdsTransport::publishers() noexcept { return static_cast<int>(hand_.matched_writers()); }

void DdsTransport::flush(std::int64_t timeout_ns) noexcept {
  (void)intention_.wait_for_acks(timeout_ns);
  (void)plan_.wait_for_acks(timeout_ns);
  (void)status_.wait_for_acks(timeout_ns);
}

}  // namespace mf::controller
