// RAII wrappers over the Cyclone DDS C API: Participant, Topic<T>, Writer<T>, Reader<T>, WaitSet.
//
// Conventions
// - Constructors never throw: an object whose creation failed is !valid(), status() says why,
//   and every call on it returns Errc::kNotValid. Objects are move-only.
// - Entities may be destroyed in any order (deleting a participant deletes its children in
//   Cyclone; a later delete of a child is harmless).
// - Hot-path calls (Writer::write, Reader::take, Reader::wait, WaitSet::wait) do not allocate in
//   this wrapper. Cyclone itself allocates: dds_write serialises into a fresh buffer, and a
//   received sample's CDR is held in a buffer Cyclone allocated on receipt. Reader::take
//   deserialises into samples the reader preallocated; there Cyclone reuses each sample's
//   sequence buffers (realloc only when an incoming sequence is longer than any before in that
//   slot) and strings (realloc only when an incoming string is longer than the one it replaces).
//   docs/transport.md has the measured counts.
// - Timeouts are in nanoseconds; kInfinite waits forever.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <dds/dds.h>

#include "motionflow/dds/qos.hpp"
#include "motionflow/dds/result.hpp"
#include "motionflow/dds/types.hpp"

namespace mf::dds {

constexpr std::int64_t kInfinite = DDS_INFINITY;

// ---- Participant -------------------------------------------------------------------------
class Participant {
 public:
  Participant() noexcept;
  /// Joins DDS domain domain_id (0..232).
  /// config == nullptr: Cyclone's own configuration (the CYCLONEDDS_URI environment variable).
  /// Otherwise config (XML and/or file:// URIs, e.g. loopback_config()) configures the domain:
  /// the first Participant of a domain in this process creates the domain with it, and later
  /// ones join that domain whatever their config (one process = one configuration per domain).
  /// If the domain already exists because of code outside this library, config is ignored.
  explicit Participant(int domain_id, const char* config = nullptr) noexcept;
  ~Participant();
  Participant(Participant&& o) noexcept;
  Participant& operator=(Participant&& o) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  bool valid() const noexcept { return handle_ > 0; }
  explicit operator bool() const noexcept { return valid(); }
  const Result& status() const noexcept { return status_; }
  dds_entity_t handle() const noexcept { return handle_; }
  int domain_id() const noexcept { return domain_id_; }

 private:
  void release() noexcept;
  dds_entity_t handle_ = 0;
  int domain_id_ = -1;
  bool holds_domain_ref_ = false;
  Result status_;
};

namespace detail {

class TopicBase {
 public:
  bool valid() const noexcept { return handle_ > 0; }
  explicit operator bool() const noexcept { return valid(); }
  const Result& status() const noexcept { return status_; }
  dds_entity_t handle() const noexcept { return handle_; }
  dds_entity_t participant() const noexcept { return participant_; }
  const dds_topic_descriptor_t* descriptor() const noexcept { return desc_; }

  ~TopicBase();
  TopicBase(TopicBase&& o) noexcept;
  TopicBase& operator=(TopicBase&& o) noexcept;
  TopicBase(const TopicBase&) = delete;
  TopicBase& operator=(const TopicBase&) = delete;

  TopicBase() noexcept;
  TopicBase(const Participant& p, const dds_topic_descriptor_t* desc, const char* name) noexcept;

 private:
  void release() noexcept;
  dds_entity_t handle_ = 0;
  dds_entity_t participant_ = 0;
  const dds_topic_descriptor_t* desc_ = nullptr;
  Result status_;
};

}  // namespace detail

// ---- Topic -------------------------------------------------------------------------------
/// A topic of message type T (one of the msg:: types). Writer and Reader make their own when
/// given a name; a Topic is needed only to share one between several endpoints (it must then
/// outlive them: Cyclone refuses to delete a topic that still has readers or writers).
template <typename T>
class Topic : public detail::TopicBase {
 public:
  Topic() noexcept = default;
  Topic(const Participant& p, const char* name) noexcept : TopicBase(p, MsgTraits<T>::descriptor(), name) {}
};

namespace detail {

class WriterBase {
 public:
  bool valid() const noexcept { return handle_ > 0; }
  explicit operator bool() const noexcept { return valid(); }
  const Result& status() const noexcept { return status_; }
  dds_entity_t handle() const noexcept { return handle_; }

