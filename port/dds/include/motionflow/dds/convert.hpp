// Converters between motionflow's data and the messages, without heap allocation.
//
// Writer side: a *Buffer object owns fixed arrays and a message whose sequences and strings
// point into them (_release = false, so Cyclone never frees them). fill() writes the message;
// msg() is what Writer<T>::write takes. A buffer is neither copyable nor movable (the message
// points into it); create it once (JointTrajectoryBuffer is ~120 KB: keep it off small stacks).
// Inputs beyond the bounds of types.hpp give Errc::kCapacityExceeded and leave the message
// unchanged; nothing is truncated silently (except NodeStatus.message, see there).
//
// Reader side: validate() checks a received message against the same bounds and for
// non-finite numbers; to_hand_sample() turns a PointStamped into numbers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "motionflow/dds/result.hpp"
#include "motionflow/dds/types.hpp"

namespace mf::dds {

// ---- time ---------------------------------------------------------------------------------
/// ROS 2 time of t_s seconds: sec = floor(t_s), nanosec = the rest rounded to the nanosecond
/// (in [0, 1e9)). Errc::kBadParameter when t_s is not finite or sec does not fit int32.
Result to_ros_time(double t_s, msg::Time& out) noexcept;
Result to_ros_duration(double d_s, msg::Duration& out) noexcept;
double to_seconds(const msg::Time& t) noexcept;
double to_seconds(const msg::Duration& d) noexcept;
/// A stamp as text without rounding: "sec.nanosec" (9 digits) for sec >= 0, else "%.9f" seconds.
void format_time(const msg::Time& t, char* buf, std::size_t n) noexcept;

// ---- hand samples (PointStamped) -------------------------------------------------------------
class PointStampedBuffer {
 public:
  PointStampedBuffer() noexcept;
  PointStampedBuffer(const PointStampedBuffer&) = delete;
  PointStampedBuffer& operator=(const PointStampedBuffer&) = delete;

  /// header.stamp = t_s, header.frame_id = frame_id (<= kMaxFrameIdLength chars), point = (x, y, z).
  Result fill(double t_s, double x, double y, double z, const char* frame_id) noexcept;
  const msg::PointStamped& msg() const noexcept { return msg_; }

 private:
  msg::PointStamped msg_;
  char frame_id_[kMaxFrameIdLength + 1];
};

/// One hand sample as the controller queues it (numbers, frame id, and whether it passed
/// validation). Plain data, 104 bytes.
struct HandSample {
  double t = 0;                ///< header.stamp in seconds
  double x = 0, y = 0, z = 0;  ///< point (m), in frame_id
  bool wire_ok = true;         ///< validate() passed
  std::uint64_t source = 0;    ///< the writer it came from (DDS publication handle; 0 = unknown)
  char frame_id[kMaxFrameIdLength + 1] = {};  ///< header.frame_id, cut at kMaxFrameIdLength
};

/// Copies stamp, point and frame id (cut at kMaxFrameIdLength) into out, always, and sets
/// out.wire_ok to the result of validate(in): Errc::kBadSample when a coordinate or the stamp
/// is not finite, nanosec >= 1e9, or the frame id is longer than kMaxFrameIdLength.
Result to_hand_sample(const msg::PointStamped& in, HandSample& out) noexcept;
Result validate(const msg::PointStamped& m) noexcept;

// ---- plans (JointTrajectory) -----------------------------------------------------------------
/// A plan as the core holds it: `points` points of `joints` joint values, addressed as
/// values[p * point_stride + j * joint_stride]. The defaults (0) mean dense point-major
/// (point_stride = joints, joint_stride = 1); a column-major Eigen matrix (points x joints)
/// has point_stride = 1, joint_stride = its outer stride.
struct PlanView {
  int joints = 0;
  int points = 0;
  const char* const* joint_names = nullptr;  ///< `joints` names (<= kMaxNameLength chars each)
  const double* positions = nullptr;         ///< required
  const double* velocities = nullptr;        ///< optional: null gives empty velocities
  const double* accelerations = nullptr;     ///< optional: null gives empty accelerations
  std::ptrdiff_t point_stride = 0;
  std::ptrdiff_t joint_stride = 0;
  /// time_from_start of each point in seconds; when null: t0_s + p * dt_s.
  const double* time_from_start_s = nullptr;
  double t0_s = 0;
  double dt_s = 0;
};

class JointTrajectoryBuffer {
 public:
  JointTrajectoryBuffer() noexcept;
  JointTrajectoryBuffer(const JointTrajectoryBuffer&) = delete;
  JointTrajectoryBuffer& operator=(const JointTrajectoryBuffer&) = delete;

