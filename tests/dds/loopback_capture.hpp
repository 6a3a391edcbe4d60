// LoopbackCapture: what went over lo to one DDS domain, captured in the test process with an
// AF_PACKET socket (needs root or CAP_NET_RAW; error() says so otherwise), for the tests that
// check the secure profile encrypts (test_dds_security, test_e2e).
//
// A thread keeps the UDP payloads of the packets to the ports of the domain (7400 + 250 * domain
// ... + 249), at most kMaxBytes in all (later packets are counted, not kept). Cost: one thread
// and up to kMaxBytes of memory per capture; on lo every packet is seen once per direction.
#pragma once

#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace mf::test {

class LoopbackCapture {
 public:
  static constexpr std::size_t kMaxBytes = 64u << 20;

  explicit LoopbackCapture(int domain) : lo_port_(7400 + 250 * domain), hi_port_(lo_port_ + 249) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) {
      error_ = std::string("AF_PACKET socket: ") + std::strerror(errno) +
               " (this test captures loopback traffic: run it as root or with CAP_NET_RAW)";
      return;
    }
    sockaddr_ll sll{};
    sll.sll_family = AF_PACKET;
    sll.sll_protocol = htons(ETH_P_ALL);
    sll.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    timeval tv{0, 50'000};
    if (sll.sll_ifindex == 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&sll), sizeof sll) != 0 ||
        ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) {
      error_ = std::string("AF_PACKET bind to lo: ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { run(); });
  }
  ~LoopbackCapture() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackCapture(const LoopbackCapture&) = delete;
  LoopbackCapture& operator=(const LoopbackCapture&) = delete;

  /// Empty when capturing; otherwise why not.
  const std::string& error() const { return error_; }
  /// Packets to the domain's ports so far.
  std::size_t packets() const { return packets_; }
  /// Packets kept so far whose UDP payload contains the n bytes at p.
  std::size_t packets_containing(const void* p, std::size_t n) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t hits = 0;
    for (const std::string& pkt : kept_)
      if (memmem(pkt.data(), pkt.size(), p, n) != nullptr) ++hits;
    return hits;
  }

 private:
  void run() {
    std::vector<unsigned char> buf(70000);
    while (!stop_) {
      const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
      if (n <= 0) continue;
      const std::size_t len = static_cast<std::size_t>(n);
      if (len < 14 + sizeof(iphdr) + sizeof(udphdr)) continue;
      if (buf[12] != 0x08 || buf[13] != 0x00) continue;  // IPv4 (lo frames have an Ethernet header)
      iphdr ip;  // copied: the headers are not aligned in the frame
      std::memcpy(&ip, buf.data() + 14, sizeof ip);
      if (ip.protocol != IPPROTO_UDP) continue;
      const std::size_t udp_at = 14 + static_cast<std::size_t>(ip.ihl) * 4;
      if (len < udp_at + sizeof(udphdr)) continue;
      udphdr udp;
      std::memcpy(&udp, buf.data() + udp_at, sizeof udp);
      const int port = ntohs(udp.dest);
      if (port < lo_port_ || port > hi_port_) continue;
      ++packets_;
      const std::size_t payload = len - udp_at - sizeof(udphdr);
      std::lock_guard<std::mutex> lock(mutex_);
      if (kept_bytes_ + payload > kMaxBytes) continue;
      kept_bytes_ += payload;
      kept_.emplace_back(reinterpret_cast<const char*>(buf.data() + udp_at + sizeof(udphdr)), payload);
    }
  }
  int lo_port_, hi_port_;
  int fd_ = -1;
  std::string error_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> packets_{0};
  mutable std::mutex mutex_;
  std::vector<std::string> kept_;
  std::size_t kept_bytes_ = 0;
};

}  // namespace mf::test
