// Topic names. DDS topic names follow ROS 2's convention: the ROS 2 topic /a/b is the DDS
// topic rt/a/b. Defaults: rt/motionflow/{hand,intention,plan,status}; a namespace puts them
// under rt/<ns>/motionflow/..., and each name can be set on its own.
#pragma once

#include <cstddef>
#include <string>

#include "motionflow/dds/result.hpp"

namespace mf::dds {

constexpr const char* kDefaultHandTopic = "rt/motionflow/hand";            ///< geometry_msgs/PointStamped
constexpr const char* kDefaultIntentionTopic = "rt/motionflow/intention";  ///< motionflow_msgs/Intention
constexpr const char* kDefaultPlanTopic = "rt/motionflow/plan";            ///< trajectory_msgs/JointTrajectory
constexpr const char* kDefaultStatusTopic = "rt/motionflow/status";        ///< motionflow_msgs/NodeStatus

struct TopicNames {
  std::string hand = kDefaultHandTopic;
  std::string intention = kDefaultIntentionTopic;
  std::string plan = kDefaultPlanTopic;
  std::string status = kDefaultStatusTopic;

  /// The defaults under ROS 2 namespace ns ("" or "/" = none; "robot1" or "/robot1/" =
  /// rt/robot1/motionflow/...). An invalid namespace leaves the defaults and returns an error.
  static TopicNames in_namespace(const char* ns, Result* status = nullptr);
};

/// The DDS topic name of a ROS 2 topic name: "/motionflow/hand" or "motionflow/hand" gives
/// "rt/motionflow/hand". Rejects empty names, "//", a trailing '/', and characters ROS 2 does
/// not allow (only [A-Za-z0-9_/] and no leading digit in a token). Writes into buf (NUL terminated).
Result ros_topic_to_dds(const char* ros_name, char* buf, std::size_t size) noexcept;

/// A topic name as users give it (command lines, configuration): a DDS name "rt/a/b", kept, or
/// a ROS 2 name "/a/b" or "a/b", mapped to "rt/a/b". Either way the ROS 2 part is checked as in
/// ros_topic_to_dds. On error *out is left as it was.
Result dds_topic_name(const std::string& name, std::string* out);

}  // namespace mf::dds
