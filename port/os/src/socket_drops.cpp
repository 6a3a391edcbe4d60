#include "motionflow/port/socket_drops.hpp"

#if defined(__linux__)
#include <dirent.h>
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include <cstring>

namespace mf::port {

#if defined(__linux__)
namespace {

// Parses an unsigned decimal at *p, advancing it; false if there is no digit.
bool parse_u64(const char*& p, const char* end, std::uint64_t& v, int base) noexcept {
  while (p < end && *p == ' ') ++p;
  v = 0;
  const char* start = p;
  for (; p < end; ++p) {
    int d;
    if (*p >= '0' && *p <= '9') d = *p - '0';
    else if (base == 16 && *p >= 'A' && *p <= 'F') d = *p - 'A' + 10;
    else if (base == 16 && *p >= 'a' && *p <= 'f') d = *p - 'a' + 10;
    else break;
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
  }
  return p != start;
}

bool skip_field(const char*& p, const char* end) noexcept {
  while (p < end && *p == ' ') ++p;
  const char* start = p;
  while (p < end && *p != ' ') ++p;
  return p != start;
}

// One line of /proc/net/udp{,6}: "sl: local rem st tx:rx tr:when retrnsmt uid timeout inode ref ptr drops".
bool parse_line(const char* p, const char* end, std::uint64_t& inode, std::uint64_t& drops) noexcept {
  for (int f = 0; f < 9; ++f)
    if (!skip_field(p, end)) return false;
  if (!parse_u64(p, end, inode, 10)) return false;
  if (!skip_field(p, end) || !skip_field(p, end)) return false;  // ref, pointer
  return parse_u64(p, end, drops, 10);
}

}  // namespace

bool UdpDropCounter::refresh() noexcept {
  // 1. The socket inodes among this process's descriptors.
  std::uint64_t inodes[kMaxSockets];
  int ni = 0;
  const int dfd = ::open("/proc/self/fd", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return false;
  alignas(8) char dbuf[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, dfd, dbuf, sizeof dbuf);
    if (n <= 0) break;
    for (long off = 0; off < n;) {
      const auto* d = reinterpret_cast<const struct dirent64*>(dbuf + off);
      off += d->d_reclen;
      if (d->d_name[0] < '0' || d->d_name[0] > '9') continue;
      char link[64];
      const ssize_t l = ::readlinkat(dfd, d->d_name, link, sizeof link - 1);
      if (l <= 0) continue;
      link[l] = '\0';
      if (std::strncmp(link, "socket:[", 8) != 0) continue;
      const char* p = link + 8;
      std::uint64_t ino = 0;
      if (parse_u64(p, link + l, ino, 10) && ni < kMaxSockets) inodes[ni++] = ino;
    }
  }
  ::close(dfd);

  // 2. Their drop counters in the UDP tables.
  Entry now[kMaxSockets];
  int nn = 0;
  bool read_any = false;
  static const char* const kTables[2] = {"/proc/net/udp", "/proc/net/udp6"};
  for (const char* table : kTables) {
    const int fd = ::open(table, O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    read_any = true;
    char buf[8192];
    std::size_t have = 0;
    bool header = true;
    for (;;) {
      const ssize_t r = ::read(fd, buf + have, sizeof buf - have);
      if (r <= 0 && have == 0) break;
      if (r > 0) have += static_cast<std::size_t>(r);
      std::size_t start = 0;
      for (std::size_t i = 0; i < have; ++i) {
        if (buf[i] != '\n') continue;
        if (!header) {
          std::uint64_t ino = 0, drops = 0;
          if (parse_line(buf + start, buf + i, ino, drops))
            for (int k = 0; k < ni; ++k)
              if (inodes[k] == ino && nn < kMaxSockets) now[nn++] = {ino, drops};
        }
        header = false;
        start = i + 1;
      }
      if (start == 0 && have == sizeof buf) have = 0;  // a line longer than the buffer: skip it
      else {
        std::memmove(buf, buf + start, have - start);
        have -= start;
      }
      if (r <= 0) break;
    }
    ::close(fd);
  }
  if (!read_any) return false;

  // 3. Sockets that went away keep their last count.
  for (int i = 0; i < n_; ++i) {
    bool still = false;
    for (int k = 0; k < nn; ++k) still = still || now[k].inode == sock_[i].inode;
    if (!still) closed_ += sock_[i].drops;
  }
  std::uint64_t sum = closed_;
  for (int k = 0; k < nn; ++k) {
    sock_[k] = now[k];
    sum += now[k].drops;
  }
  n_ = nn;
  if (sum > total_) total_ = sum;
  available_ = true;
  return true;
}
#else
bool UdpDropCounter::refresh() noexcept { return false; }
#endif

}  // namespace mf::port
