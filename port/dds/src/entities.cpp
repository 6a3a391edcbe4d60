#include "motionflow/dds/entities.hpp"

#include <cstring>
#include <mutex>
#include <new>
#include <utility>

#include "motionflow/dds/loopback.hpp"

namespace mf::dds {

namespace {

// ---- process-wide registry of the domains this library created -----------------------------
// A domain created with dds_create_domain() outlives its participants until it is deleted;
// deleting it deletes every participant in it. So the domain lives as long as any Participant
// of this library uses it: each takes a reference, the last one deletes the domain.
struct DomainSlot {
  dds_entity_t domain = 0;
  int refs = 0;
};
std::mutex g_registry_mutex;
DomainSlot g_domains[kMaxDomainId + 1];

void unref_domain_locked(int domain_id) noexcept {
  DomainSlot& s = g_domains[domain_id];
  if (s.refs > 0 && --s.refs == 0) {
    (void)dds_delete(s.domain);
    s.domain = 0;
  }
}

dds_qos_t* make_qos(const QosProfile& p, bool writer) noexcept {
  dds_qos_t* q = dds_create_qos();
  if (q == nullptr) return nullptr;
  dds_qset_reliability(q, p.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       p.max_blocking_ns);
  dds_qset_durability(q, p.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                      : DDS_DURABILITY_VOLATILE);
  if (p.history == History::kKeepAll)
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  else
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, p.depth);
  if (p.max_samples > 0) dds_qset_resource_limits(q, p.max_samples, DDS_LENGTH_UNLIMITED, p.max_samples);
  // XCDR1 is what ROS 2 over rmw_cyclonedds writes and reads. Writers offer only XCDR1; readers
  // also take XCDR2 (other Cyclone writers).
  if (writer) {
    const dds_data_representation_id_t reps[1] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, reps);
  } else {
    const dds_data_representation_id_t reps[2] = {DDS_DATA_REPRESENTATION_XCDR1, DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(q, 2, reps);
  }
  return q;
}

Result check_qos(const QosProfile& p) noexcept {
  if (p.history == History::kKeepLast && p.depth < 1)
    return Result::error(Errc::kBadParameter, "QoS: keep-last depth %d must be >= 1", static_cast<int>(p.depth));
  if (p.max_blocking_ns < 0) return Result::error(Errc::kBadParameter, "QoS: negative max_blocking");
  if (p.max_samples == 0 || p.max_samples < -1)
    return Result::error(Errc::kBadParameter, "QoS: max_samples %d must be >= 1 or -1 (no limit)", static_cast<int>(p.max_samples));
  if (p.history == History::kKeepLast && p.max_samples > 0 && p.max_samples < p.depth)
    return Result::error(Errc::kBadParameter, "QoS: max_samples %d below the keep-last depth %d",
                         static_cast<int>(p.max_samples), static_cast<int>(p.depth));
  return Result();
}

template <typename Pred>
Result poll_until(Pred pred, std::int64_t timeout_ns, const char* what) noexcept {
  const dds_time_t deadline = timeout_ns == kInfinite ? DDS_NEVER : dds_time() + timeout_ns;
  for (;;) {
    if (pred()) return Result();
    if (deadline != DDS_NEVER && dds_time() >= deadline)
      return Result::error(Errc::kTimeout, "%s: timed out after %.3f s", what, static_cast<double>(timeout_ns) * 1e-9);
    dds_sleepfor(DDS_MSECS(1));
  }
}

void delete_entity(dds_entity_t& e) noexcept {
  if (e > 0) (void)dds_delete(e);
  e = 0;
}

Result not_valid(const char* what, const Result& why) noexcept {
  return Result::error(Errc::kNotValid, "%s: not valid (%s)", what, why.ok() ? "moved from or default" : why.message());
}

}  // namespace

