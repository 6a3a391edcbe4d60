#include "motionflow/port/output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace mf::port {

const char* file_type_name(unsigned mode) noexcept {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

namespace {

std::string errno_text(int e) { return std::strerror(e); }

std::string symlink_refused(const std::string& path) {
  return path + ": is a symbolic link: refused (outputs are written only to regular files, links are not followed)";
}
std::string not_regular(const std::string& path, unsigned mode) {
  return path + ": is " + file_type_name(mode) + ", not a regular file: refused (left as it is)";
}

// 12 characters from [a-z0-9] out of getrandom (the clock and pid if it fails).
std::string random_suffix() {
  unsigned char b[12];
  if (::getrandom(b, sizeof b, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof b)) {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    std::uint64_t x = static_cast<std::uint64_t>(ts.tv_nsec) ^ (static_cast<std::uint64_t>(ts.tv_sec) << 30) ^
                      (static_cast<std::uint64_t>(::getpid()) << 20);
    for (unsigned char& c : b) {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      c = static_cast<unsigned char>(x >> 56);
    }
  }
  static const char kAlphabet[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::string s;
  for (unsigned char c : b) s += kAlphabet[c % 36];
  return s;
}

bool write_all(int fd, const unsigned char* p, std::size_t n, int* err) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      *err = errno;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

void ignore_file_size_signal() noexcept {
  struct sigaction old{};
  if (::sigaction(SIGXFSZ, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) return;
  struct sigaction ign{};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  (void)::sigaction(SIGXFSZ, &ign, nullptr);
}

bool output_target_ok(const std::string& path, std::string* error) {
  struct stat st;
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return true;
    *error = path + ": cannot check the output file: " + errno_text(errno);
    return false;
  }
  if (S_ISREG(st.st_mode)) return true;
  *error = S_ISLNK(st.st_mode) ? symlink_refused(path) : not_regular(path, st.st_mode);
  return false;
}

bool replace_file(const std::string& path, const void* data, std::size_t size, std::string* error) {
  ignore_file_size_signal();
  if (path.empty()) {
    *error = "empty output path";
    return false;
  }
  if (!output_target_ok(path, error)) return false;
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  // Keep the name under NAME_MAX (255) with the 18 added characters.
  const std::string base = (slash == std::string::npos ? path : path.substr(slash + 1)).substr(0, 200);
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 64 && fd < 0; ++attempt) {
    tmp = dir + "/." + base + "." + random_suffix() + ".tmp";
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    *error = path + ": cannot create a temporary file in " + dir + ": " + errno_text(errno);
    return false;
  }
  int err = 0;
  const char* step = nullptr;
  if (!write_all(fd, static_cast<const unsigned char*>(data), size, &err))
    step = "write failed";
  else if (::fsync(fd) != 0)
    step = "fsync failed", err = errno;
  if (::close(fd) != 0 && step == nullptr) step = "close failed", err = errno;
  if (step == nullptr && !output_target_ok(path, error)) {  // something else appeared meanwhile
    ::unlink(tmp.c_str());
    return false;
  }
  if (step == nullptr && ::rename(tmp.c_str(), path.c_str()) != 0) step = "cannot rename the temporary file into place", err = errno;
  if (step != nullptr) {
    ::unlink(tmp.c_str());
    *error = path + ": " + step + ": " + errno_text(err);
    return false;
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

int open_stream_output(const std::string& path, std::string* error) {
  ignore_file_size_signal();
  if (path.empty()) {
    *error = "empty output path";
    return -1;
  }
  if (!output_target_ok(path, error)) return -1;
  // O_NONBLOCK: a FIFO put here since the check must not block the open; O_NOCTTY: nor may a
  // terminal become ours. No O_TRUNC: a file is truncated only once fstat says it is regular.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC, 0666);
  struct stat st;
  if (fd < 0) {
    const int e = errno;
    if (e == ELOOP)
      *error = symlink_refused(path);
    else if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))  // e.g. a FIFO without a reader: ENXIO
      *error = not_regular(path, st.st_mode);
    else
      *error = path + ": cannot open for writing: " + errno_text(e);
    return -1;
  }
  const bool stat_ok = ::fstat(fd, &st) == 0;
  if (!stat_ok || !S_ISREG(st.st_mode)) {
    *error = stat_ok ? not_regular(path, st.st_mode) : path + ": cannot stat: " + errno_text(errno);
    ::close(fd);
    return -1;
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (::ftruncate(fd, 0) != 0 || flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    *error = path + ": cannot truncate: " + errno_text(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace mf::port
