#include "motionflow/dds/result.hpp"

#include <cstdarg>
#include <cstdio>

#include <dds/dds.h>

#include "motionflow/dds/types.hpp"

namespace mf::dds {

const char* to_string(Errc code) noexcept {
  switch (code) {
    case Errc::kOk: return "ok";
    case Errc::kBadParameter: return "bad_parameter";
    case Errc::kCapacityExceeded: return "capacity_exceeded";
    case Errc::kTimeout: return "timeout";
    case Errc::kNotValid: return "not_valid";
    case Errc::kBadSample: return "bad_sample";
    case Errc::kDdsError: return "dds_error";
  }
  return "?";
}

const char* to_string(NodeState s) noexcept {
  switch (s) {
    case NodeState::kBooting: return "BOOTING";
    case NodeState::kWaiting: return "WAITING";
    case NodeState::kRunning: return "RUNNING";
    case NodeState::kHolding: return "HOLDING";
    case NodeState::kFault: return "FAULT";
  }
  return "?";
}

Result Result::error(Errc code, const char* fmt, ...) noexcept {
  Result r;
  r.code_ = code;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(r.msg_, sizeof r.msg_, fmt, ap);
  va_end(ap);
  return r;
}

Result Result::from_dds(std::int32_t rc, const char* what) noexcept {
  if (rc >= 0) return Result();
  Result r;
  r.code_ = rc == DDS_RETCODE_TIMEOUT ? Errc::kTimeout : Errc::kDdsError;
  r.dds_code_ = rc;
  std::snprintf(r.msg_, sizeof r.msg_, "%s: %s (DDS_RETCODE %d)", what, dds_strretcode(rc), static_cast<int>(rc));
  return r;
}

}  // namespace mf::dds
