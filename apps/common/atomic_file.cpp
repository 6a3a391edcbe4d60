#include "atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace mf::apps {

std::string write_file_atomic(const std::string& path, const char* data, std::size_t size) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) return path + ": cannot create " + tmp + ": " + std::strerror(errno);
  const bool wrote = size == 0 || std::fwrite(data, 1, size, f) == size;
  const int werr = errno;
  const bool closed = std::fclose(f) == 0;
  const int cerr = errno;
  if (!wrote || !closed) {
    std::remove(tmp.c_str());
    return path + ": write failed: " + std::strerror(wrote ? cerr : werr);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int rerr = errno;
    std::remove(tmp.c_str());
    return path + ": cannot rename " + tmp + " into place: " + std::strerror(rerr);
  }
  return {};
}

}  // namespace mf::apps
