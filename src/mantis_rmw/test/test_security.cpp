// DDS Security end to end, with separate processes (mantis_rmw_security_peer)
// configured only through the MANTIS_SECURITY_* environment, on a keystore
// this test creates with the keystore library (as `mantis security` does).
//
// Covers, per backend: secured participants exchange data; unsecured ones can
// neither read secured data nor inject samples a secured reader accepts; an
// enclave whose permissions lack a topic cannot publish or subscribe it; the
// payload is absent from the UDP traffic captured on loopback (AF_PACKET,
// needs root: skipped otherwise) while an unsecured pair's payload is there;
// expired and wrongly signed certificates are refused with a clear error;
// Enforce vs Permissive with a missing enclave. Cross-vendor: secured Cyclone
// and Fast DDS exchange data in both directions (Cyclone beginning the
// handshake), and the known failure when Fast DDS begins it.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mantis_rmw/discovery.hpp"
#include "mantis_rmw/keystore.hpp"
#include "mantis_rmw/security.hpp"
#include "test_support.hpp"

extern char** environ;

namespace mantis::rmw {
namespace {

namespace fs = std::filesystem;
namespace ks = keystore;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Watches the UDP payloads on the loopback interface for byte patterns
// (searched as packets arrive; nothing is stored, since other tests on this
// host may be moving large samples over loopback at the same time).
class LoopbackCapture {
 public:
  explicit LoopbackCapture(std::vector<std::string> needles)
      : needles_(std::move(needles)), found_(needles_.size(), false) {
    fd_ = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) {
      return;
    }
    sockaddr_ll addr{};
    addr.sll_family = AF_PACKET;
    addr.sll_protocol = htons(ETH_P_ALL);
    addr.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    timeval tv{0, 100000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    int rcvbuf = 32 << 20;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      close(fd_);
      fd_ = -1;
      return;
    }
    ok_ = true;
    thread_ = std::thread([this] { run(); });
  }
  ~LoopbackCapture() { stop(); }
  bool ok() const { return ok_; }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) {
      thread_.join();
    }
    if (fd_ >= 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  std::size_t udp_packets() const { return packets_; }
  // Whether needles[i] occurred in a UDP payload (valid after stop()).
  bool found(std::size_t i) const { return found_.at(i); }

 private:
  void run() {
    std::vector<char> buf(70000);
    while (!stop_) {
      const ssize_t n = recv(fd_, buf.data(), buf.size(), 0);
      if (n < static_cast<ssize_t>(sizeof(ether_header) + sizeof(iphdr) + sizeof(udphdr))) {
        continue;
      }
      const auto* eth = reinterpret_cast<const ether_header*>(buf.data());
      if (ntohs(eth->ether_type) != ETHERTYPE_IP) {
        continue;
      }
      const auto* ip = reinterpret_cast<const iphdr*>(buf.data() + sizeof(ether_header));
      if (ip->protocol != IPPROTO_UDP) {
        continue;
      }
      const std::size_t off = sizeof(ether_header) + ip->ihl * 4u + sizeof(udphdr);
      if (off >= static_cast<std::size_t>(n)) {
        continue;
      }
      const char* begin = buf.data() + off;
      const char* end = buf.data() + n;
      for (std::size_t i = 0; i < needles_.size(); ++i) {
        if (!found_[i] && std::search(begin, end, needles_[i].begin(), needles_[i].end()) != end) {
          found_[i] = true;
        }
      }
      ++packets_;
    }
  }
  int fd_ = -1;
  bool ok_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::vector<std::string> needles_;
  std::vector<bool> found_;  // written by the thread until stop()
  std::size_t packets_ = 0;
};

// A keystore shared by all tests of this process.
class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/mantis_rmw_security_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    keystore_ = root_ / "keystore";
    ks::create_keystore(keystore_);
    for (const char* e : {"/talker", "/listener", "/restricted", "/foreign"}) {
      ks::create_enclave(keystore_, e);
    }
    ks::Validity expired;
    expired.start_offset_s = -30 * 86400;
    expired.duration_s = 10 * 86400;
    ks::create_enclave(keystore_, "/expired", expired);
    // /foreign gets an identity from another keystore's CA.
    const fs::path other = root_ / "other";
    ks::create_keystore(other);
    ks::create_enclave(other, "/foreign");
    for (const char* f : {"cert.pem", "key.pem"}) {
      fs::copy_file(other / "enclaves/foreign" / f, keystore_ / "enclaves/foreign" / f,
                    fs::copy_options::overwrite_existing);
    }
    // /restricted may use only ".../allowed".
    const std::string ns = "/mantis_rmw_test/" + std::to_string(getpid());
    const fs::path policy = root_ / "policy.xml";
    std::ofstream(policy) << "<policy version=\"0.2.0\"><enclaves><enclave path=\"/restricted\"><profiles>"
                          << "<profile ns=\"" << ns << "\" node=\"n\">"
                          << "<topics publish=\"ALLOW\" subscribe=\"ALLOW\"><topic>allowed</topic></topics>"
                          << "</profile></profiles></enclave></enclaves></policy>";
    ks::create_permission(keystore_, "/restricted", policy);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  struct Result {
    int exit_code = -1;
    std::string out;
    std::string err;
    long received() const {
      const auto pos = out.find("received ");
      return pos == std::string::npos ? -1 : std::atol(out.c_str() + pos + 9);
    }
  };

