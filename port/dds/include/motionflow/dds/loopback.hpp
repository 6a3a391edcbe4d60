// Loopback-only Cyclone DDS configuration: for tests, benchmarks and single-machine setups.
//
// The configuration keeps every packet on 127.0.0.1: the only interface is the loopback one,
// multicast is off (discovery is unicast to the peer 127.0.0.1), and sockets are DontRoute.
// A process that uses DDS on a developer or CI machine must run with such a configuration:
// either call set_loopback_env() before the first DDS call, or hand loopback_config() to
// Participant (which then creates the domain with it), or both.
#pragma once

#include <cstddef>
#include <string>

#include "motionflow/dds/result.hpp"

namespace mf::dds {

/// Largest domain id Cyclone's default port mapping supports (7400 + 250 * id must fit).
constexpr int kMaxDomainId = 232;

/// Writes the loopback-only XML configuration for domain_id (0..kMaxDomainId) into buf (NUL
/// terminated). Errc::kBadParameter for a bad id, capacity_exceeded if size is too small
/// (1024 bytes always suffice).
Result loopback_config(int domain_id, char* buf, std::size_t size) noexcept;

/// The same as a string; empty for a bad domain id.
std::string loopback_config(int domain_id);

/// Writes loopback_config(domain_id) to the file at path (for CYCLONEDDS_URI=file://path) with
/// mf::port::replace_file (motionflow/port/output_file.hpp): atomically, through a fresh
/// temporary file; a symlink, directory, FIFO or device at path is refused and left as it is.
/// Errc::kBadParameter with the path and the reason (errno text) on failure.
Result write_loopback_config_file(int domain_id, const char* path) noexcept;

/// Sets CYCLONEDDS_URI of this process to the loopback XML for domain_id, so every participant
/// the process creates afterwards (also by code that does not know this library) stays on
/// loopback. Call it before the first DDS call; child processes inherit it.
Result set_loopback_env(int domain_id) noexcept;

}  // namespace mf::dds
