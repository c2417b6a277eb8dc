#include "test_support.hpp"

#include <unistd.h>

#include <cstdlib>

namespace mantis::test {
namespace {
struct EnvSetup {
  unsigned domain;
  EnvSetup() {
    if (const char* d = std::getenv("MANTIS_RUNTIME_TEST_DOMAIN"); d != nullptr && *d != '\0') {
      domain = static_cast<unsigned>(std::atoi(d));
    } else {
      domain = 1 + static_cast<unsigned>(::getpid()) % 200;
    }
    ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  }
};
EnvSetup& env() {
  static EnvSetup e;
  return e;
}
// Runs before main (and before any Context is made).
[[maybe_unused]] const EnvSetup& g_env = env();
}  // namespace

unsigned test_domain() { return env().domain; }

std::string unique(const std::string& base) {
  return base + "_" + std::to_string(::getpid());
}

bool eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace mantis::test