  // A running peer process.
  class Proc {
   public:
    Proc(const std::vector<std::string>& args, const std::map<std::string, std::string>& env, const fs::path& log) {
      out_ = log.string() + ".out";
      err_ = log.string() + ".err";
      std::vector<std::string> envs;
      for (char** e = environ; *e != nullptr; ++e) {
        const std::string kv = *e;
        const std::string key = kv.substr(0, kv.find('='));
        if (key.rfind("MANTIS_SECURITY_", 0) == 0 || key.rfind("ROS_SECURITY_", 0) == 0 ||
            key == "MANTIS_RMW_IMPLEMENTATION" || env.count(key) != 0) {
          continue;
        }
        envs.push_back(kv);
      }
      for (const auto& [k, v] : env) {
        envs.push_back(k + "=" + v);
      }
      std::vector<char*> argv;
      std::vector<std::string> a = args;
      for (auto& s : a) {
        argv.push_back(s.data());
      }
      argv.push_back(nullptr);
      std::vector<char*> envp;
      for (auto& s : envs) {
        envp.push_back(s.data());
      }
      envp.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addopen(&fa, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_addopen(&fa, 2, err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data()) != 0) {
        pid_ = -1;
      }
      posix_spawn_file_actions_destroy(&fa);
    }
    ~Proc() {
      if (pid_ > 0) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
      }
    }
    Result wait() {
      Result r;
      if (pid_ > 0) {
        int status = 0;
        waitpid(pid_, &status, 0);
        r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        pid_ = -1;
      }
      r.out = slurp(out_);
      r.err = slurp(err_);
      return r;
    }

