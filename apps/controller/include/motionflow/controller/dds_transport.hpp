// The controller's Transport over Cyclone DDS (motionflow::dds): hand samples from a
// PointStamped reader, intentions / plans / status to their writers. Used by motionflow-node.
//
// The hand reader is best effort (sensor data QoS) with history depth 4 x the node's queue
// capacity, and takes up to queue-capacity samples per take(); poll() takes until the reader is
// empty, so a burst overflows the node's queue (newest kept, drops counted) before it could
// overflow the DDS history (which would drop silently). No allocation in poll() / publish_*()
// on our side after the first messages of each shape (docs/transport.md).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "motionflow/dds/dds.hpp"
#include "motionflow/controller/transport.hpp"

namespace mf::controller {

struct DdsTransportConfig {
  int domain = 0;
  const char* dds_config = nullptr;  ///< nullptr: Cyclone's own configuration (CYCLONEDDS_URI)
  mf::dds::TopicNames topics;
  std::size_t queue_capacity = 32;
};

class DdsTransport final : public Transport {
 public:
  explicit DdsTransport(const DdsTransportConfig& cfg);
    /// Empty when every entity was created; else what failed.
  const std::string& error() const { return error_; }
  std::int32_t hand_history_depth() const { return depth_; }

  PollResult poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept override;
  mf::dds::Result publish_intention(const mf::dds::IntentionView& m) noexcept override;
  mf::dds::Result publish_plan(double stamp_s, const char* frame_id, const mf::dds::PlanView& m) noexcept override;
  mf::dds::Result publish_status(const mf::dds::NodeStatusView& m) noexcept override;
  int publishers() noexcept override;
  void wake() noexcept override { waitset_.interrupt(); }

  /// Before exit: wait (bounded) until the reliable readers acknowledged everything.
  void flush(std::int64_t timeout_ns) noexcept;

 private:
  std::int32_t depth_ = 0;
  mf::dds::Participant participant_;
  mf::dds::Reader<mf::dds::msg::PointStamped> hand_;
  mf::dds::Writer<mf::dds::msg::Intention> intention_;
  mf::dds::Writer<mf::dds::msg::JointTrajectory> plan_;
  mf::dds::Writer<mf::dds::msg::NodeStatus> status_;
  mf::dds::WaitSet waitset_;
  mf::dds::IntentionBuffer intention_buf_;
  std::unique_ptr<mf::dds::JointTrajectoryBuffer> plan_buf_;
  mf::dds::NodeStatusBuffer status_buf_;
  std::uint64_t lost_seen_ = 0;
  std::string error_;
};

}  // namespace mf::controller