// ---- Participant -----------------------------------------------------------------------------
Participant::Participant() noexcept : status_(Result::error(Errc::kNotValid, "Participant: default-constructed")) {}

Participant::Participant(int domain_id, const char* config) noexcept {
  if (domain_id < 0 || domain_id > kMaxDomainId) {
    status_ = Result::error(Errc::kBadParameter, "Participant: domain id %d outside [0, %d]", domain_id, kMaxDomainId);
    return;
  }
  domain_id_ = domain_id;
  std::lock_guard<std::mutex> lock(g_registry_mutex);
  DomainSlot& slot = g_domains[domain_id];
  if (slot.refs == 0 && config != nullptr) {
    const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config);
    if (d > 0) {
      slot.domain = d;
    } else if (d != DDS_RETCODE_PRECONDITION_NOT_MET) {
      // PRECONDITION_NOT_MET: the domain exists already (made outside this library): join it.
      status_ = Result::from_dds(d, "Participant: dds_create_domain (bad configuration?)");
      return;
    }
  }
  if (slot.domain > 0) {
    ++slot.refs;
    holds_domain_ref_ = true;
  }
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  if (p < 0) {
    status_ = Result::from_dds(p, "Participant: dds_create_participant");
    if (holds_domain_ref_) unref_domain_locked(domain_id);
    holds_domain_ref_ = false;
    return;
  }
  handle_ = p;
}

void Participant::release() noexcept {
  if (handle_ > 0) (void)dds_delete(handle_);
  handle_ = 0;
  if (holds_domain_ref_) {
    std::lock_guard<std::mutex> lock(g_registry_mutex);
    unref_domain_locked(domain_id_);
    holds_domain_ref_ = false;
  }
}

Participant::~Participant() { release(); }

Participant::Participant(Participant&& o) noexcept
    : handle_(std::exchange(o.handle_, 0)),
      domain_id_(o.domain_id_),
      holds_domain_ref_(std::exchange(o.holds_domain_ref_, false)),
      status_(o.status_) {}

Participant& Participant::operator=(Participant&& o) noexcept {
  if (this != &o) {
    release();
    handle_ = std::exchange(o.handle_, 0);
    domain_id_ = o.domain_id_;
    holds_domain_ref_ = std::exchange(o.holds_domain_ref_, false);
    status_ = o.status_;
  }
  return *this;
}

