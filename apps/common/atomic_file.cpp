#include "atomic_file.hpp"

#include <unistd.h>

#include <stdexcept>

#include "common/error.hpp"
#include "motionflow/port/output_file.hpp"

namespace mf::apps {

std::string write_file_atomic(const std::string& path, const char* data, std::size_t size) {
  std::string error;
  if (!port::replace_file(path, data, size, &error)) return error;
  return {};
}

std::string output_target_error(const std::string& path) {
  std::string error;
  if (!port::output_target_ok(path, &error)) return error;
  return {};
}

std::FILE* open_stream_output(const std::string& path, std::string* error) {
  const int fd = port::open_stream_output(path, error);
  if (fd < 0) return nullptr;
  std::FILE* f = ::fdopen(fd, "w");
  if (f == nullptr) {
    *error = path + ": fdopen failed";
    ::close(fd);
  }
  return f;
}

void AtomicTextFile::commit() {
  const std::string text = str();
  const std::string err = write_file_atomic(path_, text.data(), text.size());
  if (!err.empty()) throw Error(err);
}

}  // namespace mf::apps
