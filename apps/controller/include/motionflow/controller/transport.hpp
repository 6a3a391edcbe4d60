// What the controller needs from its transport: hand samples in, intentions, plans and status
// out, in the messages' own vocabulary (mf::dds views, the same structs the DDS buffers fill
// from). DdsTransport (dds_transport.hpp) is the Cyclone DDS one; tests/node plugs in a
// scripted fake.
//
// Contract for implementations: no allocation and no exceptions in poll() and publish_*() (the
// node's loop calls them every cycle); publish_*() return an error when the message was refused or
// not sent: their Result says why (mf::dds::Result, the transport layer's one error type; the
// node counts it and reports the last code). wake() is the only call made from another thread.
#pragma once

#include <cstddef>
#include <cstdint>

#include "motionflow/controller/sample_queue.hpp"
#include "motionflow/dds/convert.hpp"

namespace mf::controller {

struct PollResult {
  std::size_t taken = 0;   ///< samples moved into the queue (including any it dropped)
  std::uint64_t lost = 0;     ///< samples the transport reported lost since the last poll
  std::uint64_t refused = 0;  ///< samples its full reader refused since the last poll
  std::uint64_t kernel_drops = 0;  ///< datagrams the kernel dropped on its sockets since the last poll
  bool error = false;      ///< the wait or take failed (counted; the node carries on)
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Waits up to timeout_ns for hand samples, then moves every available one into `queue`
  /// (queue.push_slot()), oldest first, each with its writer in HandSample::source. Returns at
  /// once if samples are already there.
  virtual PollResult poll(std::int64_t timeout_ns, SampleQueue& queue) noexcept = 0;
  virtual mf::dds::Result publish_intention(const mf::dds::IntentionView& m) noexcept = 0;
  /// header = (stamp_s, frame_id), as JointTrajectoryBuffer::fill takes it.
  virtual mf::dds::Result publish_plan(double stamp_s, const char* frame_id, const mf::dds::PlanView& m) noexcept = 0;
  virtual mf::dds::Result publish_status(const mf::dds::NodeStatusView& m) noexcept = 0;
  /// Hand publishers currently matched; -1 if unknown.
  virtual int publishers() noexcept { return -1; }
  /// Writers of other participants on the node's own output topics (intention, plan, status):
  /// a second node on the same topics, whose messages a subscriber would mix with this one's.
  /// 0 if none (or unknown); other_writer_topic() names the topic of one of them.
  virtual int other_writers() noexcept { return 0; }
  virtual const char* other_writer_topic() noexcept { return ""; }
  /// Makes a current or the next poll() return early (thread-safe; called by the plan worker).
  virtual void wake() noexcept {}
};

}  // namespace mf::controller
