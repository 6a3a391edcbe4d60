// Result: the error report of every fallible motionflow::dds call.
//
// The library never throws and never aborts on bad input or a bad sample: each call returns a
// Result (or an object whose status() is one). A Result carries a code, the Cyclone DDS return
// code where one was involved, and a human-readable message formatted into a fixed buffer (no
// heap).
#pragma once

#include <cstddef>
#include <cstdint>

namespace mf::dds {

enum class Errc : int {
  kOk = 0,
  kBadParameter,      ///< an argument is out of range (bad domain id, null pointer, ...)
  kCapacityExceeded,  ///< a message does not fit motionflow's bounds (kMaxJoints, ...)
  kTimeout,            ///< a wait ran out of time
  kNotValid,          ///< the entity was never created (its constructor failed) or was moved from
  kBadSample,         ///< a received sample failed validation (non-finite, inconsistent lengths)
  kDdsError,          ///< Cyclone DDS returned an error (dds_code() holds its return code)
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

  bool ok() const noexcept { return code_ == Errc::kOk; }
  explicit operator bool() const noexcept { return ok(); }
  Errc code() const noexcept { return code_; }
  /// The Cyclone DDS return code (DDS_RETCODE_*), 0 when Cyclone was not involved.
  std::int32_t dds_code() const noexcept { return dds_code_; }
  /// "" when ok.
  const char* message() const noexcept { return msg_; }

 private:
  Errc code_ = Errc::kOk;
  std::int32_t dds_code_ = 0;
  char msg_[kMessageCapacity];
};

}  // namespace mf::dds