   private:
    pid_t pid_ = -1;
    std::string out_;
    std::string err_;
  };

  // env for a peer on `backend`, secured with `enclave` unless empty.
  std::map<std::string, std::string> env(const std::string& backend, const std::string& enclave,
                                         const std::string& strategy = "Enforce") const {
    std::map<std::string, std::string> e{{"MANTIS_RMW_IMPLEMENTATION", backend}};
    if (!enclave.empty()) {
      e["MANTIS_SECURITY_ENABLE"] = "true";
      e["MANTIS_SECURITY_KEYSTORE"] = keystore_.string();
      e["MANTIS_SECURITY_ENCLAVE_OVERRIDE"] = enclave;
      e["MANTIS_SECURITY_STRATEGY"] = strategy;
    }
    return e;
  }

  std::unique_ptr<Proc> start(const std::string& role, const std::string& topic, double seconds,
                              const std::string& marker, const std::map<std::string, std::string>& e) {
    const fs::path log = root_ / (marker + "_" + role + "_" + std::to_string(counter_++));
    return std::make_unique<Proc>(
        std::vector<std::string>{MANTIS_RMW_SECURITY_PEER, role, std::to_string(test::test_domain_id()), topic,
                                 std::to_string(seconds), marker, "local"},
        e, log);
  }

  static std::string marker(const std::string& tag) {
    return "MNTS" + tag + std::to_string(getpid()) + "Q";
  }

  // Secured publisher (marker A) and subscriber exchange data while an
  // unsecured subscriber reads nothing of it, an unsecured publisher (marker
  // B) gets nothing into a secured subscriber, and a plain pair on another
  // topic (marker C) is the capture's control.
  void secured_vs_plain(const std::string& backend) {
    const std::string topic = test::unique_topic("secured_" + backend);
    const std::string plain_topic = test::unique_topic("plain_" + backend);
    const std::string a = marker("A" + backend), b = marker("B" + backend), c = marker("C" + backend);
    LoopbackCapture capture({a, c});
    const double s = 6.0;
    auto secure_sub = start("sub", topic, s, a, env(backend, "/listener"));
    auto plain_sub = start("sub", topic, s, a, env(backend, ""));
    auto secure_sub_b = start("sub", topic, s, b, env(backend, "/listener"));
    auto control_sub = start("sub", plain_topic, s, c, env(backend, ""));
    auto secure_pub = start("pub", topic, s, a, env(backend, "/talker"));
    auto plain_pub = start("pub", topic, s, b, env(backend, ""));
    auto control_pub = start("pub", plain_topic, s, c, env(backend, ""));
    const Result rs = secure_sub->wait(), rp = plain_sub->wait(), rb = secure_sub_b->wait(), rc = control_sub->wait();
    for (auto* p : {secure_pub.get(), plain_pub.get(), control_pub.get()}) {
      const Result r = p->wait();
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    capture.stop();
    ASSERT_EQ(rs.exit_code, 0) << rs.err;
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    ASSERT_EQ(rb.exit_code, 0) << rb.err;
    ASSERT_EQ(rc.exit_code, 0) << rc.err;
    EXPECT_GT(rs.received(), 50) << "secured pair exchanged nothing: " << rs.out << rs.err;
    EXPECT_EQ(rp.received(), 0) << "unsecured subscriber read secured data: " << rp.out;
    EXPECT_EQ(rb.received(), 0) << "secured subscriber accepted unsecured samples: " << rb.out;
    EXPECT_GT(rc.received(), 50) << "unsecured control pair exchanged nothing: " << rc.out << rc.err;
    if (!capture.ok()) {
      GTEST_SKIP() << "wire check skipped: no AF_PACKET socket (needs root or CAP_NET_RAW)";
    }
    EXPECT_GT(capture.udp_packets(), 100u);
    EXPECT_TRUE(capture.found(1)) << "control: the unsecured payload should be visible on the wire";
    EXPECT_FALSE(capture.found(0)) << "the secured payload is visible on the wire (not encrypted)";
  }

  void permissions_limit_topics(const std::string& backend) {
    const std::string allowed = test::unique_topic("allowed");
    const std::string other = test::unique_topic("other_" + backend);
    const std::string m = marker("P" + backend);
    for (const char* role : {"pub", "sub"}) {
      auto denied = start(role, other, 0.5, m, env(backend, "/restricted"));
      const Result r = denied->wait();
      EXPECT_EQ(r.exit_code, 3) << role << " on a topic the permissions lack was not refused: " << r.out << r.err;
      EXPECT_NE(r.err.find("permissions do not allow"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(other), std::string::npos) << r.err;
    }
    // The same enclave may use its allowed topic, with a fully permitted peer.
    auto sub = start("sub", allowed, 5.0, m, env(backend, "/listener"));
    auto pub = start("pub", allowed, 5.0, m, env(backend, "/restricted"));
    const Result rs = sub->wait(), rp = pub->wait();
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    ASSERT_EQ(rs.exit_code, 0) << rs.err;
    EXPECT_GT(rs.received(), 20) << rs.out << rs.err;
  }

  void bad_certificates(const std::string& backend) {
    const std::string topic = test::unique_topic("certs");
    {
      const Result r = start("pub", topic, 0.5, "x", env(backend, "/expired"))->wait();
      EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
      EXPECT_NE(r.err.find("enclaves/expired/cert.pem' expired on"), std::string::npos) << r.err;
    }
    {
      const Result r = start("pub", topic, 0.5, "x", env(backend, "/foreign"))->wait();
      EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
      EXPECT_NE(r.err.find("enclaves/foreign/cert.pem' is not signed by the identity CA"), std::string::npos)
          << r.err;
    }
  }

  void strategies(const std::string& backend) {
    const std::string topic = test::unique_topic("strategy");
    {
      const Result r = start("pub", topic, 0.3, "x", env(backend, "/missing", "Enforce"))->wait();
      EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
      EXPECT_NE(r.err.find("Enforce"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("enclaves/missing"), std::string::npos) << r.err;
    }
    {
      const Result r = start("pub", topic, 0.3, "x", env(backend, "/missing", "Permissive"))->wait();
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_NE(r.err.find("UNSECURED"), std::string::npos) << r.err;
    }
    {
      auto e = env(backend, "/talker", "Sometimes");
      const Result r = start("pub", topic, 0.3, "x", e)->wait();
      EXPECT_EQ(r.exit_code, 3) << r.err;
      EXPECT_NE(r.err.find("MANTIS_SECURITY_STRATEGY='Sometimes'"), std::string::npos) << r.err;
    }
  }

  // The enclaves /talker and /listener ordered by which begins the DDS
  // Security handshake (the lower adjusted GUID, from the certificate subject).
  std::pair<std::string, std::string> initiator_and_replier() const {
    const int order = ks::begins_handshake(keystore_ / "enclaves/talker/cert.pem",
                                           keystore_ / "enclaves/listener/cert.pem");
    EXPECT_NE(order, 0);
    return order > 0 ? std::pair<std::string, std::string>{"/talker", "/listener"}
                     : std::pair<std::string, std::string>{"/listener", "/talker"};
  }

  // A secured publisher on pub_backend and a secured subscriber on
  // sub_backend; the participant on `initiator_backend` gets the enclave
  // whose identity begins the authentication handshake. Returns the
  // publisher's and the subscriber's results.
  std::pair<Result, Result> cross_vendor(const std::string& pub_backend, const std::string& sub_backend,
                                         const std::string& initiator_backend, double seconds = 6.0) {
    const auto [first, second] = initiator_and_replier();
    const std::string pub_enclave = pub_backend == initiator_backend ? first : second;
    const std::string sub_enclave = pub_backend == initiator_backend ? second : first;
    const std::string topic = test::unique_topic("cross_" + pub_backend + "_" + initiator_backend);
    const std::string m = marker("X" + pub_backend + initiator_backend);
    auto sub = start("sub", topic, seconds, m, env(sub_backend, sub_enclave));
    auto pub = start("pub", topic, seconds, m, env(pub_backend, pub_enclave));
    const Result rs = sub->wait(), rp = pub->wait();
    EXPECT_EQ(rp.exit_code, 0) << rp.err;
    EXPECT_EQ(rs.exit_code, 0) << rs.err;
    return {rp, rs};
  }

  static inline fs::path root_;
  static inline fs::path keystore_;
  int counter_ = 0;
};

TEST_F(SecurityTest, KeystoreLayoutAndSignatures) {
  for (const char* f : {"public/ca.cert.pem", "public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
                        "private/ca.key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
                        "enclaves/governance.xml", "enclaves/governance.p7s"}) {
    EXPECT_TRUE(fs::exists(keystore_ / f)) << f;
  }
  for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.p7s",
                        "permissions.p7s", "permissions.xml"}) {
    EXPECT_TRUE(fs::exists(keystore_ / "enclaves/talker" / f)) << f;
  }
  const std::string perms = slurp(keystore_ / "enclaves/restricted/permissions.xml");
  EXPECT_NE(perms.find("<subject_name>CN=/restricted</subject_name>"), std::string::npos);
  EXPECT_NE(perms.find("<topic>rt/mantis_rmw_test/" + std::to_string(getpid()) + "/allowed</topic>"),
            std::string::npos);
  EXPECT_EQ(perms.find("<topic>*</topic>"), std::string::npos);
  // The signed copy carries the document as its text/plain part.
  const std::string p7s = slurp(keystore_ / "enclaves/restricted/permissions.p7s");
  EXPECT_NE(p7s.find("multipart/signed"), std::string::npos);
  EXPECT_NE(p7s.find("CN=/restricted"), std::string::npos);
  EXPECT_THROW(ks::create_enclave(keystore_, "/talker"), std::runtime_error);
  EXPECT_THROW(ks::create_enclave(keystore_, "relative"), std::invalid_argument);
}

