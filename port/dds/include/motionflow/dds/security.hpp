// DDS Security profile: the Cyclone DDS configuration that turns on authentication, access
// control and encryption (Cyclone's built-in plugins), and the configuration a tool (node,
// replay, record) creates its participant with. docs/transport.md, "Secure profile".
//
// Cost: these are setup-time calls. They read each file once (at most kMaxSecurityFileBytes),
// allocate a few kilobytes of strings, and never throw except std::bad_alloc. They return an
// error Result (never a silent insecure configuration) when a file is missing, unreadable, not
// a regular file, empty, too large or not of its kind (PEM / S/MIME), naming the file and the
// errno text; when a certificate file (identity CA, identity certificate, permissions CA) holds
// more or fewer than one certificate (Cyclone would silently use the first); and when the
// identity certificate is not a valid X.509 certificate, the private key not an unencrypted PEM
// key, or the key not the certificate's (OpenSSL's X509_check_private_key: with another
// identity's key a node would start and hear nothing). A private key readable by group or
// others is a warning (one line in *warnings), not an error. Cyclone checks the rest
// (signatures, CA chain, validity, subject names) when the participant is created; a failure
// there makes the Participant !valid() and Cyclone logs its reason to stderr.
#pragma once

#include <cstddef>
#include <string>

#include "motionflow/dds/result.hpp"

namespace mf::dds {

/// What a tool appends to its error when a participant with a secure profile was not created.
constexpr const char* kSecurityFailureHint =
    " (secure profile refused: the line Cyclone DDS logged above says which file or check failed)";

/// Largest security document accepted (certificates, keys, signed XML are a few kilobytes).
constexpr std::size_t kMaxSecurityFileBytes = 1u << 20;

/// The six files of one participant's security profile (paths as given; made absolute by
/// security_config).
struct SecurityFiles {
  std::string identity_ca;           ///< PEM: the CA that signed every identity certificate
  std::string identity_certificate;  ///< PEM: this participant's certificate
  std::string private_key;           ///< PEM: its private key (unencrypted)
  std::string permissions_ca;        ///< PEM: the CA that signed governance and permissions
  std::string governance;            ///< S/MIME signed governance document (.p7s)
  std::string permissions;           ///< S/MIME signed permissions of this participant (.p7s)
};

/// The files of directory dir under the names toolchains/make-security.sh writes:
/// identity_ca.pem, identity.pem, identity_key.pem, permissions_ca.pem, governance.p7s,
/// permissions.p7s. Checks them as check_security_files() does.
Result security_files_in(const char* dir, SecurityFiles* out, std::string* warnings = nullptr);

/// Checks that each file is a readable, non-empty regular file of at most kMaxSecurityFileBytes
/// that looks like its kind (a PEM block; an S/MIME signed message), one certificate a
/// certificate file, and the private key the identity certificate's (see the file comment).
/// Warnings (a private key readable by others), one line each, are appended to *warnings.
Result check_security_files(const SecurityFiles& files, std::string* warnings = nullptr);

/// Cyclone DDS XML (`<CycloneDDS><Domain Id="any"><Security>...`) loading the three plugins of
/// the Cyclone DDS this was built against with these files (absolute file: URIs). Checks the
/// files first. Errc::kBadParameter if this Cyclone DDS has no security plugins.
Result security_config(const SecurityFiles& files, std::string* xml);

/// The configuration a tool hands to Participant, and sets as CYCLONEDDS_URI of the process
/// (children and participants made outside this library then use the same): the parts below,
/// joined with commas, in this order (Cyclone applies them in order, a later one overriding
/// what an earlier one set):
///   1. the CYCLONEDDS_URI the process was started with, if set and not empty, so that a
///      deployment's own settings (its <Security> too) are kept, not replaced;
///   2. loopback_config(domain_id) if loopback;
///   3. security_config(security_files_in(security_dir)) if security_dir is not null or empty.
/// Cyclone adds up the network interfaces every part selects (selecting one twice is an error),
/// so with loopback the parts of CYCLONEDDS_URI are read (inline XML, file:// or plain paths):
/// if they select only the loopback interface, part 2 selects none itself; if they select
/// another one, or name a discovery peer other than 127.0.0.1 / localhost, Errc::kBadParameter
/// (--loopback cannot override them). An unreadable file named
/// in CYCLONEDDS_URI is an error naming it. Call it once per process (it prepends the
/// environment it then replaces).
/// Without loopback and security_dir, out is empty and the environment untouched (the tool then
/// uses Cyclone's own configuration, i.e. CYCLONEDDS_URI).
/// The security files' warnings go to *warnings (when given): the tool prints them.
Result tool_config(int domain_id, bool loopback, const char* security_dir, std::string* out,
                   std::string* warnings = nullptr);

/// warnings (lines ending in '\n', as the calls above append them) as "prog: warning: line\n".
std::string warning_lines(const char* prog, const std::string& warnings);

class Participant;
/// tool_config(), then the participant in *out (the command-line tools' DDS start). 0 on success;
/// else *error says what failed (with kSecurityFailureHint when security_dir was given) and the
/// result is the exit code the tools use for it: 2 the configuration, 3 the participant.
int open_tool_participant(int domain_id, bool loopback, const char* security_dir, Participant* out,
                          std::string* error, std::string* warnings = nullptr);

}  // namespace mf::dds
