// DDS Security (the secure profile, docs/transport.md): a reader in this process with the node's
// identity, writers in a second process (mf_dds_test_peer) with other identities, all on
// loopback with the certificates toolchains/make-security.sh makes into this test's build dir.
//
//   - a permitted writer (the replay identity) reaches the secure reader;
//   - a writer without security (unauthenticated) is not heard: 0 samples, never matched;
//   - an authenticated writer without write permission on the hand topic is refused: by its own
//     participant (it cannot create the writer), and, when its governance lets it create one
//     anyway (a tampered-with peer), by the reader's participant: 0 samples, never matched;
//   - the traffic is encrypted: the sample's bytes are not in any packet on lo (AF_PACKET
//     capture, needs root or CAP_NET_RAW), while an insecure control run shows them.
// Each refusal case also runs its control (the same writer heard by a reader without
// security), so a test that cannot fail would show.
//
// Domain ids 171..179 (one per test case).
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "loopback_capture.hpp"
#include "motionflow/dds/dds.hpp"

namespace mfd = mf::dds;
using mfd::msg::PointStamped;

namespace {

constexpr std::int64_t kSecond = 1'000'000'000LL;
constexpr const char* kHand = "rt/motionflow/hand";  // what the node's permissions cover
// The peer's flood-hand samples carry point.x = this (8 distinctive bytes on the wire).
constexpr double kFloodMarker = 31415.926535897932;

// The test CA and identities: made by the ctest fixture test_dds_security_certs, or here (run
// by hand) when missing.
std::string make_security(const std::string& dir) {
  const std::string cmd =
      "rm -rf '" + dir + "' && bash '" + MF_SOURCE_DIR + "/toolchains/make-security.sh' '" + dir + "' >/dev/null";
  INFO(cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dir;
}
const std::string& security_root() {
  static const std::string dir = [] {
    const std::string d = std::string(MF_TEST_TMP_DIR) + "/security";
    return access((d + "/denied-open/permissions.p7s").c_str(), R_OK) == 0 ? d : make_security(d);
  }();
  return dir;
}
std::string identity(const char* who) { return security_root() + "/" + who; }

// A participant of this process on loopback, secure with identity `who` (nullptr: insecure).
mfd::Participant participant(int domain, const char* who) {
  std::string cfg = mfd::loopback_config(domain);
  if (who != nullptr) {
    mfd::SecurityFiles files;
    const mfd::Result r = mfd::security_files_in(identity(who).c_str(), &files);
    INFO(r.message());
    REQUIRE(r.ok());
    std::string sec;
    REQUIRE(mfd::security_config(files, &sec).ok());
    cfg += "," + sec;
  }
  mfd::Participant p(domain, cfg.c_str());
  INFO(p.status().message());
  REQUIRE(p.valid());
  return p;
}

class Peer : public mf::test::ChildProcess {
 public:
  explicit Peer(const std::vector<std::string>& args) : ChildProcess(MF_DDS_TEST_PEER, args) {}
};

// Peer arguments of a flood of `count` hand samples, one every 10 ms, as identity `who`.
std::vector<std::string> flood(int domain, const char* who, int count) {
  std::vector<std::string> a;
  if (who != nullptr) a = {"--security", identity(who)};
  for (const std::string& s : {std::string("flood-hand"), std::to_string(domain), std::string(kHand),
                               std::to_string(count), std::string("10000")})
    a.push_back(s);
  return a;
}

struct Heard {
  std::size_t samples = 0;    // hand samples the reader took
  std::uint32_t matched = 0;  // writers the reader had matched at the end
  std::string peer_out;       // what the peer printed
  int peer_rc = -1;
};

// Runs the peer with args against a reader (identity reader_who, nullptr: insecure) on domain
// and counts what the reader takes until the peer ends.
Heard listen(int domain, const char* reader_who, const std::vector<std::string>& peer_args) {
  mfd::Participant p = participant(domain, reader_who);
  mfd::Reader<PointStamped> r(p, kHand, mfd::QosProfile::sensor_data(256), 256);
  INFO(r.status().message());
  REQUIRE(r.valid());
  Heard h;
  std::atomic<bool> stop{false};
  std::atomic<std::size_t> samples{0};
  std::atomic<std::uint32_t> matched{0};
  std::thread counter([&] {
    for (bool last = false;; last = stop) {  // one more round after stop: late arrivals
      (void)r.wait(last ? 300'000'000 : 50'000'000);
      if (r.take().ok())
        for (std::size_t i = 0; i < r.count(); ++i)
          if (r[i].point_.x_ == kFloodMarker) ++samples;
      matched = std::max(matched.load(), r.matched_writers());
      if (last) break;
    }
  });
  {
    Peer peer(peer_args);
    if (peer.started()) {
      h.peer_rc = peer.wait_exit(30'000);
      (void)peer.wait_line("done", 2'000);  // collects what it printed (the pipe is at EOF)
      h.peer_out = peer.lines();
    }
  }
  stop = true;
  counter.join();
  h.samples = samples;
  h.matched = matched;
  return h;
}

}  // namespace

TEST_CASE("security: a permitted writer reaches a secure reader", "[dds][security]") {
  const Heard h = listen(171, "node", flood(171, "replay", 300));
  INFO(h.peer_out);
  CHECK(h.peer_rc == 0);
  CHECK(h.matched == 1);
  CHECK(h.samples > 100);  // 3 s of samples; the handshake takes a fraction of a second
}

TEST_CASE("security: an unauthenticated writer is not heard", "[dds][security]") {
  SECTION("control: without security on the reader, the same writer is heard") {
    const Heard h = listen(172, nullptr, flood(172, nullptr, 150));
    INFO(h.peer_out);
    CHECK(h.peer_rc == 0);
    CHECK(h.samples > 50);
  }
  SECTION("secure reader") {
    const Heard h = listen(172, "node", flood(172, nullptr, 150));
    INFO(h.peer_out);
    CHECK(h.peer_rc == 0);
    CHECK(h.matched == 0);
    CHECK(h.samples == 0);
    CHECK(h.peer_out.find("matched 0") != std::string::npos);
  }
}

TEST_CASE("security: an identity without write permission on the hand topic cannot create the writer",
          "[dds][security]") {
  const Heard h = listen(173, "node", flood(173, "denied", 150));
  INFO(h.peer_out);
  CHECK(h.peer_rc == 3);
  CHECK(h.peer_out.find("refused:") != std::string::npos);
  CHECK(h.peer_out.find("Not Allowed By Security") != std::string::npos);
  CHECK(h.samples == 0);
}

TEST_CASE("security: a tampered-with peer without write permission is refused by the reader", "[dds][security]") {
  // denied-open: the denied identity (its signed permissions publish nothing) with a governance
  // that does not check write access, so its own participant lets it create the hand writer
  // ("ready", exit 0): only the reader's participant can refuse it.
  SECTION("control: a reader whose governance does not check write access hears it") {
    // node-open: the node's identity and permissions with that same open governance.
    const std::string open = security_root() + "/node-open";
    REQUIRE(std::system(("rm -rf '" + open + "' && cp -r '" + identity("node") + "' '" + open + "' && cp '" +
                         security_root() + "/ca/governance-open.p7s' '" + open + "/governance.p7s'")
                            .c_str()) == 0);
    const Heard h = listen(174, "node-open", flood(174, "denied-open", 150));
    INFO(h.peer_out);
    CHECK(h.peer_rc == 0);
    CHECK(h.samples > 50);
  }
  SECTION("the node's governance: none of it is heard") {
    const Heard h = listen(174, "node", flood(174, "denied-open", 150));
    INFO(h.peer_out);
    CHECK(h.peer_rc == 0);
    CHECK(h.peer_out.find("ready") != std::string::npos);
    CHECK(h.peer_out.find("matched 0") != std::string::npos);
    CHECK(h.matched == 0);
    CHECK(h.samples == 0);
  }
}

TEST_CASE("security: the samples are encrypted on the wire", "[dds][security]") {
  SECTION("control: without security the sample's bytes are in the packets") {
    mf::test::LoopbackCapture cap(175);
    INFO(cap.error());
    REQUIRE(cap.error().empty());
    const Heard h = listen(175, nullptr, flood(175, nullptr, 100));
    INFO(h.peer_out);
    CHECK(h.samples > 50);
    CHECK(cap.packets() > 50);
    CHECK(cap.packets_containing(&kFloodMarker, sizeof kFloodMarker) > 20);
  }
  SECTION("secure: heard, and no packet holds the sample's bytes") {
    mf::test::LoopbackCapture cap(176);
    INFO(cap.error());
    REQUIRE(cap.error().empty());
    const Heard h = listen(176, "node", flood(176, "replay", 100));
    INFO(h.peer_out);
    CHECK(h.samples > 50);
    CHECK(cap.packets() > 50);
    CHECK(cap.packets_containing(&kFloodMarker, sizeof kFloodMarker) == 0);
  }
}

TEST_CASE("security: bad security files are a clear error, never an insecure start", "[dds][security]") {
  const std::string bad = std::string(MF_TEST_TMP_DIR) + "/security-bad";
  REQUIRE(std::system(("rm -rf '" + bad + "' && cp -r '" + identity("node") + "' '" + bad + "'").c_str()) == 0);
  mfd::SecurityFiles files;
  SECTION("a missing file is named with the reason") {
    REQUIRE(std::remove((bad + "/identity.pem").c_str()) == 0);
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK_FALSE(r.ok());
    CHECK(std::string(r.message()) ==
          "security identity certificate " + bad + "/identity.pem: No such file or directory");
  }
  SECTION("a file that is not PEM") {
    std::ofstream(bad + "/identity_key.pem") << "not a key\n";
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK_FALSE(r.ok());
    CHECK(std::string(r.message()).find("private key " + bad + "/identity_key.pem: not a PEM file") != std::string::npos);
  }
  SECTION("a directory where a signed document should be") {
    REQUIRE(std::remove((bad + "/governance.p7s").c_str()) == 0);
    REQUIRE(std::system(("mkdir '" + bad + "/governance.p7s'").c_str()) == 0);
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK(std::string(r.message()) == "security governance " + bad + "/governance.p7s: not a regular file");
  }
  SECTION("no such directory") {
    std::string out;
    const mfd::Result r = mfd::tool_config(177, true, (bad + "/nope").c_str(), &out);
    CHECK(std::string(r.message()) == "security directory " + bad + "/nope: No such file or directory");
    CHECK(out.empty());
  }
  SECTION("a certificate that is PEM but not valid: refused before DDS, naming it") {
    std::ofstream(bad + "/identity.pem") << "-----BEGIN CERTIFICATE-----\nAAAA\n-----END CERTIFICATE-----\n";
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK(std::string(r.message()).rfind("security identity certificate " + bad + "/identity.pem: not a valid X.509 certificate", 0) == 0);
  }
  SECTION("its own certificate with another identity's private key: refused, naming both (D13)") {
    REQUIRE(std::system(("cp '" + identity("replay") + "/identity_key.pem' '" + bad + "/'").c_str()) == 0);
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK(std::string(r.message()) ==
          "security private key " + bad + "/identity_key.pem is not the key of identity.pem (another identity's?)");
    std::string out;
    CHECK_FALSE(mfd::tool_config(177, true, bad.c_str(), &out).ok());
    CHECK(out.empty());
  }
  SECTION("two certificates in one file: refused (Cyclone would use the first) (D13)") {
    REQUIRE(std::system(("cat '" + identity("replay") + "/identity.pem' >> '" + bad + "/identity.pem'").c_str()) == 0);
    const mfd::Result r = mfd::security_files_in(bad.c_str(), &files);
    CHECK(std::string(r.message()) ==
          "security identity certificate " + bad + "/identity.pem: 2 certificates, one expected (Cyclone uses only the first)");
    REQUIRE(std::system(("cp '" + identity("node") + "/identity.pem' '" + bad + "/' && cat '" + bad + "/identity_ca.pem' >> '" +
                         bad + "/permissions_ca.pem'")
                            .c_str()) == 0);
    const std::string ca = mfd::security_files_in(bad.c_str(), &files).message();
    CHECK(ca.rfind("security permissions CA " + bad + "/permissions_ca.pem: 2 certificates", 0) == 0);
  }
  SECTION("a private key readable by others: a warning, not an error (D13)") {
    std::string warnings;
    REQUIRE(mfd::security_files_in(bad.c_str(), &files, &warnings).ok());
    CHECK(warnings.empty());
    REQUIRE(::chmod((bad + "/identity_key.pem").c_str(), 0644) == 0);
    REQUIRE(mfd::security_files_in(bad.c_str(), &files, &warnings).ok());
    CHECK(warnings == "security private key " + bad + "/identity_key.pem is readable by others (mode 0644): anyone on "
                                                      "this machine can act as this identity; chmod 600 it\n");
    CHECK(mfd::warning_lines("motionflow-node", warnings) == "motionflow-node: warning: " + warnings);
  }
  SECTION("a certificate of another CA: the participant is not created") {
    const std::string other = make_security(std::string(MF_TEST_TMP_DIR) + "/security-other");
    REQUIRE(std::system(("cp '" + other + "/node/identity.pem' '" + other + "/node/identity_key.pem' '" + bad + "/'")
                            .c_str()) == 0);
    REQUIRE(mfd::security_files_in(bad.c_str(), &files).ok());
    std::string sec;
    REQUIRE(mfd::security_config(files, &sec).ok());
    mfd::Participant p(178, (mfd::loopback_config(178) + "," + sec).c_str());
    CHECK_FALSE(p.valid());
  }
}

TEST_CASE("security: tool_config keeps CYCLONEDDS_URI and adds loopback and the secure profile", "[dds][security]") {
  const char* old = std::getenv("CYCLONEDDS_URI");
  const std::string saved = old != nullptr ? old : "";
  std::string out;
  SECTION("kept first, loopback without a second interface, security last") {
    const std::string env = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
                            "</Interfaces></General><Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>";
    REQUIRE(::setenv("CYCLONEDDS_URI", env.c_str(), 1) == 0);
    const mfd::Result r = mfd::tool_config(179, true, identity("node").c_str(), &out);
    INFO(r.message());
    REQUIRE(r.ok());
    CHECK(out.rfind(env + ",", 0) == 0);
    CHECK(out.find("<Interfaces>", env.size()) == std::string::npos);
    CHECK(out.find("<Peer address=\"127.0.0.1\"/>") != std::string::npos);
    CHECK(out.find("<Security>") > out.find("<Peer address"));
    CHECK(std::string(std::getenv("CYCLONEDDS_URI")) == out);
    mfd::Participant p(179, out.c_str());  // Cyclone takes the merged configuration
    INFO(p.status().message());
    CHECK(p.valid());
  }
  SECTION("a file in CYCLONEDDS_URI that selects lo: loopback adds no interface") {
    REQUIRE(::setenv("CYCLONEDDS_URI", "file://" MF_SOURCE_DIR "/port/dds/cyclonedds-loopback.xml", 1) == 0);
    REQUIRE(mfd::tool_config(179, true, nullptr, &out).ok());
    CHECK(out.find("<Interfaces>") == std::string::npos);
  }
  SECTION("a non-loopback interface in CYCLONEDDS_URI is refused with --loopback") {
    REQUIRE(::setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"eth0\"/>"
                                       "</Interfaces></General></Domain></CycloneDDS>", 1) == 0);
    const mfd::Result r = mfd::tool_config(179, true, nullptr, &out);
    CHECK(std::string(r.message()).find("selects a network interface other than loopback") != std::string::npos);
  }
  SECTION("a discovery peer off this machine in CYCLONEDDS_URI is refused with --loopback") {
    REQUIRE(::setenv("CYCLONEDDS_URI", "<CycloneDDS><Domain><Discovery><Peers><Peer address=\"10.1.2.3\"/>"
                                       "</Peers></Discovery></Domain></CycloneDDS>", 1) == 0);
    const mfd::Result r = mfd::tool_config(179, true, nullptr, &out);
    CHECK(std::string(r.message()) ==
          "--loopback: CYCLONEDDS_URI names a peer off this machine (<Peer address=\"10.1.2.3\"/>)");
  }
  SECTION("an unreadable file in CYCLONEDDS_URI is named") {
    REQUIRE(::setenv("CYCLONEDDS_URI", "file:///nonexistent/cdds.xml", 1) == 0);
    const mfd::Result r = mfd::tool_config(179, true, nullptr, &out);
    CHECK(std::string(r.message()) == "CYCLONEDDS_URI file /nonexistent/cdds.xml: No such file or directory");
  }
  SECTION("neither loopback nor security: nothing, environment untouched") {
    REQUIRE(::setenv("CYCLONEDDS_URI", "x", 1) == 0);
    REQUIRE(mfd::tool_config(179, false, nullptr, &out).ok());
    CHECK(out.empty());
    CHECK(std::string(std::getenv("CYCLONEDDS_URI")) == "x");
  }
  REQUIRE(::setenv("CYCLONEDDS_URI", saved.c_str(), 1) == 0);
}