// The adjusted GUID head (first bit set, 47 bits of the subject's SHA-256)
// orders two identities; the same subject leaves the order open.
TEST_F(SecurityTest, HandshakeOrderFromCertificates) {
  const fs::path talker = keystore_ / "enclaves/talker/cert.pem";
  const fs::path listener = keystore_ / "enclaves/listener/cert.pem";
  const auto a = ks::adjusted_guid_head(talker), b = ks::adjusted_guid_head(listener);
  EXPECT_EQ(a[0] & 0x80, 0x80);
  EXPECT_EQ(b[0] & 0x80, 0x80);
  EXPECT_NE(a, b);
  EXPECT_EQ(ks::begins_handshake(talker, listener), a < b ? 1 : -1);
  EXPECT_EQ(ks::begins_handshake(listener, talker), -ks::begins_handshake(talker, listener));
  EXPECT_EQ(ks::begins_handshake(talker, talker), 0);
  // The identity of another keystore with the same subject: same head.
  EXPECT_EQ(ks::adjusted_guid_head(keystore_ / "enclaves/foreign/cert.pem"),
            ks::adjusted_guid_head(root_ / "other/enclaves/foreign/cert.pem"));
  EXPECT_THROW(ks::adjusted_guid_head(keystore_ / "enclaves/talker/permissions.xml"), std::runtime_error);
}

