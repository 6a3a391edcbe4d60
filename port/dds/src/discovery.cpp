#include "motionflow/dds/discovery.hpp"

#include <cstdio>
#include <cstring>

namespace mf::dds {

RemoteWriters::RemoteWriters() noexcept : status_(Result::error(Errc::kNotValid, "RemoteWriters: default-constructed")) {}

RemoteWriters::RemoteWriters(const Participant& p, const char* const* topics, int n) noexcept {
  if (!p.valid()) {
    status_ = Result::error(Errc::kNotValid, "RemoteWriters: participant not valid");
    return;
  }
  if (n < 0 || n > kMaxTopics) {
    status_ = Result::error(Errc::kBadParameter, "RemoteWriters: %d topics, at most %d", n, kMaxTopics);
    return;
  }
  for (int i = 0; i < n; ++i) {
    if (topics[i] == nullptr || std::strlen(topics[i]) >= kMaxTopicName) {
      status_ = Result::error(Errc::kBadParameter, "RemoteWriters: topic %d missing or too long", i);
      return;
    }
    std::strcpy(topics_[i], topics[i]);
  }
  n_topics_ = n;
  if (const dds_return_t rc = dds_get_guid(p.handle(), &own_); rc < 0) {
    status_ = Result::from_dds(rc, "RemoteWriters: dds_get_guid");
    return;
  }
  const dds_entity_t r = dds_create_reader(p.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (r < 0) {
    status_ = Result::from_dds(r, "RemoteWriters: dds_create_reader(DCPSPublication)");
    return;
  }
  reader_ = r;
}

RemoteWriters::~RemoteWriters() {
  if (reader_ > 0) (void)dds_delete(reader_);
}

bool RemoteWriters::refresh() noexcept {
  if (!valid()) return false;
  const int before = count_;
  for (;;) {
    void* buf[kTakeBatch] = {};
    dds_sample_info_t info[kTakeBatch];
    const dds_return_t n = dds_take(reader_, buf, info, kTakeBatch, kTakeBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const dds_instance_handle_t h = info[i].instance_handle;
      int at = -1;
      for (int k = 0; k < count_; ++k)
        if (tracked_[k] == h) at = k;
      if (info[i].instance_state != DDS_IST_ALIVE) {  // the writer is gone
        if (at >= 0) tracked_[at] = tracked_[--count_];
        continue;
      }
      if (!info[i].valid_data || at >= 0) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(buf[i]);
      if (e->topic_name == nullptr || std::memcmp(&e->participant_key, &own_, sizeof own_) == 0) continue;
      bool watched = false;
      for (int t = 0; t < n_topics_ && !watched; ++t) watched = std::strcmp(e->topic_name, topics_[t]) == 0;
      if (!watched) continue;
      if (count_ < kMaxTracked) tracked_[count_++] = h;
      std::snprintf(last_topic_, sizeof last_topic_, "%s", e->topic_name);
    }
    (void)dds_return_loan(reader_, buf, n);
    if (n < kTakeBatch) break;
  }
  return count_ != before;
}

}  // namespace mf::dds
