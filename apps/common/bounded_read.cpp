#include "common/bounded_read.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "motionflow/port/output_file.hpp"

namespace mf::apps {

bool read_bounded(const std::string& path, std::size_t max_bytes, std::string* out, std::string* error) {
  // O_NONBLOCK: opening a FIFO without a writer would otherwise wait for one (for a regular
  // file the flag changes nothing).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    *error = path + ": cannot stat: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = path + ": is " + port::file_type_name(st.st_mode) +
             ", not a regular file (only a regular file's size bounds the read)";
    ::close(fd);
    return false;
  }
  const auto size = static_cast<unsigned long long>(st.st_size);
  if (size > max_bytes) {
    *error = path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
             " this tool reads";
    ::close(fd);
    return false;
  }
  std::string buf(static_cast<std::size_t>(size), '\0');
  std::size_t got = 0;
  while (got < buf.size()) {
    const ssize_t n = ::read(fd, &buf[got], buf.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *error = path + ": read failed: " + std::strerror(errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;  // the file shrank while read: take what is there
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  buf.resize(got);
  *out = std::move(buf);
  return true;
}

}  // namespace mf::apps