TEST_F(SecurityTest, PolicyParsing) {
  const std::string policy =
      "<policy version=\"0.2.0\"><enclaves><enclave path=\"/a\"><profiles><profile ns=\"/ns\" node=\"x\">"
      "<topics publish=\"ALLOW\"><topic>t</topic><topic>/abs</topic></topics>"
      "<topics subscribe=\"DENY\"><topic>secret</topic></topics>"
      "<services reply=\"ALLOW\"><service>srv</service></services>"
      "</profile></profiles></enclave></enclaves></policy>";
  const ks::TopicGrants g = ks::topic_grants_from_policy(policy, "/a", "p.xml");
  EXPECT_EQ(g.publish, (std::vector<std::string>{"rt/ns/t", "rt/abs", "rr/ns/srvReply", "ros_discovery_info"}));
  EXPECT_EQ(g.subscribe, (std::vector<std::string>{"rq/ns/srvRequest", "ros_discovery_info"}));
  EXPECT_EQ(g.deny_subscribe, (std::vector<std::string>{"rt/ns/secret"}));
  try {
    ks::topic_grants_from_policy(policy, "/b", "p.xml");
    FAIL() << "no error for a missing enclave";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/b"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/a"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ks::topic_grants_from_policy("<policy><enclaves>", "/a", "p.xml"), std::invalid_argument);
}

