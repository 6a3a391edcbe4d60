#include "motionflow/dds/convert.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace mf::dds {

namespace {

constexpr double kNsPerS = 1e9;

// Length of s if it has at most max characters, else max + 1 (s may be unterminated past it).
std::size_t bounded_len(const char* s, std::size_t max) noexcept {
  std::size_t n = 0;
  while (n <= max && s[n] != '\0') ++n;
  return n;
}

// Copies s (<= max chars) into dst[max + 1]; capacity_exceeded names `what`.
Result copy_bounded(char* dst, std::size_t max, const char* s, const char* what) noexcept {
  if (s == nullptr) s = "";
  const std::size_t n = bounded_len(s, max);
  if (n > max)
    return Result::error(Errc::kCapacityExceeded, "%s longer than %zu characters ('%.24s...')", what, max, s);
  std::memcpy(dst, s, n);
  dst[n] = '\0';
  return Result();
}

Result check_bounded(const char* s, std::size_t max, const char* what) noexcept {
  if (s == nullptr) return Result::error(Errc::kBadSample, "%s is null", what);
  if (bounded_len(s, max) > max)
    return Result::error(Errc::kBadSample, "%s longer than %zu characters", what, max);
  return Result();
}

template <typename Seq, typename Elem>
void point_seq(Seq& seq, Elem* buffer, std::uint32_t length, std::uint32_t maximum) noexcept {
  seq._maximum = maximum;
  seq._length = length;
  seq._buffer = buffer;
  seq._release = false;  // our storage: Cyclone must never free it
}

Result to_stamp(double t_s, std::int32_t& sec, std::uint32_t& nanosec, const char* what) noexcept {
  if (!std::isfinite(t_s)) return Result::error(Errc::kBadParameter, "%s: time is not finite", what);
  double s = std::floor(t_s);
  double ns = std::round((t_s - s) * kNsPerS);
  if (ns >= kNsPerS) {
    s += 1.0;
    ns -= kNsPerS;
  }
  if (s < -2147483648.0 || s > 2147483647.0)
    return Result::error(Errc::kBadParameter, "%s: %.3f s does not fit int32 seconds", what, t_s);
  sec = static_cast<std::int32_t>(s);
  nanosec = static_cast<std::uint32_t>(ns);
  return Result();
}

bool finite3(double a, double b, double c) noexcept { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

Result validate_header(const msg::Header& h, const char* what) noexcept {
  if (h.stamp_.nanosec_ >= 1000000000u)
    return Result::error(Errc::kBadSample, "%s: header.stamp.nanosec %u >= 1e9", what, h.stamp_.nanosec_);
  if (Result r = check_bounded(h.frame_id_, kMaxFrameIdLength, "header.frame_id"); !r)
    return Result::error(Errc::kBadSample, "%s: %s", what, r.message());
  return Result();
}

}  // namespace

// ---- time ---------------------------------------------------------------------------------
namespace {
// Time and Duration have the same two members; out is left as it was on error.
template <class SecNanosec>
Result to_sec_nanosec(double s, SecNanosec& out, const char* what) noexcept {
  std::int32_t sec = 0;
  std::uint32_t ns = 0;
  Result r = to_stamp(s, sec, ns, what);
  if (r) {
    out.sec_ = sec;
    out.nanosec_ = ns;
  }
  return r;
}
}  // namespace

Result to_ros_time(double t_s, msg::Time& out) noexcept { return to_sec_nanosec(t_s, out, "to_ros_time"); }
Result to_ros_duration(double d_s, msg::Duration& out) noexcept { return to_sec_nanosec(d_s, out, "to_ros_duration"); }

double to_seconds(const msg::Time& t) noexcept { return static_cast<double>(t.sec_) + static_cast<double>(t.nanosec_) / kNsPerS; }
void format_time(const msg::Time& t, char* buf, std::size_t n) noexcept {
  if (t.sec_ >= 0)
    std::snprintf(buf, n, "%d.%09u", t.sec_, t.nanosec_);
  else
    std::snprintf(buf, n, "%.9f", to_seconds(t));
}
double to_seconds(const msg::Duration& d) noexcept {
  return static_cast<double>(d.sec_) + static_cast<double>(d.nanosec_) / kNsPerS;
}

// ---- PointStamped --------------------------------------------------------------------------
PointStampedBuffer::PointStampedBuffer() noexcept : msg_{} {
  frame_id_[0] = '\0';
  msg_.header_.frame_id_ = frame_id_;
}

Result PointStampedBuffer::fill(double t_s, double x, double y, double z, const char* frame_id) noexcept {
  msg::Time stamp{};
  if (Result r = to_ros_time(t_s, stamp); !r) return r;
  if (!finite3(x, y, z)) return Result::error(Errc::kBadParameter, "PointStamped: position is not finite");
  if (Result r = copy_bounded(frame_id_, kMaxFrameIdLength, frame_id, "PointStamped: frame_id"); !r) return r;
  msg_.header_.stamp_ = stamp;
  msg_.header_.frame_id_ = frame_id_;
  msg_.point_.x_ = x;
  msg_.point_.y_ = y;
  msg_.point_.z_ = z;
  return Result();
}

Result validate(const msg::PointStamped& m) noexcept {
  if (Result r = validate_header(m.header_, "PointStamped"); !r) return r;
  if (!finite3(m.point_.x_, m.point_.y_, m.point_.z_))
    return Result::error(Errc::kBadSample, "PointStamped: position is not finite");
  return Result();
}

Result to_hand_sample(const msg::PointStamped& in, HandSample& out) noexcept {
  out.t = to_seconds(in.header_.stamp_);
  out.x = in.point_.x_;
  out.y = in.point_.y_;
  out.z = in.point_.z_;
  const char* f = in.header_.frame_id_ ? in.header_.frame_id_ : "";
  std::size_t n = 0;
  while (n < static_cast<std::size_t>(kMaxFrameIdLength) && f[n] != '\0') {
    out.frame_id[n] = f[n];
    ++n;
  }
  out.frame_id[n] = '\0';
  Result r = validate(in);
  out.wire_ok = r.ok();
  return r;
}

// ---- JointTrajectory -----------------------------------------------------------------------
JointTrajectoryBuffer::JointTrajectoryBuffer() noexcept : msg_{} {
  frame_id_[0] = '\0';
  msg_.header_.frame_id_ = frame_id_;
  for (int j = 0; j < kMaxJoints; ++j) {
    names_[j][0] = '\0';
    name_ptrs_[j] = names_[j];
  }
  for (int p = 0; p < kMaxPoints; ++p) points_[p] = msg::JointTrajectoryPoint{};
  point_seq(msg_.joint_names_, name_ptrs_, 0, kMaxJoints);
  point_seq(msg_.points_, points_, 0, kMaxPoints);
}

Result JointTrajectoryBuffer::fill(double stamp_s, const char* frame_id, const PlanView& plan) noexcept {
  const int J = plan.joints;
  const int T = plan.points;
  if (J < 0 || T < 0) return Result::error(Errc::kBadParameter, "JointTrajectory: negative joints (%d) or points (%d)", J, T);
  if (J > kMaxJoints)
    return Result::error(Errc::kCapacityExceeded, "JointTrajectory: %d joints exceed the capacity of %d (kMaxJoints)", J,
                         kMaxJoints);
  if (T > kMaxPoints)
    return Result::error(Errc::kCapacityExceeded, "JointTrajectory: %d points exceed the capacity of %d (kMaxPoints)", T,
                         kMaxPoints);
  if (J > 0 && plan.joint_names == nullptr) return Result::error(Errc::kBadParameter, "JointTrajectory: no joint names");
  if (J > 0 && T > 0 && plan.positions == nullptr) return Result::error(Errc::kBadParameter, "JointTrajectory: no positions");
  if (T > 0 && plan.time_from_start_s == nullptr && !(std::isfinite(plan.t0_s) && std::isfinite(plan.dt_s)))
    return Result::error(Errc::kBadParameter, "JointTrajectory: t0/dt not finite");
  for (int j = 0; j < J; ++j) {
    const char* name = plan.joint_names[j];
    if (name == nullptr) return Result::error(Errc::kBadParameter, "JointTrajectory: joint name %d is null", j);
    if (bounded_len(name, kMaxNameLength) > kMaxNameLength)
      return Result::error(Errc::kCapacityExceeded,
                           "JointTrajectory: joint name %d longer than %d characters (kMaxNameLength): '%.24s...'", j,
                           kMaxNameLength, name);
  }
  const std::ptrdiff_t ps = plan.point_stride != 0 ? plan.point_stride : J;
  const std::ptrdiff_t js = plan.joint_stride != 0 ? plan.joint_stride : 1;
  const double* src[3] = {plan.positions, plan.velocities, plan.accelerations};
  const char* src_name[3] = {"positions", "velocities", "accelerations"};
  // Check every value before writing anything: a refused plan leaves the message as it was.
  for (int k = 0; k < 3; ++k) {
    if (src[k] == nullptr) continue;
    for (int p = 0; p < T; ++p)
      for (int j = 0; j < J; ++j)
        if (!std::isfinite(src[k][p * ps + j * js]))
          return Result::error(Errc::kBadParameter, "JointTrajectory: %s[%d][%d] is not finite", src_name[k], p, j);
  }
  msg::Duration tfs[1];
  for (int p = 0; p < T; ++p) {
    const double t = plan.time_from_start_s != nullptr ? plan.time_from_start_s[p] : plan.t0_s + p * plan.dt_s;
    if (Result r = to_ros_duration(t, tfs[0]); !r)
      return Result::error(Errc::kBadParameter, "JointTrajectory: time_from_start of point %d: %s", p, r.message());
  }
  msg::Time stamp{};
  if (Result r = to_ros_time(stamp_s, stamp); !r) return r;
  if (Result r = copy_bounded(frame_id_, kMaxFrameIdLength, frame_id, "JointTrajectory: frame_id"); !r) return r;

  msg_.header_.stamp_ = stamp;
  msg_.header_.frame_id_ = frame_id_;
  for (int j = 0; j < J; ++j) {
    (void)copy_bounded(names_[j], kMaxNameLength, plan.joint_names[j], "joint name");
    name_ptrs_[j] = names_[j];
  }
  point_seq(msg_.joint_names_, name_ptrs_, static_cast<std::uint32_t>(J), kMaxJoints);
  double* dst[3] = {positions_, velocities_, accelerations_};
  const std::uint32_t uj = static_cast<std::uint32_t>(J);
  for (int p = 0; p < T; ++p) {
    msg::JointTrajectoryPoint& pt = points_[p];
    for (int k = 0; k < 3; ++k) {
      double* row = dst[k] + p * kMaxJoints;
      if (src[k] != nullptr)
        for (int j = 0; j < J; ++j) row[j] = src[k][p * ps + j * js];
      const std::uint32_t len = src[k] != nullptr ? uj : 0u;
      if (k == 0) point_seq(pt.positions_, row, len, kMaxJoints);
      if (k == 1) point_seq(pt.velocities_, row, len, kMaxJoints);
      if (k == 2) point_seq(pt.accelerations_, row, len, kMaxJoints);
    }
    point_seq(pt.effort_, static_cast<double*>(nullptr), 0, 0);
    const double t = plan.time_from_start_s != nullptr ? plan.time_from_start_s[p] : plan.t0_s + p * plan.dt_s;
    (void)to_ros_duration(t, pt.time_from_start_);
  }
  point_seq(msg_.points_, points_, static_cast<std::uint32_t>(T), kMaxPoints);
  return Result();
}

Result validate(const msg::JointTrajectory& m) noexcept {
  if (Result r = validate_header(m.header_, "JointTrajectory"); !r) return r;
  const std::uint32_t J = m.joint_names_._length;
  const std::uint32_t T = m.points_._length;
  if (J > static_cast<std::uint32_t>(kMaxJoints))
    return Result::error(Errc::kBadSample, "JointTrajectory: %u joints exceed kMaxJoints %d", J, kMaxJoints);
  if (T > static_cast<std::uint32_t>(kMaxPoints))
    return Result::error(Errc::kBadSample, "JointTrajectory: %u points exceed kMaxPoints %d", T, kMaxPoints);
  if ((J > 0 && m.joint_names_._buffer == nullptr) || (T > 0 && m.points_._buffer == nullptr))
    return Result::error(Errc::kBadSample, "JointTrajectory: null sequence buffer");
  for (std::uint32_t j = 0; j < J; ++j)
    if (Result r = check_bounded(m.joint_names_._buffer[j], kMaxNameLength, "joint name"); !r)
      return Result::error(Errc::kBadSample, "JointTrajectory: joint %u: %s", j, r.message());
  for (std::uint32_t p = 0; p < T; ++p) {
    const msg::JointTrajectoryPoint& pt = m.points_._buffer[p];
    const dds_sequence_double* seqs[4] = {&pt.positions_, &pt.velocities_, &pt.accelerations_, &pt.effort_};
    const char* names[4] = {"positions", "velocities", "accelerations", "effort"};
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t n = seqs[k]->_length;
      const bool ok_len = k == 0 ? n == J : (n == 0 || n == J);
      if (!ok_len)
        return Result::error(Errc::kBadSample, "JointTrajectory: point %u has %u %s for %u joints", p, n, names[k], J);
      if (n > 0 && seqs[k]->_buffer == nullptr)
        return Result::error(Errc::kBadSample, "JointTrajectory: point %u: null %s buffer", p, names[k]);
      for (std::uint32_t j = 0; j < n; ++j)
        if (!std::isfinite(seqs[k]->_buffer[j]))
          return Result::error(Errc::kBadSample, "JointTrajectory: point %u: %s[%u] not finite", p, names[k], j);
    }
    if (pt.time_from_start_.nanosec_ >= 1000000000u)
      return Result::error(Errc::kBadSample, "JointTrajectory: point %u: time_from_start.nanosec >= 1e9", p);
  }
  return Result();
}