  /// Readers currently matched (discovered and QoS-compatible).
  std::uint32_t matched_readers() const noexcept;
  /// Waits until at least n readers are matched (setup-time helper; polls every millisecond).
  Result wait_for_readers(std::uint32_t n, std::int64_t timeout_ns) const noexcept;
  /// Readers seen that asked for an incompatible QoS (e.g. reliable reader, best-effort writer).
  std::uint32_t incompatible_qos_count() const noexcept;
  /// Blocks until every matched reliable reader acknowledged all samples written (e.g. before
  /// the process exits), or Errc::kTimeout.
  Result wait_for_acks(std::int64_t timeout_ns) const noexcept;

  ~WriterBase();
  WriterBase(WriterBase&& o) noexcept;
  WriterBase& operator=(WriterBase&& o) noexcept;
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

 protected:
  WriterBase() noexcept;
  WriterBase(const Participant& p, TopicBase&& own_topic, const QosProfile& qos) noexcept;
  WriterBase(const TopicBase& topic, const QosProfile& qos) noexcept;
  Result write_raw(const void* sample) noexcept;
  Result write_raw(const void* sample, std::int64_t source_timestamp_ns) noexcept;

 private:
  void create(dds_entity_t participant, const TopicBase& topic, const QosProfile& qos) noexcept;
  void release() noexcept;
  TopicBase own_topic_;
  dds_entity_t handle_ = 0;
  Result status_;
};

class ReaderBase {
 public:
  bool valid() const noexcept { return handle_ > 0; }
  explicit operator bool() const noexcept { return valid(); }
  const Result& status() const noexcept { return status_; }
  dds_entity_t handle() const noexcept { return handle_; }
  /// The read condition (any sample state) a WaitSet attaches to.
  dds_entity_t read_condition() const noexcept { return readcond_; }

  /// Samples one take() can return.
  std::size_t capacity() const noexcept { return capacity_; }

  /// Takes up to capacity() samples out of the reader into its preallocated slots, replacing
  /// what the previous take() returned. Afterwards slots [0, count()) hold valid data, oldest
  /// first; notifications without data (a writer went away) are counted in invalid_count() and
  /// not returned. No data is not an error (count() == 0).
  Result take() noexcept;
  std::size_t count() const noexcept { return count_; }
  std::size_t invalid_count() const noexcept { return invalid_; }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }

  /// Blocks until data is available (ok), or timeout_ns passed (Errc::kTimeout).
  Result wait(std::int64_t timeout_ns) noexcept;

  /// Writers currently matched.
  std::uint32_t matched_writers() const noexcept;
  /// Waits until at least n writers are matched (setup-time helper; polls every millisecond).
  Result wait_for_writers(std::uint32_t n, std::int64_t timeout_ns) const noexcept;
  /// Samples Cyclone reported lost (best-effort gaps) since the reader was created.
  std::uint64_t lost_samples() noexcept;
  /// Samples Cyclone refused since the reader was created because the reader was full (its
  /// QosProfile::max_samples): with keep_all these are the samples a slow taker missed.
  std::uint64_t rejected_samples() noexcept;
  /// Writers seen that offered an incompatible QoS.
  std::uint32_t incompatible_qos_count() const noexcept;

  ~ReaderBase();
  ReaderBase(ReaderBase&& o) noexcept;
  ReaderBase& operator=(ReaderBase&& o) noexcept;
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

 protected:
  ReaderBase() noexcept;
  ReaderBase(const Participant& p, TopicBase&& own_topic, const QosProfile& qos, std::size_t capacity) noexcept;
  ReaderBase(const TopicBase& topic, const QosProfile& qos, std::size_t capacity) noexcept;
  const void* slot(std::size_t i) const noexcept { return samples_.get() + i * sample_size_; }