namespace detail {

// ---- TopicBase -------------------------------------------------------------------------------
TopicBase::TopicBase() noexcept : status_(Result::error(Errc::kNotValid, "Topic: default-constructed")) {}

TopicBase::TopicBase(const Participant& p, const dds_topic_descriptor_t* desc, const char* name) noexcept
    : desc_(desc) {
  if (!p.valid()) {
    status_ = not_valid("Topic: participant", p.status());
    return;
  }
  if (name == nullptr || name[0] == '\0') {
    status_ = Result::error(Errc::kBadParameter, "Topic: empty name");
    return;
  }
  const dds_entity_t t = dds_create_topic(p.handle(), desc, name, nullptr, nullptr);
  if (t < 0) {
    status_ = Result::from_dds(t, "Topic: dds_create_topic");
    return;
  }
  handle_ = t;
  participant_ = p.handle();
}

void TopicBase::release() noexcept { delete_entity(handle_); }
TopicBase::~TopicBase() { release(); }

TopicBase::TopicBase(TopicBase&& o) noexcept
    : handle_(std::exchange(o.handle_, 0)), participant_(o.participant_), desc_(o.desc_), status_(o.status_) {}

TopicBase& TopicBase::operator=(TopicBase&& o) noexcept {
  if (this != &o) {
    release();
    handle_ = std::exchange(o.handle_, 0);
    participant_ = o.participant_;
    desc_ = o.desc_;
    status_ = o.status_;
  }
  return *this;
}

// ---- WriterBase ------------------------------------------------------------------------------
WriterBase::WriterBase() noexcept : status_(Result::error(Errc::kNotValid, "Writer: default-constructed")) {}

WriterBase::WriterBase(const Participant& p, TopicBase&& own_topic, const QosProfile& qos) noexcept
    : own_topic_(std::move(own_topic)) {
  if (!p.valid()) {
    status_ = not_valid("Writer: participant", p.status());
    return;
  }
  create(p.handle(), own_topic_, qos);
}

WriterBase::WriterBase(const TopicBase& topic, const QosProfile& qos) noexcept { create(topic.participant(), topic, qos); }

void WriterBase::create(dds_entity_t participant, const TopicBase& topic, const QosProfile& qos) noexcept {
  if (!topic.valid()) {
    status_ = not_valid("Writer: topic", topic.status());
    return;
  }
  if (Result r = check_qos(qos); !r) {
    status_ = r;
    return;
  }
  dds_qos_t* q = make_qos(qos, true);
  if (q == nullptr) {
    status_ = Result::error(Errc::kDdsError, "Writer: dds_create_qos failed");
    return;
  }
  const dds_entity_t w = dds_create_writer(participant, topic.handle(), q, nullptr);
  dds_delete_qos(q);
  if (w < 0) {
    status_ = Result::from_dds(w, "Writer: dds_create_writer");
    return;
  }
  handle_ = w;
  status_ = Result();
}

void WriterBase::release() noexcept { delete_entity(handle_); }
WriterBase::~WriterBase() { release(); }

WriterBase::WriterBase(WriterBase&& o) noexcept
    : own_topic_(std::move(o.own_topic_)), handle_(std::exchange(o.handle_, 0)), status_(o.status_) {}

WriterBase& WriterBase::operator=(WriterBase&& o) noexcept {
  if (this != &o) {
    release();
    own_topic_ = std::move(o.own_topic_);
    handle_ = std::exchange(o.handle_, 0);
    status_ = o.status_;
  }
  return *this;
}

Result WriterBase::write_raw(const void* sample) noexcept {
  if (!valid()) return not_valid("Writer::write", status_);
  const dds_return_t rc = dds_write(handle_, sample);
  return rc < 0 ? Result::from_dds(rc, "Writer::write") : Result();
}

Result WriterBase::write_raw(const void* sample, std::int64_t source_timestamp_ns) noexcept {
  if (!valid()) return not_valid("Writer::write", status_);
  const dds_return_t rc = dds_write_ts(handle_, sample, source_timestamp_ns);
  return rc < 0 ? Result::from_dds(rc, "Writer::write") : Result();
}

std::uint32_t WriterBase::matched_readers() const noexcept {
  dds_publication_matched_status_t st;
  if (!valid() || dds_get_publication_matched_status(handle_, &st) < 0) return 0;
  return st.current_count;
}

Result WriterBase::wait_for_readers(std::uint32_t n, std::int64_t timeout_ns) const noexcept {
  if (!valid()) return not_valid("Writer::wait_for_readers", status_);
  return poll_until([&] { return matched_readers() >= n; }, timeout_ns, "Writer::wait_for_readers");
}

Result WriterBase::wait_for_acks(std::int64_t timeout_ns) const noexcept {
  if (!valid()) return not_valid("Writer::wait_for_acks", status_);
  return Result::from_dds(dds_wait_for_acks(handle_, timeout_ns), "Writer::wait_for_acks");
}

std::uint32_t WriterBase::incompatible_qos_count() const noexcept {
  dds_offered_incompatible_qos_status_t st;
  if (!valid() || dds_get_offered_incompatible_qos_status(handle_, &st) < 0) return 0;
  return st.total_count;
}

// ---- ReaderBase ------------------------------------------------------------------------------
ReaderBase::ReaderBase() noexcept : status_(Result::error(Errc::kNotValid, "Reader: default-constructed")) {}

ReaderBase::ReaderBase(const Participant& p, TopicBase&& own_topic, const QosProfile& qos, std::size_t capacity) noexcept
    : own_topic_(std::move(own_topic)) {
  if (!p.valid()) {
    status_ = not_valid("Reader: participant", p.status());
    return;
  }
  create(p.handle(), own_topic_, qos, capacity);
}

ReaderBase::ReaderBase(const TopicBase& topic, const QosProfile& qos, std::size_t capacity) noexcept {
  create(topic.participant(), topic, qos, capacity);
}

void ReaderBase::create(dds_entity_t participant, const TopicBase& topic, const QosProfile& qos,
                        std::size_t capacity) noexcept {
  if (!topic.valid()) {
    status_ = not_valid("Reader: topic", topic.status());
    return;
  }
  if (Result r = check_qos(qos); !r) {
    status_ = r;
    return;
  }
  if (capacity == 0 || capacity > 4096) {
    status_ = Result::error(Errc::kBadParameter, "Reader: capacity %zu outside [1, 4096]", capacity);
    return;
  }
  desc_ = topic.descriptor();
  sample_size_ = desc_->m_size;
  // Zeroed slots: an all-zero sample is an empty one (null strings, empty sequences) that
  // Cyclone fills, allocating its contents, and frees with dds_sample_free.
  samples_.reset(new (std::nothrow) unsigned char[(capacity + 1) * sample_size_]());
  ptrs_.reset(new (std::nothrow) void*[capacity]);
  infos_.reset(new (std::nothrow) dds_sample_info_t[capacity]);
  if (!samples_ || !ptrs_ || !infos_) {
    status_ = Result::error(Errc::kDdsError, "Reader: out of memory for %zu samples", capacity);
    return;
  }
  capacity_ = capacity;
  for (std::size_t i = 0; i < capacity; ++i) ptrs_[i] = samples_.get() + i * sample_size_;

  dds_qos_t* q = make_qos(qos, false);
  if (q == nullptr) {
    status_ = Result::error(Errc::kDdsError, "Reader: dds_create_qos failed");
    return;
  }
  const dds_entity_t r = dds_create_reader(participant, topic.handle(), q, nullptr);
  dds_delete_qos(q);
  if (r < 0) {
    status_ = Result::from_dds(r, "Reader: dds_create_reader");
    return;
  }
  const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
  const dds_entity_t ws = rc > 0 ? dds_create_waitset(participant) : rc;
  const dds_return_t att = ws > 0 ? dds_waitset_attach(ws, rc, 0) : ws;
  if (att < 0) {
    status_ = Result::from_dds(att, "Reader: read condition / waitset");
    (void)dds_delete(r);
    if (ws > 0) (void)dds_delete(ws);
    return;
  }
  handle_ = r;
  readcond_ = rc;
  waitset_ = ws;
  status_ = Result();
}

void ReaderBase::release() noexcept {
  delete_entity(waitset_);
  delete_entity(readcond_);
  delete_entity(handle_);
  if (samples_ && desc_ != nullptr) {
    for (std::size_t i = 0; i <= capacity_; ++i)
      dds_sample_free(samples_.get() + i * sample_size_, desc_, DDS_FREE_CONTENTS);
  }
  samples_.reset();
  ptrs_.reset();
  infos_.reset();
  capacity_ = count_ = invalid_ = 0;
}

ReaderBase::~ReaderBase() { release(); }

ReaderBase::ReaderBase(ReaderBase&& o) noexcept
    : own_topic_(std::move(o.own_topic_)),
      desc_(o.desc_),
      handle_(std::exchange(o.handle_, 0)),
      readcond_(std::exchange(o.readcond_, 0)),
      waitset_(std::exchange(o.waitset_, 0)),
      capacity_(std::exchange(o.capacity_, 0)),
      sample_size_(o.sample_size_),
      count_(std::exchange(o.count_, 0)),
      invalid_(std::exchange(o.invalid_, 0)),
      lost_(o.lost_),
      rejected_(o.rejected_),
      samples_(std::move(o.samples_)),
      ptrs_(std::move(o.ptrs_)),
      infos_(std::move(o.infos_)),
      status_(o.status_) {}

ReaderBase& ReaderBase::operator=(ReaderBase&& o) noexcept {
  if (this != &o) {
    release();
    own_topic_ = std::move(o.own_topic_);
    desc_ = o.desc_;
    handle_ = std::exchange(o.handle_, 0);
    readcond_ = std::exchange(o.readcond_, 0);
    waitset_ = std::exchange(o.waitset_, 0);
    capacity_ = std::exchange(o.capacity_, 0);
    sample_size_ = o.sample_size_;
    count_ = std::exchange(o.count_, 0);
    invalid_ = std::exchange(o.invalid_, 0);
    lost_ = o.lost_;
    rejected_ = o.rejected_;
    samples_ = std::move(o.samples_);
    ptrs_ = std::move(o.ptrs_);
    infos_ = std::move(o.infos_);
    status_ = o.status_;
  }
  return *this;
}

Result ReaderBase::take() noexcept {
  count_ = 0;
  invalid_ = 0;
  if (!valid()) return not_valid("Reader::take", status_);
  const dds_return_t n = dds_take(handle_, ptrs_.get(), infos_.get(), capacity_, static_cast<std::uint32_t>(capacity_));
  if (n < 0) return Result::from_dds(n, "Reader::take");
  // Move the samples with data to the front. A slot's contents (and the buffers it owns) move
  // as a whole, through the scratch slot, so every slot still owns exactly one set of buffers.
  unsigned char* scratch = samples_.get() + capacity_ * sample_size_;
  std::size_t w = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    if (!infos_[i].valid_data) {
      ++invalid_;
      continue;
    }
    if (w != i) {
      unsigned char* a = samples_.get() + w * sample_size_;
      unsigned char* b = samples_.get() + i * sample_size_;
      std::memcpy(scratch, a, sample_size_);
      std::memcpy(a, b, sample_size_);
      std::memcpy(b, scratch, sample_size_);
      std::swap(infos_[w], infos_[i]);
    }
    ++w;
  }
  std::memset(scratch, 0, sample_size_);
  count_ = w;
  return Result();
}

