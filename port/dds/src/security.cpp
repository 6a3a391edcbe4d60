#include "motionflow/dds/security.hpp"

#include "motionflow/dds/entities.hpp"
#include "motionflow/port/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "motionflow/dds/loopback.hpp"

#if MF_DDS_HAS_OPENSSL
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#endif

namespace mf::dds {

namespace {

enum class Kind { kPem, kSmime };

struct FileRole {
  const char* what;  // for messages
  const char* name;  // in a security directory
  std::string SecurityFiles::*member;
  Kind kind;
};

constexpr FileRole kRoles[] = {
    {"identity CA", "identity_ca.pem", &SecurityFiles::identity_ca, Kind::kPem},
    {"identity certificate", "identity.pem", &SecurityFiles::identity_certificate, Kind::kPem},
    {"private key", "identity_key.pem", &SecurityFiles::private_key, Kind::kPem},
    {"permissions CA", "permissions_ca.pem", &SecurityFiles::permissions_ca, Kind::kPem},
    {"governance", "governance.p7s", &SecurityFiles::governance, Kind::kSmime},
    {"permissions", "permissions.p7s", &SecurityFiles::permissions, Kind::kSmime},
};

// Reads the whole file (bounded) into *text and checks its kind; the message names role and path.
Result check_file(const FileRole& role, const std::string& path, std::string* text) {
  if (path.empty()) return Result::error(Errc::kBadParameter, "security %s: no file given", role.what);
  using F = mf::port::ReadFailure;
  const F rf = mf::port::read_regular_file(path, kMaxSecurityFileBytes, text);
  if (rf.kind == F::kOpen || rf.kind == F::kStat || rf.kind == F::kRead)
    return Result::error(Errc::kBadParameter, "security %s %s: %s", role.what, path.c_str(), std::strerror(rf.err));
  if (rf.kind == F::kNotRegular)
    return Result::error(Errc::kBadParameter, "security %s %s: not a regular file", role.what, path.c_str());
  if (rf.kind == F::kTooLarge)
    return Result::error(Errc::kCapacityExceeded, "security %s %s: %llu bytes, more than the %zu accepted", role.what,
                         path.c_str(), rf.size, kMaxSecurityFileBytes);
  if (text->empty()) return Result::error(Errc::kBadParameter, "security %s %s: file is empty", role.what, path.c_str());
  const std::size_t got = text->size();
  if (std::strlen(text->c_str()) != got)
    return Result::error(Errc::kBadParameter, "security %s %s: binary file (DER?), PEM or S/MIME text expected", role.what,
                         path.c_str());
  const bool looks_right = role.kind == Kind::kPem ? std::strstr(text->c_str(), "-----BEGIN ") != nullptr
                                                   : std::strstr(text->c_str(), "multipart/signed") != nullptr;
  if (!looks_right)
    return Result::error(Errc::kBadParameter, "security %s %s: not %s", role.what, path.c_str(),
                         role.kind == Kind::kPem ? "a PEM file (no '-----BEGIN ')"
                                                 : "an S/MIME signed document (openssl smime -sign -text)");
  return Result();
}

std::size_t count_of(const std::string& text, const char* what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

#if MF_DDS_HAS_OPENSSL
// OpenSSL's reason for the last failure, for a message ("" when it gave none).
std::string openssl_reason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return std::string();
  char buf[160];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (OpenSSL: ") + buf + ")";
}
int no_password(char*, int, int, void*) { return -1; }  // an encrypted key is refused, never prompted for
#endif

// What Cyclone's authentication plugin reads: the first certificate of each certificate file (a
// second one is ignored without a word: refused here), and the identity's private key, which
// must be the certificate's (with another identity's key the node starts and hears nothing).
// Checked with the OpenSSL the plugin uses, before any participant exists.
Result check_identity(const SecurityFiles& f, const std::string texts[], std::string* warnings) {
  for (int i : {0, 1, 3}) {  // identity CA, identity certificate, permissions CA
    const FileRole& role = kRoles[i];
    const std::size_t n = count_of(texts[i], "-----BEGIN CERTIFICATE-----");
    if (n != 1)
      return Result::error(Errc::kBadParameter, "security %s %s: %zu certificates, one expected%s", role.what,
                           (f.*role.member).c_str(), n, n > 1 ? " (Cyclone uses only the first)" : "");
  }
  const std::string& key_path = f.private_key;
  struct stat st{};
  if (warnings != nullptr && ::stat(key_path.c_str(), &st) == 0 && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    char w[64];
    std::snprintf(w, sizeof w, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    *warnings += "security private key " + key_path + " is readable by others (mode " + w +
                 "): anyone on this machine can act as this identity; chmod 600 it\n";
  }
#if MF_DDS_HAS_OPENSSL
  const std::string& cert_path = f.identity_certificate;
  ERR_clear_error();
  BIO* cb = BIO_new_mem_buf(texts[1].data(), static_cast<int>(texts[1].size()));
  X509* cert = cb ? PEM_read_bio_X509(cb, nullptr, nullptr, nullptr) : nullptr;
  BIO_free(cb);
  if (cert == nullptr)
    return Result::error(Errc::kBadParameter, "security identity certificate %s: not a valid X.509 certificate%s",
                         cert_path.c_str(), openssl_reason().c_str());
  BIO* kb = BIO_new_mem_buf(texts[2].data(), static_cast<int>(texts[2].size()));
  EVP_PKEY* key = kb ? PEM_read_bio_PrivateKey(kb, nullptr, no_password, nullptr) : nullptr;
  BIO_free(kb);
  if (key == nullptr) {
    X509_free(cert);
    return Result::error(Errc::kBadParameter, "security private key %s: not an unencrypted PEM private key%s",
                         key_path.c_str(), openssl_reason().c_str());
  }
  const bool match = X509_check_private_key(cert, key) == 1;
  ERR_clear_error();
  EVP_PKEY_free(key);
  X509_free(cert);
  if (!match)
    return Result::error(Errc::kBadParameter, "security private key %s is not the key of %s (another identity's?)",
                         key_path.c_str(), cert_path.substr(cert_path.rfind('/') + 1).c_str());
#endif
  return Result();
}

std::string absolute(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  return path;  // checked before: exists; keep as given if realpath still fails
}

// The path as an XML text node (file: URI).
std::string xml_file_uri(const std::string& path) {
  std::string out = "file:";
  for (const char c : absolute(path)) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

Result check_security_files(const SecurityFiles& files, std::string* warnings) {
  std::string texts[sizeof kRoles / sizeof kRoles[0]];
  for (std::size_t i = 0; i < sizeof kRoles / sizeof kRoles[0]; ++i)
    if (Result r = check_file(kRoles[i], files.*kRoles[i].member, &texts[i]); !r) return r;
  return check_identity(files, texts, warnings);
}

Result security_files_in(const char* dir, SecurityFiles* out, std::string* warnings) {
  if (dir == nullptr || dir[0] == '\0' || out == nullptr)
    return Result::error(Errc::kBadParameter, "security: no directory given");
  struct stat st{};
  if (::stat(dir, &st) != 0) return Result::error(Errc::kBadParameter, "security directory %s: %s", dir, std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) return Result::error(Errc::kBadParameter, "security directory %s: not a directory", dir);
  SecurityFiles f;
  for (const FileRole& role : kRoles) f.*role.member = std::string(dir) + "/" + role.name;
  if (Result r = check_security_files(f, warnings); !r) return r;
  *out = std::move(f);
  return Result();
}

Result security_config(const SecurityFiles& files, std::string* xml) {
  if (xml == nullptr) return Result::error(Errc::kBadParameter, "security_config: no output");
#if defined(MF_DDS_SECURITY_AUTH_LIB) && defined(MF_DDS_SECURITY_AC_LIB) && defined(MF_DDS_SECURITY_CRYPTO_LIB)
  if (Result r = check_security_files(files); !r) return r;
  std::string x = "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><Security>";
  const auto file = [&x](const char* tag, const std::string& path) {
    x += std::string("<") + tag + ">" + xml_file_uri(path) + "</" + tag + ">";
  };
  x += "<Authentication><Library path=\"" MF_DDS_SECURITY_AUTH_LIB
       "\" initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\"/>";
  file("IdentityCA", files.identity_ca);
  file("IdentityCertificate", files.identity_certificate);
  file("PrivateKey", files.private_key);
  x += "</Authentication><AccessControl><Library path=\"" MF_DDS_SECURITY_AC_LIB
       "\" initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\"/>";
  file("PermissionsCA", files.permissions_ca);
  file("Governance", files.governance);
  file("Permissions", files.permissions);
  x += "</AccessControl><Cryptographic><Library path=\"" MF_DDS_SECURITY_CRYPTO_LIB
       "\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/></Cryptographic>";
  x += "</Security></Domain></CycloneDDS>";
  *xml = std::move(x);
  return Result();
#else
  (void)files;
  return Result::error(Errc::kBadParameter, "security: this build's Cyclone DDS has no DDS Security plugins");
#endif
}

namespace {

// Reads a configuration file named in CYCLONEDDS_URI (bounded, like the security files).
Result read_config_file(const std::string& uri, std::string* text) {
  const std::string path = uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri;
  using F = mf::port::ReadFailure;
  const F rf = mf::port::read_regular_file(path, kMaxSecurityFileBytes, text);
  if (rf.kind == F::kOpen || rf.kind == F::kStat || rf.kind == F::kRead)
    return Result::error(Errc::kBadParameter, "CYCLONEDDS_URI file %s: %s", path.c_str(), std::strerror(rf.err));
  if (rf.kind != F::kNone)
    return Result::error(Errc::kBadParameter, "CYCLONEDDS_URI file %s: not a regular file of at most %zu bytes",
                         path.c_str(), kMaxSecurityFileBytes);
  return Result();
}

// The text of every part of a CYCLONEDDS_URI value (inline XML as it is, files read), in the
// way Cyclone splits it: an XML part runs to its </CycloneDDS>, other parts to the next comma.
Result resolve_config(const std::string& uri, std::string* all) {
  std::size_t i = 0;
  while (i < uri.size()) {
    if (uri[i] == ',' || std::isspace(static_cast<unsigned char>(uri[i]))) {
      ++i;
      continue;
    }
    if (uri[i] == '<') {
      const std::size_t end = uri.find("</CycloneDDS>", i);
      const std::size_t stop = end == std::string::npos ? uri.size() : end + 13;
      *all += uri.substr(i, stop - i);
      i = stop;
    } else {
      const std::size_t comma = uri.find(',', i);
      const std::size_t stop = comma == std::string::npos ? uri.size() : comma;
      std::string text;
      if (Result r = read_config_file(uri.substr(i, stop - i), &text); !r) return r;
      *all += text;
      i = stop;
    }
  }
  return Result();
}

// Whether the configuration text selects network interfaces, and whether all of them are the
// loopback one (127.0.0.1 or lo). Cyclone adds the interfaces of every part up (selecting one
// twice is an error), so --loopback cannot override another part's choice: it must know it.
struct InterfaceChoice {
  bool any = false;
  bool all_loopback = true;
  std::string first_other;  // the first non-loopback selection, for the message
};

bool is_loopback_selection(const std::string& s) {
  for (const char* lo : {"\"127.0.0.1\"", "'127.0.0.1'", "\"lo\"", "'lo'", ">127.0.0.1<", ">lo<"})
    if (s.find(lo) != std::string::npos) return true;
  return false;
}

InterfaceChoice interface_choice(const std::string& text) {
  InterfaceChoice c;
  for (const char* tag : {"<NetworkInterface ", "<NetworkInterface>", "<NetworkInterfaceAddress"}) {
    for (std::size_t at = text.find(tag); at != std::string::npos; at = text.find(tag, at + 1)) {
      const std::size_t gt = text.find('>', at);
      std::size_t end = gt == std::string::npos ? text.size() : gt + 1;
      if (std::strcmp(tag, "<NetworkInterfaceAddress") == 0 && gt != std::string::npos) {
        const std::size_t close = text.find('<', gt);  // the element's text
        end = close == std::string::npos ? text.size() : close + 1;
      }
      const std::string sel = text.substr(at, end - at);
      c.any = true;
      if (!is_loopback_selection(sel)) {
        if (c.all_loopback) c.first_other = sel;
        c.all_loopback = false;
      }
    }
  }
  return c;
}

// The first discovery peer of the configuration text that is not 127.0.0.1 / localhost ("" if
// none): with --loopback, discovery must not be sent elsewhere.
std::string first_remote_peer(const std::string& text) {
  for (std::size_t at = text.find("<Peer "); at != std::string::npos; at = text.find("<Peer ", at + 1)) {
    const std::size_t gt = text.find('>', at);
    const std::string peer = text.substr(at, (gt == std::string::npos ? text.size() : gt + 1) - at);
    if (peer.find("127.0.0.1") == std::string::npos && peer.find("localhost") == std::string::npos) return peer;
  }
  return std::string();
}

}  // namespace

Result tool_config(int domain_id, bool loopback, const char* security_dir, std::string* out, std::string* warnings) {
  if (out == nullptr) return Result::error(Errc::kBadParameter, "tool_config: no output");
  out->clear();
  const bool secure = security_dir != nullptr && security_dir[0] != '\0';
  if (!loopback && !secure) return Result();
  std::string cfg;
  if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && env[0] != '\0') cfg = env;
  if (loopback) {
    std::string lo = loopback_config(domain_id);
    if (lo.empty())
      return Result::error(Errc::kBadParameter, "loopback configuration: domain id %d outside [0, %d]", domain_id,
                           kMaxDomainId);
    std::string env_text;
    if (Result r = resolve_config(cfg, &env_text); !r) return r;
    const InterfaceChoice ifs = interface_choice(env_text);
    if (!ifs.all_loopback)
      return Result::error(Errc::kBadParameter,
                           "--loopback: CYCLONEDDS_URI selects a network interface other than loopback (%.60s)",
                           ifs.first_other.c_str());
    if (const std::string peer = first_remote_peer(env_text); !peer.empty())
      return Result::error(Errc::kBadParameter, "--loopback: CYCLONEDDS_URI names a peer off this machine (%.60s)",
                           peer.c_str());
    if (ifs.any) {  // already on loopback: selecting it again would be an error in Cyclone
      const std::size_t a = lo.find("<Interfaces>"), b = lo.find("</Interfaces>");
      if (a != std::string::npos && b != std::string::npos) lo.erase(a, b + 13 - a);
    }
    cfg += (cfg.empty() ? "" : ",") + lo;
  }
  if (secure) {
    SecurityFiles files;
    if (Result r = security_files_in(security_dir, &files, warnings); !r) return r;
    std::string sec;
    if (Result r = security_config(files, &sec); !r) return r;
    cfg += (cfg.empty() ? "" : ",") + sec;
  }
  if (::setenv("CYCLONEDDS_URI", cfg.c_str(), 1) != 0)
    return Result::error(Errc::kBadParameter, "tool_config: setenv CYCLONEDDS_URI: %s", std::strerror(errno));
  *out = std::move(cfg);
  return Result();
}

std::string warning_lines(const char* prog, const std::string& warnings) {
  std::string out;
  for (std::size_t at = 0; at < warnings.size();) {
    std::size_t nl = warnings.find('\n', at);
    if (nl == std::string::npos) nl = warnings.size();
    out += std::string(prog) + ": warning: " + warnings.substr(at, nl - at) + "\n";
    at = nl + 1;
  }
  return out;
}

int open_tool_participant(int domain_id, bool loopback, const char* security_dir, Participant* out,
                          std::string* error, std::string* warnings) {
  std::string cfg;
  if (const Result r = tool_config(domain_id, loopback, security_dir, &cfg, warnings); !r.ok()) {
    *error = std::string("DDS configuration: ") + r.message();
    return 2;
  }
  *out = Participant(domain_id, cfg.empty() ? nullptr : cfg.c_str());
  if (out->valid()) return 0;
  const bool secure = security_dir != nullptr && *security_dir != '\0';
  *error = "DDS participant (domain " + std::to_string(domain_id) + "): " + out->status().message() +
           (secure ? kSecurityFailureHint : "");
  return 3;
}

}  // namespace mf::dds
