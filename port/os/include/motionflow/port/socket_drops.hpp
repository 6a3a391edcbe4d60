// Datagrams the kernel dropped on this process's UDP sockets (Linux).
//
// A best-effort DDS sample that arrives while the socket's receive buffer is full is dropped by
// the kernel before Cyclone DDS sees it: no DDS status counts it (Cyclone 0.10 reports no
// sample-lost for best-effort gaps). Linux counts such drops per socket (the `drops` column of
// /proc/net/udp and /proc/net/udp6); UdpDropCounter sums that column over the UDP sockets this
// process holds, so a subscriber can count what it never received.
//
// Scope: every UDP socket of the process (a DDS participant's data and discovery sockets; a
// dropped discovery or acknowledgement packet counts as well, and a packet that carried several
// batched samples counts once). Linux only; elsewhere available() is false and drops() is 0.
//
// Cost: refresh() lists /proc/self/fd (one getdents64 + one readlink per descriptor) and reads
// both /proc/net/udp tables line by line (a few microseconds per socket on the machine); call it
// at a low rate (the node: once per status period and at the end). No heap allocation (stack
// buffers and raw system calls), no exceptions; at most kMaxSockets sockets are tracked.
#pragma once

#include <cstdint>

namespace mf::port {

class UdpDropCounter {
 public:
  static constexpr int kMaxSockets = 64;

  /// Re-reads the drop counters; false (drops() unchanged) when /proc could not be read.
  bool refresh() noexcept;
  /// Datagrams dropped on the process's UDP sockets, summed at the last refresh(). Monotonic:
  /// a socket that was closed keeps what it had contributed.
  std::uint64_t drops() const noexcept { return total_; }
  /// UDP sockets found at the last refresh().
  int sockets() const noexcept { return n_; }
  bool available() const noexcept { return available_; }

 private:
  struct Entry {
    std::uint64_t inode = 0;
    std::uint64_t drops = 0;
  };
  Entry sock_[kMaxSockets];
  int n_ = 0;
  std::uint64_t closed_ = 0;  // drops of sockets seen before and gone since
  std::uint64_t total_ = 0;
  bool available_ = false;
};

}  // namespace mf::port
