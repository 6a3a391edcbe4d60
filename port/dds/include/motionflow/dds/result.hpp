// Result: the error report of every fallible motionflow::dds call.
//
// The library never throws and never aborts on bad input or a bad sample: each call returns a
// Result (or an object whose status() is one). A Result carries a code, the Cyclone DDS return
// code where one was involved, and a human-readable message formatted into a fixed buffer (no
// heap). Apps that prefer exceptions call throw_if_error(), which throws mf::dds::Error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>

namespace mf::dds {

enum class Errc : int {
  ok = 0,
  bad_parameter,      ///< an argument is out of range (bad domain id, null pointer, ...)
  capacity_exceeded,  ///< a message does not fit motionflow's bounds (kMaxJoints, ...)
  timeout,            ///< a wait ran out of time
  not_valid,          ///< the entity was never created (its constructor failed) or was moved from
  bad_sample,         ///< a received sample failed validation (non-finite, inconsistent lengths)
  dds_error,          ///< Cyclone DDS returned an error (dds_code() holds its return code)
};

/// A short name for an error code ("ok", "capacity_exceeded", ...).
const char* to_string(Errc code) noexcept;

class Result {
 public:
  static constexpr std::size_t kMessageCapacity = 160;

  Result() noexcept { msg_[0] = '\0'; }

  /// An error with a printf-style message (truncated to kMessageCapacity - 1 characters).
  static Result error(Errc code, const char* fmt, ...) noexcept
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;

  /// Ok when rc >= 0; otherwise dds_error with dds_code() == rc and "<what>: <Cyclone's text>".
  static Result from_dds(std::int32_t rc, const char* what) noexcept;

  bool ok() const noexcept { return code_ == Errc::ok; }
  explicit operator bool() const noexcept { return ok(); }
  Errc code() const noexcept { return code_; }
  /// The Cyclone DDS return code (DDS_RETCODE_*), 0 when Cyclone was not involved.
  std::int32_t dds_code() const noexcept { return dds_code_; }
  /// "" when ok.
  const char* message() const noexcept { return msg_; }

 private:
  Errc code_ = Errc::ok;
  std::int32_t dds_code_ = 0;
  char msg_[kMessageCapacity];
};

/// The exception thrown by throw_if_error (for apps; the library itself never throws).
class Error : public std::runtime_error {
 public:
  explicit Error(const Result& r) : std::runtime_error(r.message()), code_(r.code()), dds_code_(r.dds_code()) {}
  Errc code() const noexcept { return code_; }
  std::int32_t dds_code() const noexcept { return dds_code_; }

 private:
  Errc code_;
  std::int32_t dds_code_;
};

/// Throws Error when r is not ok.
inline void throw_if_error(const Result& r) {
  if (!r.ok()) throw Error(r);
}

}  // namespace mf::dds