Result ReaderBase::wait(std::int64_t timeout_ns) noexcept {
  if (!valid()) return not_valid("Reader::wait", status_);
  dds_attach_t triggered[1];
  const dds_return_t rc = dds_waitset_wait(waitset_, triggered, 1, timeout_ns);
  if (rc < 0) return Result::from_dds(rc, "Reader::wait");
  if (rc == 0) return Result::error(Errc::kTimeout, "Reader::wait: no data within %.3f s", static_cast<double>(timeout_ns) * 1e-9);
  return Result();
}

std::uint32_t ReaderBase::matched_writers() const noexcept {
  dds_subscription_matched_status_t st;
  if (!valid() || dds_get_subscription_matched_status(handle_, &st) < 0) return 0;
  return st.current_count;
}

Result ReaderBase::wait_for_writers(std::uint32_t n, std::int64_t timeout_ns) const noexcept {
  if (!valid()) return not_valid("Reader::wait_for_writers", status_);
  return poll_until([&] { return matched_writers() >= n; }, timeout_ns, "Reader::wait_for_writers");
}

std::uint64_t ReaderBase::lost_samples() noexcept {
  dds_sample_lost_status_t st;
  if (valid() && dds_get_sample_lost_status(handle_, &st) >= 0) lost_ = st.total_count;
  return lost_;
}

