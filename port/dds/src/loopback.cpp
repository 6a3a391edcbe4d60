#include "motionflow/dds/loopback.hpp"

#include <cstdio>
#include <cstdlib>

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
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) return Result::error(Errc::kBadParameter, "write_loopback_config_file: cannot open %s", path);
  const bool ok = std::fputs(buf, f) >= 0 && std::fputc('\n', f) != EOF;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return Result::error(Errc::kBadParameter, "write_loopback_config_file: cannot write %s", path);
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
