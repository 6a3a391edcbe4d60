// The controller's bounded queue of hand samples (mf::dds::HandSample, the transport's own
// type): the transport fills it, the node drains it in order.
//
// Cost: fixed capacity, allocated once in the constructor; push_slot(), front() and pop() are
// O(1) and allocate nothing. When full, a new sample overwrites the oldest (the newest are kept)
// and dropped() counts it. Not thread-safe: one thread (the node's loop) uses it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "motionflow/dds/convert.hpp"

namespace mf::controller {

using HandSample = mf::dds::HandSample;

class SampleQueue {
 public:
  explicit SampleQueue(std::size_t capacity);  ///< capacity 0 is taken as 1
  std::size_t capacity() const noexcept { return cap_; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  /// Slot for a new newest sample (reset to defaults); drops the oldest when full.
  HandSample& push_slot() noexcept;
  void push(const HandSample& s) noexcept { push_slot() = s; }
  const HandSample& front() const noexcept { return buf_[head_]; }
  void pop() noexcept;  ///< no-op when empty
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  std::unique_ptr<HandSample[]> buf_;
  std::size_t cap_ = 0, head_ = 0, size_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace mf::controller
