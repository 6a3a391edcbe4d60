// QoS profiles of motionflow's topics (see docs/transport.md for the reasons).
//
//   hand samples  sensor_data():     best effort, keep last 5, volatile   (= ROS 2 sensor data);
//                 the node's reader: sensor_data_counted(): best effort, keep all up to a
//                 limit, so a sample that finds the reader full is refused and counted
//                 (Reader::rejected_samples) rather than overwritten without a trace
//   intentions    reliable_latest(): reliable,    keep last 10, volatile  (= ROS 2 default)
//   plans         reliable_latest(): reliable,    keep last 10, volatile  (= ROS 2 default)
//   status        latched():         reliable,    keep last 1, transient local
//
// Writers offer XCDR1 only (what ROS 2 over rmw_cyclonedds speaks); readers accept XCDR1 and XCDR2.
#pragma once

#include <cstdint>

namespace mf::dds {

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };
enum class History : std::uint8_t { kKeepLast, kKeepAll };

struct QosProfile {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  History history = History::kKeepLast;
  std::int32_t depth = 10;  ///< keep-last depth (ignored for keep_all)
  /// Longest a reliable writer's write() blocks when its readers lag (then Errc::kTimeout).
  std::int64_t max_blocking_ns = 100'000'000;
  /// Resource limit: samples a reader holds at most (-1: no limit). With keep_all, a sample
  /// arriving at a full reader is refused: a best-effort one is dropped and counted as rejected
  /// (Reader::rejected_samples), a reliable one is held back by its writer until there is room.
  std::int32_t max_samples = -1;

  /// Best effort, keep last `depth`, volatile: a newer sample beats a retransmitted old one.
  static constexpr QosProfile sensor_data(std::int32_t depth = 5) noexcept {
    return {Reliability::kBestEffort, Durability::kVolatile, History::kKeepLast, depth, 0, -1};
  }
  /// Best effort, keep all up to `max_samples`, volatile: what a keep-last reader would
  /// overwrite silently when its taker falls behind is refused at the door and counted instead.
  /// Matches the same writers as sensor_data() (history is not a requested/offered policy).
  static constexpr QosProfile sensor_data_counted(std::int32_t max_samples) noexcept {
    return {Reliability::kBestEffort, Durability::kVolatile, History::kKeepAll, 1, 0, max_samples};
  }
  /// Reliable, keep last `depth`, volatile: every message arrives unless `depth` newer ones
  /// overtake it in a history.
  static constexpr QosProfile reliable_latest(std::int32_t depth = 10) noexcept {
    return {Reliability::kReliable, Durability::kVolatile, History::kKeepLast, depth, 100'000'000, -1};
  }
  /// Reliable, transient local, keep last 1: a reader that joins late gets the last message.
  static constexpr QosProfile latched() noexcept {
    return {Reliability::kReliable, Durability::kTransientLocal, History::kKeepLast, 1, 100'000'000, -1};
  }
};

constexpr QosProfile hand_qos() noexcept { return QosProfile::sensor_data(5); }
constexpr QosProfile intention_qos() noexcept { return QosProfile::reliable_latest(10); }
constexpr QosProfile plan_qos() noexcept { return QosProfile::reliable_latest(10); }
constexpr QosProfile status_qos() noexcept { return QosProfile::latched(); }

}  // namespace mf::dds
