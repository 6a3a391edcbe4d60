#include "motionflow/controller/sample_queue.hpp"

namespace mf::controller {

SampleQueue::SampleQueue(std::size_t capacity)
    : buf_(new HandSample[capacity > 0 ? capacity : 1]), cap_(capacity > 0 ? capacity : 1) {}

HandSample& SampleQueue::push_slot() noexcept {
  std::size_t slot;
  if (size_ == cap_) {  // full: the oldest goes
    slot = head_;
    head_ = (head_ + 1) % cap_;
    ++dropped_;
  } else {
    slot = (head_ + size_) % cap_;
    ++size_;
  }
  HandSample& s = buf_[slot];
  s.t = 0;
  s.x = s.y = s.z = 0;
  s.wire_ok = true;
  s.frame_id[0] = '\0';
  return s;
}

void SampleQueue::pop() noexcept {
  if (size_ == 0) return;
  head_ = (head_ + 1) % cap_;
  --size_;
}

}  // namespace mf::controller
