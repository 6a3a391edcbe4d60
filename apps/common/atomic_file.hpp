// Writing output files so that a failure never leaves a half-written file in its place and a
// planted link or device is never written through (also as root): the desktop side of
// mf::port::replace_file / open_stream_output (port/os/include/motionflow/port/output_file.hpp
// has the rules: an unpredictable temporary name in the target's directory, created with
// O_CREAT | O_EXCL | O_NOFOLLOW, mode 0666 minus the umask, fsync, rename; a symlink, directory,
// FIFO or device at the target is refused, not followed or replaced).
//
// Cost: write_file_atomic / AtomicTextFile::commit are one write of the bytes plus two fsyncs and
// a rename; AtomicTextFile keeps the whole text in memory until commit (the outputs are small).
// Errors: a message naming the path and the reason (errno text or the kind of file in the way).
#pragma once

#include <cstddef>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>

namespace mf::apps {

/// Empty on success, otherwise what went wrong (naming the path); path is then untouched.
std::string write_file_atomic(const std::string& path, const char* data, std::size_t size);

/// Empty when path is absent or a regular file (what write_file_atomic and open_stream_output
/// accept; a symlink is not followed), otherwise why not (naming path). A tool that writes
/// several outputs checks them all first, so that a refused one leaves the others as they were.
std::string output_target_error(const std::string& path);

/// Opens path for a long streaming write ("w"): absent or a regular file only (then truncated);
/// a symlink or any other kind of file is refused and left as it is. nullptr with *error naming
/// path and the reason.
std::FILE* open_stream_output(const std::string& path, std::string* error);

/// Text collected in memory and written to path with write_file_atomic by commit(); nothing is
/// written if commit() is never called.
class AtomicTextFile : public std::ostringstream {
 public:
  AtomicTextFile() = default;
  explicit AtomicTextFile(std::string path) : path_(std::move(path)) {}
  const std::string& path() const { return path_; }
  /// Writes the text; throws mf::apps::Error with write_file_atomic's message on failure.
  void commit();

 private:
  std::string path_;
};

}  // namespace mf::apps
