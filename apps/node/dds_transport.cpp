#include "node/dds_transport.hpp"

#include <cmath>
#include <cstring>

namespace mfd = mf::dds;

namespace mf::node {

namespace {
std::int32_t history_depth(std::size_t queue_capacity) {
  const std::size_t d = 4 * queue_capacity;
  return static_cast<std::int32_t>(d < 64 ? 64 : (d > 100000 ? 100000 : d));
}
}  // namespace

DdsTransport::DdsTransport(const DdsTransportConfig& cfg)
    : depth_(history_depth(cfg.queue_capacity)),
      participant_(cfg.domain, cfg.dds_config),
      hand_(participant_, cfg.topics.hand.c_str(), mfd::QosProfile::sensor_data(depth_),
            cfg.queue_capacity > 0 ? cfg.queue_capacity : 1),
      intention_(participant_, cfg.topics.intention.c_str(), mfd::intention_qos()),
      plan_(participant_, cfg.topics.plan.c_str(), mfd::plan_qos()),
      status_(participant_, cfg.topics.status.c_str(), mfd::status_qos()),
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
  if (error_.empty()) check("waitset attach", "", waitset_.attach(hand_, 1));
}

PollResult DdsTransport::poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept {
  PollResult out;
  std::intptr_t tokens[2];
  std::size_t n = 0;
  const mfd::Result w = waitset_.wait(timeout_ns, tokens, 2, n);
  if (!w.ok()) {
    if (w.code() != mfd::Errc::timeout) out.error = true;
    return out;
  }
  for (;;) {
    const mfd::Result r = hand_.take();
    if (!r.ok()) {
      out.error = true;
      break;
    }
    const std::size_t c = hand_.count();
    for (std::size_t i = 0; i < c; ++i) {
      const mfd::msg::PointStamped& m = hand_[i];
      HandSample& s = queue.push_slot();
      s.t = static_cast<double>(m.header.stamp.sec) + 1e-9 * static_cast<double>(m.header.stamp.nanosec);
      s.p[0] = m.point.x;
      s.p[1] = m.point.y;
      s.p[2] = m.point.z;
      s.wire_ok = mfd::validate(m).ok();  // bounds, nanosec; non-finite numbers are classified by the node
      const char* f = m.header.frame_id ? m.header.frame_id : "";
      std::size_t len = 0;
      while (len < static_cast<std::size_t>(kFrameIdCapacity) && f[len] != '\0') {
        s.frame_id[len] = f[len];
        ++len;
      }
      s.frame_id[len] = '\0';
      ++out.taken;
    }
    if (c < hand_.capacity()) break;  // the reader is empty
  }
  const std::uint64_t lost = hand_.lost_samples();
  if (lost > lost_seen_) {
    out.lost = lost - lost_seen_;
    lost_seen_ = lost;
  }
  return out;
}

bool DdsTransport::publish_intention(const IntentionOut& m) noexcept {
  mfd::IntentionView v;
  v.stamp_s = m.stamp_s;
  v.frame_id = m.frame_id;
  v.model_id = m.model_id;
  v.sequence_number = m.sequence_number;
  v.sample_count = m.sample_count;
  v.probabilities = m.probabilities;
  v.clusters = m.clusters;
  v.most_likely = m.most_likely;
  v.confidence = m.confidence;
  v.goal_valid = m.goal_valid;
  for (int c = 0; c < 3; ++c) v.goal[c] = m.goal[c];
  if (!intention_buf_.fill(v).ok()) return false;
  return intention_.write(intention_buf_.msg()).ok();
}

bool DdsTransport::publish_plan(const PlanOut& m) noexcept {
  mfd::PlanView v;
  v.joints = m.joints;
  v.points = m.points;
  v.joint_names = m.joint_names;
  v.positions = m.positions;
  v.point_stride = m.point_stride;
  v.joint_stride = 1;
  v.t0_s = 0;
  v.dt_s = m.dt_s;
  if (!plan_buf_->fill(m.stamp_s, m.frame_id, v).ok()) return false;
  return plan_.write(plan_buf_->msg()).ok();
}

bool DdsTransport::publish_status(const StatusOut& m) noexcept {
  mfd::NodeStatusView v;
  v.stamp_s = m.stamp_s;
  v.frame_id = "";
  v.state = static_cast<mfd::NodeState>(static_cast<std::uint8_t>(m.state));
  v.model_id = m.model_id;
  v.samples_received = m.samples_received;
  v.rejected_samples = m.rejected_samples;
  v.dropped_samples = m.dropped_samples;
  v.deadline_misses = m.deadline_misses;
  v.intentions_published = m.intentions_published;
  v.plans_published = m.plans_published;
  v.stats_window = m.stats_window;
  v.recognise = {m.recognise.last_us, m.recognise.median_us, m.recognise.p99_us, m.recognise.max_us};
  v.plan = {m.plan.last_us, m.plan.median_us, m.plan.p99_us, m.plan.max_us};
  v.message = m.message;
  if (!status_buf_.fill(v).ok()) return false;
  return status_.write(status_buf_.msg()).ok();
}

int DdsTransport::publishers() noexcept { return static_cast<int>(hand_.matched_writers()); }

void DdsTransport::flush(std::int64_t timeout_ns) noexcept {
  (void)intention_.wait_for_acks(timeout_ns);
  (void)plan_.wait_for_acks(timeout_ns);
  (void)status_.wait_for_acks(timeout_ns);
}

}  // namespace mf::node