// ---- Intention -----------------------------------------------------------------------------
IntentionBuffer::IntentionBuffer() noexcept : msg_{} {
  frame_id_[0] = '\0';
  model_id_[0] = '\0';
  msg_.header_.frame_id_ = frame_id_;
  msg_.model_id_ = model_id_;
  point_seq(msg_.probabilities_, probabilities_, 0, kMaxClusters);
  msg_.most_likely_ = -1;
}

namespace {
// The header stamp, frame id and model id of an Intention or a NodeStatus, checked into
// temporaries: on error nothing of the message has been written.
struct StampedIds {
  msg::Time stamp{};
  char frame[kMaxFrameIdLength + 1];
  char model[kMaxModelIdLength + 1];
};
Result check_stamped_ids(double stamp_s, const char* frame_id, const char* model_id, const char* frame_what,
                         const char* model_what, StampedIds& out) noexcept {
  if (Result r = to_ros_time(stamp_s, out.stamp); !r) return r;
  if (Result r = copy_bounded(out.frame, kMaxFrameIdLength, frame_id, frame_what); !r) return r;
  return copy_bounded(out.model, kMaxModelIdLength, model_id, model_what);
}
}  // namespace

Result IntentionBuffer::fill(const IntentionView& v) noexcept {
  if (v.clusters < 0) return Result::error(Errc::kBadParameter, "Intention: negative cluster count %d", v.clusters);
  if (v.clusters > kMaxClusters)
    return Result::error(Errc::kCapacityExceeded, "Intention: %d clusters exceed the capacity of %d (kMaxClusters)",
                         v.clusters, kMaxClusters);
  if (v.clusters > 0 && v.probabilities == nullptr) return Result::error(Errc::kBadParameter, "Intention: no probabilities");
  if (v.most_likely < -1 || v.most_likely >= v.clusters)
    return Result::error(Errc::kBadParameter, "Intention: most_likely %d outside [-1, %d)", v.most_likely, v.clusters);
  for (int k = 0; k < v.clusters; ++k)
    if (!std::isfinite(v.probabilities[k]))
      return Result::error(Errc::kBadParameter, "Intention: probabilities[%d] not finite", k);
  if (!std::isfinite(v.confidence)) return Result::error(Errc::kBadParameter, "Intention: confidence not finite");
  if (!finite3(v.goal[0], v.goal[1], v.goal[2])) return Result::error(Errc::kBadParameter, "Intention: goal not finite");
  StampedIds ids;
  if (Result r = check_stamped_ids(v.stamp_s, v.frame_id, v.model_id, "Intention: frame_id", "Intention: model_id", ids); !r)
    return r;
  std::memcpy(frame_id_, ids.frame, sizeof ids.frame);
  std::memcpy(model_id_, ids.model, sizeof ids.model);
  msg_.header_.stamp_ = ids.stamp;
  msg_.header_.frame_id_ = frame_id_;
  msg_.model_id_ = model_id_;
  msg_.sequence_number_ = v.sequence_number;
  msg_.sample_count_ = v.sample_count;
  for (int k = 0; k < v.clusters; ++k) probabilities_[k] = v.probabilities[k];
  point_seq(msg_.probabilities_, probabilities_, static_cast<std::uint32_t>(v.clusters), kMaxClusters);
  msg_.most_likely_ = v.most_likely;
  msg_.confidence_ = v.confidence;
  msg_.goal_valid_ = v.goal_valid;
  msg_.goal_.x_ = v.goal[0];
  msg_.goal_.y_ = v.goal[1];
  msg_.goal_.z_ = v.goal[2];
  return Result();
}

