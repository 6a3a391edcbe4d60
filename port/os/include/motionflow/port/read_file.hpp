// Reading a whole input file with its work bounded by the file's own size (POSIX): only a regular
// file (a device or a FIFO has no size: /dev/zero would be read for ever; opened non-blocking, so
// a FIFO without a writer is refused instead of waited on), at most max_bytes, one pass of
// st_size bytes (a file that shrinks while read gives what is there).
//
// Cost: an open, an fstat, read calls for the file's size; allocates the result. No exceptions
// beyond std::bad_alloc. The caller words the error (ReadFailure says what failed).
#pragma once

#include <cstddef>
#include <string>

namespace mf::port {

struct ReadFailure {
  enum Kind { kNone, kOpen, kStat, kNotRegular, kTooLarge, kRead } kind = kNone;
  int err = 0;                  ///< errno for kOpen, kStat, kRead
  unsigned mode = 0;            ///< st_mode for kNotRegular (file_type_name(mode) names it)
  unsigned long long size = 0;  ///< st_size for kTooLarge
};

/// The whole regular file at path in *out (unchanged on failure). kNone on success.
ReadFailure read_regular_file(const std::string& path, std::size_t max_bytes, std::string* out);

}  // namespace mf::port
