#include "motionflow/port/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

namespace mf::port {

ReadFailure read_regular_file(const std::string& path, std::size_t max_bytes, std::string* out) {
  ReadFailure f;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    f.kind = ReadFailure::kOpen;
    f.err = errno;
    return f;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    f.kind = ReadFailure::kStat;
    f.err = errno;
  } else if (!S_ISREG(st.st_mode)) {
    f.kind = ReadFailure::kNotRegular;
    f.mode = static_cast<unsigned>(st.st_mode);
  } else if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    f.kind = ReadFailure::kTooLarge;
    f.size = static_cast<unsigned long long>(st.st_size);
  }
  if (f.kind != ReadFailure::kNone) {
    ::close(fd);
    return f;
  }
  std::string buf(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < buf.size()) {
    const ssize_t n = ::read(fd, &buf[got], buf.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      f.kind = ReadFailure::kRead;
      f.err = errno;
      ::close(fd);
      return f;
    }
    if (n == 0) break;  // the file shrank while read: take what is there
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  buf.resize(got);
  *out = std::move(buf);
  return f;
}

}  // namespace mf::port
