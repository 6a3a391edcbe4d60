// What the controller counts: every hand sample it takes is accepted, rejected under one
// reason, or dropped; plans and publications are counted by outcome. Plain data, no
// allocation; read by the status message, the summary and the tests.
#pragma once

#include <cstdint>

namespace mf::controller {

/// Why a hand sample was rejected (each counted on its own).
enum class Reject : int {
  kMalformed = 0,  ///< failed the transport's validation (bounds, nanosec >= 1e9) with finite numbers
  kNonFinite,      ///< NaN/Inf stamp or coordinate
  kStale,          ///< stamp older than receipt time - stale threshold
  kFuture,         ///< stamp newer than receipt time + future threshold
  kBackwards,      ///< stamp not after the previous accepted sample's (equal included)
  kOtherSource,    ///< from a writer other than the one the node is locked on (Options::source_timeout_s)
  kOutsideWorkspace,  ///< farther from the training data's box than Options::workspace_margin allows
  kCount
};
constexpr int kRejectReasons = static_cast<int>(Reject::kCount);
const char* reject_name(Reject r) noexcept;  ///< "malformed", ...

struct Counters {
  std::uint64_t received = 0;   ///< samples taken from the transport
  std::uint64_t accepted = 0;
  std::uint64_t rejected[kRejectReasons] = {};
  std::uint64_t dropped_queue = 0;       ///< overwritten in the full queue
  std::uint64_t refused_reader = 0;      ///< refused by the transport's full reader (the loop fell behind)
  std::uint64_t lost_transport = 0;      ///< reported lost by the transport (gaps it saw)
  std::uint64_t dropped_kernel = 0;      ///< datagrams the kernel dropped on the node's sockets
  std::uint64_t source_switches = 0;     ///< times the node locked onto another hand writer
  std::uint64_t deadline_sample = 0;
  std::uint64_t deadline_plan = 0;
  std::uint64_t intentions = 0;
  std::uint64_t plans = 0;
  std::uint64_t plan_failures = 0;
  std::uint64_t plans_superseded = 0;    ///< finished after a new motion started: not published
  std::uint64_t replans_on_change = 0;   ///< plan requests triggered by a committed cluster change
  std::uint64_t motions = 0;             ///< motions started (first sample, after a hold, restart)
  std::uint64_t holds = 0;
  std::uint64_t restarts = 0;            ///< publisher restarts (consecutive backwards stamps)
  std::uint64_t publish_errors = 0;
  std::uint64_t transport_errors = 0;

  std::uint64_t rejected_total() const noexcept {
    std::uint64_t n = 0;
    for (std::uint64_t r : rejected) n += r;
    return n;
  }
  /// Every sample that did not reach classification: sent = received + refused + lost + kernel
  /// drops, and received = accepted + rejected + dropped_queue (docs/node.md, "Counting").
  std::uint64_t dropped_total() const noexcept { return dropped_queue + refused_reader + lost_transport + dropped_kernel; }
  std::uint64_t deadline_total() const noexcept { return deadline_sample + deadline_plan; }
};

}  // namespace mf::controller
