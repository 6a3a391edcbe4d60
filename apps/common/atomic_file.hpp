// Writing an output file so that a failure never leaves a half-written file in its place: the
// bytes go to PATH.tmp, are flushed and closed, and only then renamed over PATH (atomic on POSIX
// within one file system). On failure PATH is untouched and PATH.tmp is removed.
#pragma once

#include <cstddef>
#include <string>

namespace mf::apps {

/// Empty on success, otherwise what went wrong (naming the path).
std::string write_file_atomic(const std::string& path, const char* data, std::size_t size);

}  // namespace mf::apps
