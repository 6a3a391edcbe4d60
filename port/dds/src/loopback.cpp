#include "motionflow/dds/loopback.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "motionflow/port/output_file.hpp"

namespace mf::dds {

namespace {
// Keep in step with port/dds/cyclonedds-loopback.xml (which says Id="any").
constexpr const char* kLoopbackTemplate =
    "<CycloneDDS xmlns=\"https://cdds.io/config\">"
    "<Domain Id=\"%d\">"
    "<General>"
    "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast>"
    "<DontRoute>true</DontRoute>"
    "</General>"
    "<Discovery>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers>"
    "<ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"
    "</Discovery>"
    "</Domain>"
    "</CycloneDDS>";
}  // namespace

Result loopback_config(int domain_id, char* buf, std::size_t size) noexcept {
  if (domain_id < 0 || domain_id > kMaxDomainId)
    return Result::error(Errc::kBadParameter, "loopback_config: domain id %d outside [0, %d]", domain_id, kMaxDomainId);
  if (buf == nullptr || size == 0) return Result::error(Errc::kBadParameter, "loopback_config: no buffer");
  const int n = std::snprintf(buf, size, kLoopbackTemplate, domain_id);
  if (n < 0 || static_cast<std::size_t>(n) >= size)
    return Result::error(Errc::kCapacityExceeded, "loopback_config: needs %d bytes, buffer has %zu", n + 1, size);
  return Result();
}

std::string loopback_config(int domain_id) {
  char buf[1024];
  if (!loopback_config(domain_id, buf, sizeof buf)) return std::string();
  return std::string(buf);
}

Result write_loopback_config_file(int domain_id, const char* path) noexcept {
  char buf[1024];
  Result r = loopback_config(domain_id, buf, sizeof buf);
  if (!r) return r;
  if (path == nullptr) return Result::error(Errc::kBadParameter, "write_loopback_config_file: no path");
  const std::size_t n = std::strlen(buf);
  buf[n] = '\n';  // n < sizeof buf (loopback_config checked): the newline replaces the NUL
  try {
    std::string error;
    if (!mf::port::replace_file(path, buf, n + 1, &error))
      return Result::error(Errc::kBadParameter, "write_loopback_config_file: %s", error.c_str());
  } catch (...) {  // std::bad_alloc from the message
    return Result::error(Errc::kBadParameter, "write_loopback_config_file: cannot write %s (out of memory)", path);
  }
  return Result();
}

Result set_loopback_env(int domain_id) noexcept {
  char buf[1024];
  Result r = loopback_config(domain_id, buf, sizeof buf);
  if (!r) return r;
  if (::setenv("CYCLONEDDS_URI", buf, 1) != 0)
    return Result::error(Errc::kBadParameter, "set_loopback_env: setenv failed");
  return Result();
}

}  // namespace mf::dds
