// The message types on the wire: the idlc-generated C structs (port/dds/idl/*.idl), their C++
// names, their type descriptors, and motionflow's bounds for what it writes.
//
// The DDS type names are those ROS 2 uses over rmw_cyclonedds (<pkg>::msg::dds_::<Msg>_), the
// layouts are the ROS 2 ones, the types are final (XCDR1) and keyless.
#pragma once

#include <cstdint>

#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "motionflow_msgs.h"
#include "std_msgs.h"
#include "trajectory_msgs.h"

namespace mf::dds {

namespace msg {
using Time = builtin_interfaces_msg_dds__Time_;
using Duration = builtin_interfaces_msg_dds__Duration_;
using Header = std_msgs_msg_dds__Header_;
using Point = geometry_msgs_msg_dds__Point_;
using PointStamped = geometry_msgs_msg_dds__PointStamped_;
using JointTrajectoryPoint = trajectory_msgs_msg_dds__JointTrajectoryPoint_;
using JointTrajectory = trajectory_msgs_msg_dds__JointTrajectory_;
using Intention = motionflow_msgs_msg_dds__Intention_;
using NodeStatus = motionflow_msgs_msg_dds__NodeStatus_;
}  // namespace msg

// ---- bounds -------------------------------------------------------------------------------
// ROS 2 sequences and strings are unbounded. What motionflow *writes* fits these bounds, so its
// writers use fixed arrays (no heap); the converters in convert.hpp return Errc::kCapacityExceeded
// beyond them. Received messages are checked against the same bounds by validate().
constexpr int kMaxJoints = 16;          ///< JointTrajectory.joint_names / per-point lengths
constexpr int kMaxPoints = 256;         ///< JointTrajectory.points
constexpr int kMaxNameLength = 64;      ///< a joint name, characters (without the NUL)
constexpr int kMaxFrameIdLength = 64;   ///< Header.frame_id, characters
constexpr int kMaxModelIdLength = 64;   ///< Intention.model_id / NodeStatus.model_id, characters
constexpr int kMaxClusters = 64;        ///< Intention.probabilities (the core allows K <= 64)
constexpr int kMaxMessageLength = 255;  ///< NodeStatus.message, characters (longer is truncated)

// ---- NodeStatus.state ----------------------------------------------------------------------
/// NodeStatus.state values (the constants of motionflow_msgs/msg/NodeStatus).
enum class NodeState : std::uint8_t {
  kBooting = motionflow_msgs_msg_dds__NodeStatus_Constants_BOOTING_,  ///< starting, model not loaded
  kWaiting = motionflow_msgs_msg_dds__NodeStatus_Constants_WAITING_,  ///< model loaded, no hand data
  kRunning = motionflow_msgs_msg_dds__NodeStatus_Constants_RUNNING_,  ///< recognising and planning
  kHolding = motionflow_msgs_msg_dds__NodeStatus_Constants_HOLDING_,  ///< alive, output paused (stale data)
  kFault = motionflow_msgs_msg_dds__NodeStatus_Constants_FAULT_,      ///< stopped by an error (see message)
};
const char* to_string(NodeState s) noexcept;

// ---- per-type facts for the templates -------------------------------------------------------
/// MsgTraits<T>: the idlc descriptor and the names of a message type.
template <typename T>
struct MsgTraits;

#define MF_DDS_MSG_TRAITS(T, DESC, DDS_NAME, ROS_NAME)                                  \
  template <>                                                                         \
  struct MsgTraits<T> {                                                               \
    static const dds_topic_descriptor_t* descriptor() noexcept { return &(DESC); }     \
    static constexpr const char* dds_type_name = DDS_NAME;                            \
    static constexpr const char* ros_type_name = ROS_NAME;                            \
  };

MF_DDS_MSG_TRAITS(msg::Time, builtin_interfaces_msg_dds__Time__desc, "builtin_interfaces::msg::dds_::Time_",
                  "builtin_interfaces/msg/Time")
MF_DDS_MSG_TRAITS(msg::Duration, builtin_interfaces_msg_dds__Duration__desc,
                  "builtin_interfaces::msg::dds_::Duration_", "builtin_interfaces/msg/Duration")
MF_DDS_MSG_TRAITS(msg::Header, std_msgs_msg_dds__Header__desc, "std_msgs::msg::dds_::Header_", "std_msgs/msg/Header")
MF_DDS_MSG_TRAITS(msg::Point, geometry_msgs_msg_dds__Point__desc, "geometry_msgs::msg::dds_::Point_",
                  "geometry_msgs/msg/Point")
MF_DDS_MSG_TRAITS(msg::PointStamped, geometry_msgs_msg_dds__PointStamped__desc,
                  "geometry_msgs::msg::dds_::PointStamped_", "geometry_msgs/msg/PointStamped")
MF_DDS_MSG_TRAITS(msg::JointTrajectoryPoint, trajectory_msgs_msg_dds__JointTrajectoryPoint__desc,
                  "trajectory_msgs::msg::dds_::JointTrajectoryPoint_", "trajectory_msgs/msg/JointTrajectoryPoint")
MF_DDS_MSG_TRAITS(msg::JointTrajectory, trajectory_msgs_msg_dds__JointTrajectory__desc,
                  "trajectory_msgs::msg::dds_::JointTrajectory_", "trajectory_msgs/msg/JointTrajectory")
MF_DDS_MSG_TRAITS(msg::Intention, motionflow_msgs_msg_dds__Intention__desc, "motionflow_msgs::msg::dds_::Intention_",
                  "motionflow_msgs/msg/Intention")
MF_DDS_MSG_TRAITS(msg::NodeStatus, motionflow_msgs_msg_dds__NodeStatus__desc,
                  "motionflow_msgs::msg::dds_::NodeStatus_", "motionflow_msgs/msg/NodeStatus")

#undef MF_DDS_MSG_TRAITS

}  // namespace mf::dds