 private:
  void create(dds_entity_t participant, const TopicBase& topic, const QosProfile& qos, std::size_t capacity) noexcept;
  void release() noexcept;
  TopicBase own_topic_;
  const dds_topic_descriptor_t* desc_ = nullptr;
  dds_entity_t handle_ = 0;
  dds_entity_t readcond_ = 0;
  dds_entity_t waitset_ = 0;
  std::size_t capacity_ = 0;
  std::size_t sample_size_ = 0;
  std::size_t count_ = 0;
  std::size_t invalid_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t rejected_ = 0;
  std::unique_ptr<unsigned char[]> samples_;  // capacity_ + 1 slots (the last is swap scratch)
  std::unique_ptr<void*[]> ptrs_;
  std::unique_ptr<dds_sample_info_t[]> infos_;
  Result status_;
};

// A topic object to hand to the base classes when the endpoint makes its own topic.
template <typename T>
class OwnTopic : public TopicBase {
 public:
  OwnTopic(const Participant& p, const char* name) noexcept : TopicBase(p, MsgTraits<T>::descriptor(), name) {}
};

}  // namespace detail

// ---- Writer ------------------------------------------------------------------------------
template <typename T>
class Writer : public detail::WriterBase {
 public:
  Writer() noexcept = default;
  /// A writer on its own topic `topic_name` (e.g. kDefaultPlanTopic).
  Writer(const Participant& p, const char* topic_name, const QosProfile& qos) noexcept
      : WriterBase(p, detail::OwnTopic<T>(p, topic_name), qos) {}
  /// A writer on a shared topic.
  Writer(const Topic<T>& topic, const QosProfile& qos) noexcept : WriterBase(topic, qos) {}

  /// Publishes sample (source timestamp = now). The sample is serialised before return, so it
  /// may be changed right after. Errc::kTimeout when a reliable reader lags beyond max_blocking.
  Result write(const T& sample) noexcept { return write_raw(&sample); }
  Result write(const T& sample, std::int64_t source_timestamp_ns) noexcept {
    return write_raw(&sample, source_timestamp_ns);
  }
};

// ---- Reader ------------------------------------------------------------------------------
template <typename T>
class Reader : public detail::ReaderBase {
 public:
  Reader() noexcept = default;
  /// A reader on its own topic `topic_name`; take() returns up to `capacity` samples at once.
  Reader(const Participant& p, const char* topic_name, const QosProfile& qos, std::size_t capacity = 16) noexcept
      : ReaderBase(p, detail::OwnTopic<T>(p, topic_name), qos, capacity) {}
  Reader(const Topic<T>& topic, const QosProfile& qos, std::size_t capacity = 16) noexcept
      : ReaderBase(topic, qos, capacity) {}

  /// Sample i (< count()) of the last take(); valid until the next take() or the reader's end.
  const T& operator[](std::size_t i) const noexcept { return *static_cast<const T*>(slot(i)); }
  const T& sample(std::size_t i) const noexcept { return (*this)[i]; }
};

// ---- WaitSet -----------------------------------------------------------------------------
/// Waits on several readers at once, with a timeout, interruptible from another thread.
class WaitSet {
 public:
  /// Token that wait() reports after interrupt().
  static constexpr std::intptr_t kInterrupted = INTPTR_MIN;

  WaitSet() noexcept;
  ~WaitSet();
  WaitSet(WaitSet&& o) noexcept;
  WaitSet& operator=(WaitSet&& o) noexcept;
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;

  bool valid() const noexcept { return handle_ > 0; }
  explicit operator bool() const noexcept { return valid(); }
  const Result& status() const noexcept { return status_; }

  /// Wakes wait() with reader r's token when r has data. A destroyed reader detaches itself.
  Result attach(const detail::ReaderBase& r, std::intptr_t token) noexcept;
  Result detach(const detail::ReaderBase& r) noexcept;

  /// Blocks until an attached reader has data, interrupt() is called, or timeout_ns passed
  /// (Errc::kTimeout). Writes the tokens of up to cap triggered readers (kInterrupted for an
  /// interrupt, which is then cleared) to tokens and their number to n.
  Result wait(std::int64_t timeout_ns, std::intptr_t* tokens, std::size_t cap, std::size_t& n) noexcept;

  /// Makes the current or the next wait() return with kInterrupted (thread-safe).
  void interrupt() noexcept;

 private:
  void release() noexcept;
  dds_entity_t handle_ = 0;
  dds_entity_t guard_ = 0;
  Result status_;
};

}  // namespace mf::dds
