// Reading a whole input file with its work bounded by the file's own size: only regular files
// (a device or a FIFO has no size: /dev/zero would be read for ever), at most max_bytes, read in
// one pass of st_size bytes (port::read_regular_file; this words its errors for the tools).
// Desktop code: allocates the result.
#pragma once

#include <cstddef>
#include <string>

namespace mf::apps {

/// Largest demonstrations CSV the tools read (a 1e6-sample recording is about 60 MB).
constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;
/// Largest model file the tools read (the sbc double preset's files are about 4 MB).
constexpr std::size_t kMaxModelFileBytes = std::size_t{1} << 28;
/// Largest URDF the tools read (the bundled arms' are under 50 KB).
constexpr std::size_t kMaxUrdfBytes = std::size_t{1} << 26;

/// The whole file in *out. False with *error naming the path and the reason when it cannot be
/// opened (the errno text), is not a regular file ("is a directory, not a regular file ..."), is larger than max_bytes, or a read fails; *out is then
/// unchanged.
bool read_bounded(const std::string& path, std::size_t max_bytes, std::string* out, std::string* error);

}  // namespace mf::apps