std::uint64_t ReaderBase::rejected_samples() noexcept {
  dds_sample_rejected_status_t st;
  if (valid() && dds_get_sample_rejected_status(handle_, &st) >= 0) rejected_ = st.total_count;
  return rejected_;
}

std::uint32_t ReaderBase::incompatible_qos_count() const noexcept {
  dds_requested_incompatible_qos_status_t st;
  if (!valid() || dds_get_requested_incompatible_qos_status(handle_, &st) < 0) return 0;
  return st.total_count;
}

}  // namespace detail

// ---- WaitSet ---------------------------------------------------------------------------------
WaitSet::WaitSet() noexcept {
  const dds_entity_t ws = dds_create_waitset(DDS_CYCLONEDDS_HANDLE);
  if (ws < 0) {
    status_ = Result::from_dds(ws, "WaitSet: dds_create_waitset");
    return;
  }
  const dds_entity_t gc = dds_create_guardcondition(DDS_CYCLONEDDS_HANDLE);
  const dds_return_t rc = gc > 0 ? dds_waitset_attach(ws, gc, kInterrupted) : gc;
  if (rc < 0) {
    status_ = Result::from_dds(rc, "WaitSet: guard condition");
    if (gc > 0) (void)dds_delete(gc);
    (void)dds_delete(ws);
    return;
  }
  handle_ = ws;
  guard_ = gc;
}