Result validate(const msg::Intention& m) noexcept {
  if (Result r = validate_header(m.header_, "Intention"); !r) return r;
  if (Result r = check_bounded(m.model_id_, kMaxModelIdLength, "Intention: model_id"); !r) return r;
  const std::uint32_t K = m.probabilities_._length;
  if (K > static_cast<std::uint32_t>(kMaxClusters))
    return Result::error(Errc::kBadSample, "Intention: %u probabilities exceed kMaxClusters %d", K, kMaxClusters);
  if (K > 0 && m.probabilities_._buffer == nullptr) return Result::error(Errc::kBadSample, "Intention: null probabilities");
  for (std::uint32_t k = 0; k < K; ++k)
    if (!std::isfinite(m.probabilities_._buffer[k]))
      return Result::error(Errc::kBadSample, "Intention: probabilities[%u] not finite", k);
  if (m.most_likely_ < -1 || m.most_likely_ >= static_cast<std::int64_t>(K))
    return Result::error(Errc::kBadSample, "Intention: most_likely %d outside [-1, %u)", static_cast<int>(m.most_likely_), K);
  if (!std::isfinite(m.confidence_) || !finite3(m.goal_.x_, m.goal_.y_, m.goal_.z_))
    return Result::error(Errc::kBadSample, "Intention: confidence or goal not finite");
  return Result();
}