// Variable parsing in this process (setenv before any participant exists).
TEST_F(SecurityTest, EnvironmentParsing) {
  setenv("ROS_STATIC_PEERS", "10.1.2.3; host-b ,10.1.2.4", 1);
  EXPECT_EQ(static_peers_from_environment(), (std::vector<std::string>{"10.1.2.3", "host-b", "10.1.2.4"}));
  setenv("MANTIS_DDS_PEERS", "10.9.9.9", 1);  // MANTIS_ wins over ROS_
  EXPECT_EQ(static_peers_from_environment(), (std::vector<std::string>{"10.9.9.9"}));
  setenv("MANTIS_DDS_PEERS", "10.0.0.1;<bad>", 1);
  EXPECT_THROW(static_peers_from_environment(), std::invalid_argument);
  unsetenv("MANTIS_DDS_PEERS");
  unsetenv("ROS_STATIC_PEERS");

  setenv("ROS_SECURITY_ENABLE", "true", 1);
  setenv("ROS_SECURITY_KEYSTORE", keystore_.c_str(), 1);
  setenv("MANTIS_SECURITY_STRATEGY", "Enforce", 1);
  SecuritySettings st = SecuritySettings::from_environment();
  EXPECT_TRUE(st.enabled);
  EXPECT_EQ(st.strategy, SecurityStrategy::enforce);
  EXPECT_EQ(st.keystore, keystore_.string());
  // The participant's own enclave picks the directory; the override wins.
  std::optional<SecurityFiles> f = resolve_security(st, "/talker");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->certificate, (keystore_ / "enclaves/talker/cert.pem").string());
  st.enclave_override = "/listener";
  f = resolve_security(st, "/talker");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->enclave, "/listener");
  // Enforce: the default enclave "/" has no certificate -> error naming the file.
  st.enclave_override.clear();
  try {
    resolve_security(st, "/");
    FAIL() << "no error for the enclave '/' without certificate";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cert.pem"), std::string::npos) << e.what();
  }
  st.strategy = SecurityStrategy::permissive;
  EXPECT_FALSE(resolve_security(st, "/").has_value());
  st.enabled = false;
  EXPECT_FALSE(resolve_security(st, "/talker").has_value());
  for (const char* v : {"ROS_SECURITY_ENABLE", "ROS_SECURITY_KEYSTORE", "MANTIS_SECURITY_STRATEGY"}) {
    unsetenv(v);
  }
}

#define MANTIS_SECURITY_TESTS(NAME, BACKEND)                                                        \
  TEST_F(SecurityTest, SecuredPairExchangesEncrypted_##NAME) { secured_vs_plain(BACKEND); }       \
  TEST_F(SecurityTest, PermissionsLimitTopics_##NAME) { permissions_limit_topics(BACKEND); }     \
  TEST_F(SecurityTest, BadCertificatesRefused_##NAME) { bad_certificates(BACKEND); }            \
  TEST_F(SecurityTest, EnforceAndPermissive_##NAME) { strategies(BACKEND); }

MANTIS_SECURITY_TESTS(Cyclone, "cyclonedds")
#ifdef MANTIS_RMW_TEST_FASTDDS
MANTIS_SECURITY_TESTS(FastDds, "fastdds")

// Secured Cyclone and secured Fast DDS interoperate in both data directions
// when the Cyclone participant begins the authentication handshake (it offers
// ECDH+prime256v1-CEUM, which Fast DDS 2.9 accepts).
TEST_F(SecurityTest, CrossVendorCycloneToFastDds) {
  const auto [pub, sub] = cross_vendor("cyclonedds", "fastdds", "cyclonedds");
  EXPECT_GT(sub.received(), 50) << sub.out << sub.err << pub.err;
}
TEST_F(SecurityTest, CrossVendorFastDdsToCyclone) {
  const auto [pub, sub] = cross_vendor("fastdds", "cyclonedds", "cyclonedds");
  EXPECT_GT(sub.received(), 50) << sub.out << sub.err << pub.err;
}

// Known limit of Debian's Fast DDS 2.9.1 with Cyclone DDS 0.10.2: a Fast DDS
// participant that begins the handshake offers only DH+MODP-2048-256 and sends
// its public key (c.dh1) as 256 raw big-endian bytes, while Cyclone parses
// that key as a DER ASN.1 INTEGER and drops the request. Authentication never
// completes and no data flows. This test pins the cause; when it fails, the
// libraries interoperate and SECURITY.md's "Known limits" must change.
TEST_F(SecurityTest, CrossVendorFastDdsInitiatedHandshakeFailsInCyclone) {
  const auto [pub, sub] = cross_vendor("cyclonedds", "fastdds", "fastdds", 3.0);
  EXPECT_EQ(sub.received(), 0) << sub.out;
  EXPECT_NE(pub.err.find("Failed to convert octet sequence to ASN1 integer"), std::string::npos) << pub.err;
}
#endif

}  // namespace
}  // namespace mantis::rmw
