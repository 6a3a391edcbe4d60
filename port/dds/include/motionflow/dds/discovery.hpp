// Writers of other participants on a few topics, from DDS discovery: how a node sees that a
// second node (or anything else) publishes on its own output topics.
//
// RemoteWriters reads the participant's built-in DCPSPublication topic (what discovery knows of
// every writer: its GUID, its participant's GUID, its topic). A writer counts when its topic is
// one of the watched ones and its participant is not ours; it stops counting when discovery
// reports it gone (deleted, or its lease expired: ~10 s for a killed process). Works the same
// with DDS Security (discovery is then authenticated; no topic permission is needed: the
// built-in topics are the participant's own cache).
//
// Cost: refresh() takes at most kTakeBatch loaned samples a call (no allocation on our side;
// Cyclone allocated them when discovery happened) and compares topic names: microseconds, call
// it every ~100 ms. Capacity: kMaxTracked writers (more are counted as that many).
#pragma once

#include <cstddef>
#include <cstdint>

#include <dds/dds.h>

#include "motionflow/dds/entities.hpp"
#include "motionflow/dds/result.hpp"

namespace mf::dds {

class RemoteWriters {
 public:
  static constexpr int kMaxTopics = 4;
  static constexpr int kMaxTracked = 16;
  static constexpr int kTakeBatch = 16;
  static constexpr std::size_t kMaxTopicName = 256;

  RemoteWriters() noexcept;
  /// Watches topics[0 .. n) (DDS names, e.g. "rt/motionflow/intention"; n <= kMaxTopics, each
  /// shorter than kMaxTopicName) for writers of participants other than p.
  RemoteWriters(const Participant& p, const char* const* topics, int n) noexcept;
  ~RemoteWriters();
  RemoteWriters(const RemoteWriters&) = delete;
  RemoteWriters& operator=(const RemoteWriters&) = delete;

  bool valid() const noexcept { return reader_ > 0; }
  const Result& status() const noexcept { return status_; }

  /// Takes what discovery reported since the last call. True when count() changed.
  bool refresh() noexcept;
  /// Writers of other participants currently known on the watched topics.
  int count() const noexcept { return count_; }
  /// The topic of the most recently seen one ("" if none).
  const char* topic() const noexcept { return last_topic_; }

 private:
  dds_entity_t reader_ = 0;
  dds_guid_t own_{};
  char topics_[kMaxTopics][kMaxTopicName] = {};
  int n_topics_ = 0;
  dds_instance_handle_t tracked_[kMaxTracked] = {};
  int count_ = 0;
  char last_topic_[kMaxTopicName] = {};
  Result status_;
};

}  // namespace mf::dds