  /// header = (stamp_s, frame_id); joint_names, points from plan; effort stays empty.
  /// Errc::kCapacityExceeded for joints > kMaxJoints, points > kMaxPoints or a name longer than
  /// kMaxNameLength; Errc::kBadParameter for null arrays, negative counts, non-finite values.
  Result fill(double stamp_s, const char* frame_id, const PlanView& plan) noexcept;
  const msg::JointTrajectory& msg() const noexcept { return msg_; }

 private:
  msg::JointTrajectory msg_;
  char frame_id_[kMaxFrameIdLength + 1];
  char names_[kMaxJoints][kMaxNameLength + 1];
  char* name_ptrs_[kMaxJoints];
  msg::JointTrajectoryPoint points_[kMaxPoints];
  double positions_[kMaxPoints * kMaxJoints];
  double velocities_[kMaxPoints * kMaxJoints];
  double accelerations_[kMaxPoints * kMaxJoints];
};

/// Bounds (joints, points, name lengths, frame id), per-point lengths (positions == joints;
/// velocities, accelerations, effort empty or == joints), finite numbers, nanosec < 1e9.
Result validate(const msg::JointTrajectory& m) noexcept;

// ---- intentions ------------------------------------------------------------------------------
struct IntentionView {
  double stamp_s = 0;                   ///< time of the newest hand sample used
  const char* frame_id = "";            ///< frame of the hand samples (and of goal)
  const char* model_id = "";
  std::uint32_t sequence_number = 0;
  std::uint32_t sample_count = 0;
  const double* probabilities = nullptr;  ///< `clusters` values
  int clusters = 0;
  int most_likely = -1;                 ///< -1 = no estimate
  double confidence = 0;
  bool goal_valid = false;
  double goal[3] = {0, 0, 0};
};

class IntentionBuffer {
 public:
  IntentionBuffer() noexcept;
  IntentionBuffer(const IntentionBuffer&) = delete;
  IntentionBuffer& operator=(const IntentionBuffer&) = delete;

  /// Errc::kCapacityExceeded for clusters > kMaxClusters or ids too long; Errc::kBadParameter
  /// for most_likely outside [-1, clusters), null probabilities with clusters > 0, non-finite values.
  Result fill(const IntentionView& v) noexcept;
  const msg::Intention& msg() const noexcept { return msg_; }

 private:
  msg::Intention msg_;
  char frame_id_[kMaxFrameIdLength + 1];
  char model_id_[kMaxModelIdLength + 1];
  double probabilities_[kMaxClusters];
};

Result validate(const msg::Intention& m) noexcept;

// ---- node status -----------------------------------------------------------------------------
struct CycleStats {
  double last_us = 0, median_us = 0, p99_us = 0, max_us = 0;
};

struct NodeStatusView {
  double stamp_s = 0;
  const char* frame_id = "";
  NodeState state = NodeState::kBooting;
  const char* model_id = "";
  std::uint64_t samples_received = 0;
  std::uint64_t rejected_samples = 0;
  std::uint64_t dropped_samples = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t intentions_published = 0;
  std::uint64_t plans_published = 0;
  std::uint32_t stats_window = 0;
  CycleStats recognise;
  CycleStats plan;
  const char* message = "";
};

class NodeStatusBuffer {
 public:
  NodeStatusBuffer() noexcept;
  NodeStatusBuffer(const NodeStatusBuffer&) = delete;
  NodeStatusBuffer& operator=(const NodeStatusBuffer&) = delete;

  /// Errc::kCapacityExceeded for a frame or model id too long. A message longer than
  /// kMaxMessageLength is truncated (ending in "...") rather than refused: a FAULT status must
  /// always go out.
  Result fill(const NodeStatusView& v) noexcept;
  const msg::NodeStatus& msg() const noexcept { return msg_; }

 private:
  msg::NodeStatus msg_;
  char frame_id_[kMaxFrameIdLength + 1];
  char model_id_[kMaxModelIdLength + 1];
  char message_[kMaxMessageLength + 1];
};

Result validate(const msg::NodeStatus& m) noexcept;

}  // namespace mf::dds