void WaitSet::release() noexcept {
  delete_entity(handle_);
  delete_entity(guard_);
}

WaitSet::~WaitSet() { release(); }

WaitSet::WaitSet(WaitSet&& o) noexcept
    : handle_(std::exchange(o.handle_, 0)), guard_(std::exchange(o.guard_, 0)), status_(o.status_) {}

WaitSet& WaitSet::operator=(WaitSet&& o) noexcept {
  if (this != &o) {
    release();
    handle_ = std::exchange(o.handle_, 0);
    guard_ = std::exchange(o.guard_, 0);
    status_ = o.status_;
  }
  return *this;
}

Result WaitSet::attach(const detail::ReaderBase& r, std::intptr_t token) noexcept {
  if (!valid()) return not_valid("WaitSet::attach", status_);
  if (!r.valid()) return not_valid("WaitSet::attach: reader", r.status());
  if (token == kInterrupted) return Result::error(Errc::kBadParameter, "WaitSet::attach: token kInterrupted is reserved");
  return Result::from_dds(dds_waitset_attach(handle_, r.read_condition(), token), "WaitSet::attach");
}

Result WaitSet::detach(const detail::ReaderBase& r) noexcept {
  if (!valid()) return not_valid("WaitSet::detach", status_);
  if (!r.valid()) return not_valid("WaitSet::detach: reader", r.status());
  return Result::from_dds(dds_waitset_detach(handle_, r.read_condition()), "WaitSet::detach");
}

Result WaitSet::wait(std::int64_t timeout_ns, std::intptr_t* tokens, std::size_t cap, std::size_t& n) noexcept {
  n = 0;
  if (!valid()) return not_valid("WaitSet::wait", status_);
  constexpr std::size_t kMax = 32;
  dds_attach_t xs[kMax];
  const dds_return_t rc = dds_waitset_wait(handle_, xs, kMax, timeout_ns);
  if (rc < 0) return Result::from_dds(rc, "WaitSet::wait");
  if (rc == 0) return Result::error(Errc::kTimeout, "WaitSet::wait: nothing within %.3f s", static_cast<double>(timeout_ns) * 1e-9);
  const std::size_t got = static_cast<std::size_t>(rc) < kMax ? static_cast<std::size_t>(rc) : kMax;
  for (std::size_t i = 0; i < got; ++i) {
    if (xs[i] == kInterrupted) {
      bool triggered = false;
      (void)dds_take_guardcondition(guard_, &triggered);
    }
    if (tokens != nullptr && n < cap) tokens[n++] = xs[i];
  }
  return Result();
}

void WaitSet::interrupt() noexcept {
  if (guard_ > 0) (void)dds_set_guardcondition(guard_, true);
}

}  // namespace mf::dds