// ---- NodeStatus ----------------------------------------------------------------------------
NodeStatusBuffer::NodeStatusBuffer() noexcept : msg_{} {
  frame_id_[0] = '\0';
  model_id_[0] = '\0';
  message_[0] = '\0';
  msg_.header_.frame_id_ = frame_id_;
  msg_.model_id_ = model_id_;
  msg_.message_ = message_;
}

Result NodeStatusBuffer::fill(const NodeStatusView& v) noexcept {
  const CycleStats* cs[2] = {&v.recognise, &v.plan};
  for (const CycleStats* c : cs)
    if (!(std::isfinite(c->last_us) && std::isfinite(c->median_us) && std::isfinite(c->p99_us) && std::isfinite(c->max_us)))
      return Result::error(Errc::kBadParameter, "NodeStatus: cycle time not finite");
  if (static_cast<int>(v.state) > static_cast<int>(NodeState::kFault))
    return Result::error(Errc::kBadParameter, "NodeStatus: state %d unknown", static_cast<int>(v.state));
  StampedIds ids;
  if (Result r = check_stamped_ids(v.stamp_s, v.frame_id, v.model_id, "NodeStatus: frame_id", "NodeStatus: model_id", ids);
      !r)
    return r;
  std::memcpy(frame_id_, ids.frame, sizeof ids.frame);
  std::memcpy(model_id_, ids.model, sizeof ids.model);
  const char* text = v.message != nullptr ? v.message : "";
  const std::size_t n = bounded_len(text, kMaxMessageLength);
  if (n <= static_cast<std::size_t>(kMaxMessageLength)) {
    std::memcpy(message_, text, n);
    message_[n] = '\0';
  } else {
    std::memcpy(message_, text, kMaxMessageLength - 3);
    std::memcpy(message_ + kMaxMessageLength - 3, "...", 4);
  }
  msg_.header_.stamp_ = ids.stamp;
  msg_.header_.frame_id_ = frame_id_;
  msg_.state_ = static_cast<std::uint8_t>(v.state);
  msg_.model_id_ = model_id_;
  msg_.samples_received_ = v.samples_received;
  msg_.rejected_samples_ = v.rejected_samples;
  msg_.dropped_samples_ = v.dropped_samples;
  msg_.deadline_misses_ = v.deadline_misses;
  msg_.intentions_published_ = v.intentions_published;
  msg_.plans_published_ = v.plans_published;
  msg_.stats_window_ = v.stats_window;
  msg_.last_recognise_us_ = v.recognise.last_us;
  msg_.median_recognise_us_ = v.recognise.median_us;
  msg_.p99_recognise_us_ = v.recognise.p99_us;
  msg_.max_recognise_us_ = v.recognise.max_us;
  msg_.last_plan_us_ = v.plan.last_us;
  msg_.median_plan_us_ = v.plan.median_us;
  msg_.p99_plan_us_ = v.plan.p99_us;
  msg_.max_plan_us_ = v.plan.max_us;
  msg_.message_ = message_;
  return Result();
}

Result validate(const msg::NodeStatus& m) noexcept {
  if (Result r = validate_header(m.header_, "NodeStatus"); !r) return r;
  if (m.state_ > static_cast<std::uint8_t>(NodeState::kFault))
    return Result::error(Errc::kBadSample, "NodeStatus: state %u unknown", static_cast<unsigned>(m.state_));
  if (Result r = check_bounded(m.model_id_, kMaxModelIdLength, "NodeStatus: model_id"); !r) return r;
  // Another publisher's message may be longer than ours: accept any length.
  if (m.message_ == nullptr) return Result::error(Errc::kBadSample, "NodeStatus: message is null");
  return Result();
}

}  // namespace mf::dds
