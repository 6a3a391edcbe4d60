#include "motionflow/port/model_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "motionflow/config.hpp"
#include "motionflow/port/output_file.hpp"

namespace mf::port {

ModelFile::~ModelFile() { release(); }
ModelFile::ModelFile(ModelFile&& o) noexcept : data_(o.data_), size_(o.size_), path_(std::move(o.path_)) {
  o.data_ = nullptr;
  o.size_ = 0;
}
ModelFile& ModelFile::operator=(ModelFile&& o) noexcept {
  if (this != &o) {
    release();
    data_ = o.data_;
    size_ = o.size_;
    path_ = std::move(o.path_);
    o.data_ = nullptr;
    o.size_ = 0;
  }
  return *this;
}
void ModelFile::release() {
  if (data_) munmap(data_, size_);
  data_ = nullptr;
  size_ = 0;
}

bool ModelFile::open(const std::string& path, std::string* error) {
  // O_NONBLOCK: a FIFO without a writer is refused below instead of waiting for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (error) *error = path + ": cannot open model file: " + std::strerror(errno);
    return false;
  }
  struct stat st;
  const bool stat_ok = fstat(fd, &st) == 0;
  if (!stat_ok || !S_ISREG(st.st_mode)) {
    if (error)
      *error = path + (stat_ok ? ": is " + std::string(file_type_name(st.st_mode)) + ", not a regular file"
                               : ": cannot stat: " + std::string(std::strerror(errno)));
    ::close(fd);
    return false;
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size == 0 || size > kMaxModelFileBytes) {
    if (error)
      *error = path + (size == 0 ? ": model file is empty"
                                 : ": model file of " + std::to_string(size) + " bytes, more than the " +
                                       std::to_string(kMaxModelFileBytes) + " a model may have");
    ::close(fd);
    return false;
  }
  // A private copy, not a mapping of the file: a mapped file that is truncated while in use
  // faults (SIGBUS) and one rewritten in place changes under the validated views. The copy is
  // read into anonymous pages and then made read-only, so the bytes validated are the bytes used.
  void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    if (error) *error = path + ": cannot allocate " + std::to_string(size) + " bytes for the model: " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  auto* dst = static_cast<unsigned char*>(p);
  std::size_t got = 0;
  int err = 0;
  while (got < size) {
    const ssize_t n = ::pread(fd, dst + got, size - got, static_cast<off_t>(got));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : 0;
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  unsigned char extra = 0;
  const bool grew = got == size && ::pread(fd, &extra, 1, static_cast<off_t>(size)) > 0;
  ::close(fd);
  if (got != size || grew || mprotect(p, size, PROT_READ) != 0) {
    if (error)
      *error = path + (err ? ": cannot read model file: " + std::string(std::strerror(err))
                           : got != size || grew ? ": model file changed size while it was read (" + std::to_string(size) +
                                                       " bytes at the start)"
                                                 : ": cannot protect the model's copy: " + std::string(std::strerror(errno)));
    munmap(p, size);
    return false;
  }
  release();
  data_ = dst;
  size_ = size;
  path_ = path;
  return true;
}

std::string describe_load_error(const std::string& path, Status s, const LoadDiagnostics& d) {
  std::string m = path + ": " + status_name(s) + ": " + status_message(s);
  char buf[256];
  if (d.what != nullptr) {
    // A value check: name the value, what was found and the valid range.
    if (d.section == static_cast<std::uint32_t>(format::SectionId::kParams))
      std::snprintf(buf, sizeof buf, " (params[%d] %s = %.17g, valid range [%.9g, %.9g]%s)", d.index, d.what, d.value,
                    d.lo, d.hi, d.integer ? ", whole numbers" : "");
    else
      std::snprintf(buf, sizeof buf, " (section %u %s, index %d: %.9g, valid range [%.9g, %.9g])", d.section, d.what,
                    d.index, d.value, d.lo, d.hi);
    m += buf;
  } else if (s == Status::kModelCapacityMismatch && d.capacity_field >= 0) {
    std::snprintf(buf, sizeof buf, " (%s: file %llu, this build %llu)", capacity_name(d.capacity_field),
                  static_cast<unsigned long long>(d.found), static_cast<unsigned long long>(d.expected));
    m += buf;
  } else if (d.section || d.index >= 0 || d.expected || d.found) {
    std::snprintf(buf, sizeof buf, " (section %u, index %d, expected %llu, found %llu)", d.section, d.index,
                  static_cast<unsigned long long>(d.expected), static_cast<unsigned long long>(d.found));
    m += buf;
  }
  return m;
}

}  // namespace mf::port
