// Writing output files safely, also as root in a directory others can write to (POSIX).
//
// replace_file(): the whole content is known. The bytes go to a new temporary file in the
// target's directory, named PATH's base name + an unpredictable suffix (".NAME.XXXXXXXXXXXX.tmp",
// 12 random characters from getrandom), created exclusively and without following links
// (O_CREAT | O_EXCL | O_NOFOLLOW: a planted file or symlink at that name makes the create fail
// and another name is tried, up to 64 times), with mode 0666 minus the process umask (what
// fopen(path, "w") gives; 0644 under the usual umask 022). The bytes are written, fsync()ed, the
// file is closed and rename()d over PATH, then the directory is fsync()ed (best effort: its error
// is ignored, the file is already in place). PATH must be absent or a regular file: a symbolic
// link at PATH is refused, not followed (lstat; give the link's target instead), and so is a
// directory, FIFO, device or socket (nothing is opened or replaced). On any failure PATH is
// untouched and the temporary file removed. The lstat check and the rename are two steps: a
// non-regular file put at PATH between them is replaced by the new file, never written through
// (rename does not follow links), so no file outside PATH's directory entry is ever changed. A
// process killed between the create and the rename leaves its temporary file (never PATH) behind.
//
// open_stream_output(): a file written for a long time (a recording, a log). PATH must be absent
// or a regular file: a symlink is refused (lstat, then O_NOFOLLOW), and so is any other
// non-regular file (checked before the open and again with fstat on the opened descriptor, before
// anything is truncated); an existing regular file is truncated and written from the start (as
// fopen(path, "w") does). Created with mode 0666 minus the umask.
//
// A file-size limit (RLIMIT_FSIZE, `ulimit -f`) is an error like any other: both functions set
// SIGXFSZ to be ignored (unless the process installed its own handler), so a write past the
// limit fails with EFBIG ("File too large") instead of killing the process, replace_file removes
// its temporary file and reports it, and a stream's later writes fail (ferror) and are reported
// by its tool.
//
// Cost: replace_file is one lstat, a getrandom, an open, write calls for size bytes, two fsyncs
// (milliseconds on a disk, microseconds on tmpfs), a rename; open_stream_output an lstat, an
// open, an fstat, an ftruncate. Both allocate only the message strings. Errors: false / -1 with
// *error naming the path and the reason (the errno text, or what kind of file is in the way).
#pragma once

#include <cstddef>
#include <string>

namespace mf::port {

/// What kind of file st_mode describes: "a regular file", "a directory", "a symbolic link", "a
/// FIFO", "a character device", "a block device", "a socket" or "a special file".
const char* file_type_name(unsigned mode) noexcept;

/// Sets SIGXFSZ to SIG_IGN if its disposition is the default (idempotent; replace_file and
/// open_stream_output call it): exceeding RLIMIT_FSIZE then fails the write with EFBIG.
void ignore_file_size_signal() noexcept;

/// True when path is absent or a regular file (lstat: a symlink is not followed). False with
/// *error naming path and what is there ("is a FIFO, not a regular file: refused ...") or the
/// errno text. For a tool that writes several outputs: check them all before writing any.
bool output_target_ok(const std::string& path, std::string* error);

/// Replaces (or creates) the regular file at path with size bytes of data, as described above.
/// False with *error (naming path and the reason) on failure; path is then unchanged.
bool replace_file(const std::string& path, const void* data, std::size_t size, std::string* error);

/// Opens path for writing from the start, as described above. A file descriptor (O_WRONLY,
/// O_CLOEXEC, blocking) on success; -1 with *error naming path and the reason, nothing changed.
int open_stream_output(const std::string& path, std::string* error);

}  // namespace mf::port
