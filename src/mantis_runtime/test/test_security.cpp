// DDS Security through the runtime: `--ros-args --enclave` selects the
// participant's enclave in a keystore made by mantis_rmw's keystore library,
// with MANTIS_SECURITY_* set as a user would (Enforce). A talker process
// (mantis_runtime_test_peer) and a listener context in this process exchange
// data secured; nothing from an unsecured talker process reaches the
// listener. (Cyclone DDS cannot mix secured and unsecured participants in
// one process, so the unsecured one is another process.) Runs on the
// middleware in MANTIS_RMW_IMPLEMENTATION (ctest runs it on both).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "mantis_rmw/keystore.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_runtime/mantis.hpp"
#include "std_msgs/msg/string.hpp"
#include "test_support.hpp"

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr const char* kTalkerEnclave = "/mantis_test/talker";
constexpr const char* kListenerEnclave = "/mantis_test/listener";

class SecuredPeer {
 public:
  /// `secured` false: the child runs with MANTIS_SECURITY_ENABLE unset.
  SecuredPeer(const std::string& ns, const std::string& name, const std::string& enclave, bool secured = true) {
    pid_ = ::fork();
    if (pid_ == 0) {
      if (!secured) ::unsetenv("MANTIS_SECURITY_ENABLE");
      ::execl(MANTIS_RUNTIME_TEST_PEER, MANTIS_RUNTIME_TEST_PEER, ns.c_str(), name.c_str(), "--ros-args",
              "--enclave", enclave.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~SecuredPeer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  SecuredPeer(const SecuredPeer&) = delete;
  SecuredPeer& operator=(const SecuredPeer&) = delete;

 private:
  pid_t pid_ = -1;
};

class RuntimeSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    keystore_ = fs::path(MANTIS_TEST_BINARY_DIR) / ("runtime_security_keystore_" + std::to_string(::getpid()));
    fs::remove_all(keystore_);
    mantis::rmw::keystore::create_keystore(keystore_);
    mantis::rmw::keystore::create_enclave(keystore_, kTalkerEnclave);
    mantis::rmw::keystore::create_enclave(keystore_, kListenerEnclave);
  }
  static void TearDownTestSuite() { fs::remove_all(keystore_); }

  void SetUp() override {
    (void)mantis::test::test_domain();  // ROS_DOMAIN_ID / ROS_LOCALHOST_ONLY for this process
    ::setenv("MANTIS_SECURITY_ENABLE", "true", 1);
    ::setenv("MANTIS_SECURITY_KEYSTORE", keystore_.c_str(), 1);
    ::setenv("MANTIS_SECURITY_STRATEGY", "Enforce", 1);
    ::unsetenv("MANTIS_SECURITY_ENCLAVE_OVERRIDE");
    ns_ = "/" + mantis::test::unique("secured");
  }
  void TearDown() override {
    for (const char* v : {"MANTIS_SECURITY_ENABLE", "MANTIS_SECURITY_KEYSTORE", "MANTIS_SECURITY_STRATEGY",
                          "MANTIS_SECURITY_ENCLAVE_OVERRIDE"}) {
      ::unsetenv(v);
    }
  }

  static std::shared_ptr<mantis::Context> make_context(const std::string& enclave) {
    return mantis::Context::make({"test_security", "--ros-args", "--enclave", enclave});
  }

  static fs::path keystore_;
  std::string ns_;
};

fs::path RuntimeSecurity::keystore_;

bool spin_until(mantis::Executor& exec, const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    exec.spin_once(10ms);
  }
  return true;
}

}  // namespace

TEST_F(RuntimeSecurity, EnclaveArgumentSecuresTalkerAndListener) {
  auto ctx = make_context(kListenerEnclave);
  EXPECT_EQ(ctx->enclave(), kListenerEnclave);
  auto node = std::make_shared<mantis::Node>("listener", mantis::NodeOptions().context(ctx));
  mantis::SingleThreadedExecutor exec(ctx);
  exec.add_node(node);
  std::vector<std::string> got;
  auto sub = node->create_subscription<std_msgs::msg::String>(
      ns_ + "/chatter", 10, [&](const std_msgs::msg::String& m) { got.push_back(m.data); });

  // The same talker without security, in its own namespace.
  const std::string plain_ns = ns_ + "_plain";
  int plain_got = 0;
  auto plain_sub = node->create_subscription<std_msgs::msg::String>(
      plain_ns + "/chatter", 10, [&](const std_msgs::msg::String&) { ++plain_got; });

  SecuredPeer talker(ns_, "talker", kTalkerEnclave);
  SecuredPeer plain_talker(plain_ns, "plain_talker", kTalkerEnclave, false);
  ASSERT_TRUE(spin_until(exec, [&] { return got.size() >= 3; }, 20s))
      << "no data from the secured talker process (enclave " << kTalkerEnclave << ")";
  EXPECT_EQ(got.front().rfind("tick ", 0), 0u);

  // The talker's participant announces its enclave in its USER_DATA.
  bool talker_seen = false;
  for (const auto& ev : ctx->participant().graph_snapshot()) {
    if (ev.kind == mantis::rmw::EntityKind::participant && !ev.own &&
        ev.user_data == std::string("enclave=") + kTalkerEnclave + ";") {
      talker_seen = true;
    }
  }
  EXPECT_TRUE(talker_seen);

  // Both talkers publish every 20 ms; the unsecured one is refused by the
  // governance (unauthenticated participants not allowed).
  const std::size_t before = got.size();
  const auto end = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < end) exec.spin_once(10ms);
  EXPECT_GT(got.size(), before + 10);
  EXPECT_EQ(plain_got, 0);
  EXPECT_EQ(plain_sub->get_publisher_count(), 0u);
}

TEST_F(RuntimeSecurity, EnclaveMissingFromKeystoreIsRefusedUnderEnforce) {
  try {
    auto ctx = make_context("/mantis_test/nobody");
    FAIL() << "a context with an enclave absent from the keystore was created under Enforce";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/mantis_test/nobody"), std::string::npos) << e.what();
  }
}

TEST_F(RuntimeSecurity, EnclaveOverrideWinsOverTheArgument) {
  ::setenv("MANTIS_SECURITY_ENCLAVE_OVERRIDE", kListenerEnclave, 1);
  // The argument's enclave has no keystore entry; the override's has.
  auto ctx = make_context("/mantis_test/nobody");
  EXPECT_EQ(ctx->enclave(), "/mantis_test/nobody");
}

TEST(RuntimeEnclaveArgument, ParsedAndValidated) {
  const auto args = mantis::parse_ros_arguments({"prog", "--ros-args", "-e", "/robot/arm"});
  ASSERT_TRUE(args.enclave.has_value());
  EXPECT_EQ(*args.enclave, "/robot/arm");
  EXPECT_FALSE(mantis::parse_ros_arguments({"prog"}).enclave.has_value());
  EXPECT_THROW(mantis::parse_ros_arguments({"prog", "--ros-args", "--enclave", "relative"}), std::invalid_argument);
  EXPECT_THROW(mantis::parse_ros_arguments({"prog", "--ros-args", "--enclave"}), std::invalid_argument);
}
