#include "common/bounded_read.hpp"

#include <cstring>

#include "motionflow/port/output_file.hpp"
#include "motionflow/port/read_file.hpp"

namespace mf::apps {

bool read_bounded(const std::string& path, std::size_t max_bytes, std::string* out, std::string* error) {
  using F = port::ReadFailure;
  const F f = port::read_regular_file(path, max_bytes, out);
  switch (f.kind) {
    case F::kNone: return true;
    case F::kOpen: *error = path + ": cannot open: " + std::strerror(f.err); break;
    case F::kStat: *error = path + ": cannot stat: " + std::strerror(f.err); break;
    case F::kNotRegular:
      *error = path + ": is " + port::file_type_name(f.mode) +
               ", not a regular file (only a regular file's size bounds the read)";
      break;
    case F::kTooLarge:
      *error = path + ": " + std::to_string(f.size) + " bytes, more than the " + std::to_string(max_bytes) +
               " this tool reads";
      break;
    case F::kRead: *error = path + ": read failed: " + std::strerror(f.err); break;
  }
  return false;
}

}  // namespace mf::apps
