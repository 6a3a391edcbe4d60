// The controller's Transport over Cyclone DDS (motionflow::dds): hand samples from a
// PointStamped reader, intentions / plans / status to their writers. Used by motionflow-node.
//
// The hand reader is best effort, keep all, holding at most 4 x the node's queue capacity
// (QosProfile::sensor_data_counted; at least 64): a sample that arrives while it is full is
// refused and counted (PollResult::refused), never overwritten without a trace. It takes up to
// queue-capacity samples per take(); poll() takes until the reader is empty, so a burst
// overflows the node's queue (newest kept, drops counted) first. What never reaches the reader
// is counted too where it can be: gaps Cyclone reports (PollResult::lost) and datagrams the
// kernel dropped on the participant's sockets (port::UdpDropCounter, read at most every 100 ms,
// and at every poll with timeout 0: Node::drain() gets the final counts).
// Not countable: samples written before this reader matched their writer (discovery) and
// samples still in flight when their writer is deleted (docs/node.md, "Counting").
// Writers of other participants on the three output topics (a second node on the same topics)
// are watched through discovery (mf::dds::RemoteWriters, refreshed with the kernel counts) and
// reported by other_writers().
// No allocation in poll() / publish_*() on our side after the first messages of each shape
// (docs/transport.md).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "motionflow/dds/dds.hpp"
#include "motionflow/controller/transport.hpp"
#include "motionflow/port/socket_drops.hpp"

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
  int other_writers() noexcept override { return others_.count(); }
  const char* other_writer_topic() noexcept override { return others_.topic(); }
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
  mf::dds::RemoteWriters others_;
  mf::dds::IntentionBuffer intention_buf_;
  std::unique_ptr<mf::dds::JointTrajectoryBuffer> plan_buf_;
  mf::dds::NodeStatusBuffer status_buf_;
  std::uint64_t lost_seen_ = 0;
  std::uint64_t refused_seen_ = 0;
  mf::port::UdpDropCounter kernel_;
  std::uint64_t kernel_seen_ = 0;
  std::int64_t kernel_next_ns_ = 0;
  std::string error_;
};

}  // namespace mf::controller
