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
  if (size == 0) {
    if (error) *error = path + ": model file is empty";
    ::close(fd);
    return false;
  }
  void* p = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  const int err = errno;
  ::close(fd);
  if (p == MAP_FAILED) {
    if (error) *error = path + ": cannot map model file: " + std::strerror(err);
    return false;
  }
  release();
  data_ = static_cast<unsigned char*>(p);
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
