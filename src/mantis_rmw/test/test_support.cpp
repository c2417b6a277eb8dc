#include "test_support.hpp"

#include <unistd.h>

#include <cstdlib>
#include <thread>

namespace mantis::rmw::test {

std::uint32_t test_domain_id() {
  if (const char* v = std::getenv("MANTIS_RMW_TEST_DOMAIN")) {
    return static_cast<std::uint32_t>(std::strtoul(v, nullptr, 10));
  }
  return 1 + static_cast<std::uint32_t>(getpid()) % 200;
}

std::string unique_topic(const std::string& name) {
  return "rt/mantis_rmw_test/" + std::to_string(getpid()) + "/" + name;
}

std::vector<std::uint8_t> make_payload(std::size_t size, std::uint64_t seed) {
  std::vector<std::uint8_t> p(size);
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + 1;
  for (std::size_t i = 4; i < size; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    p[i] = static_cast<std::uint8_t>(x);
  }
  const std::uint8_t header[4] = {0x00, 0x01, 0x00, 0x00};
  for (std::size_t i = 0; i < 4 && i < size; ++i) {
    p[i] = header[i];
  }
  return p;
}

std::vector<std::uint8_t> as_transmitted(std::vector<std::uint8_t> payload) {
  const std::size_t pad = (4 - payload.size() % 4) % 4;
  if (pad != 0 && payload.size() >= 4) {
    payload[3] = static_cast<std::uint8_t>((payload[3] & 0xfc) | pad);
    payload.resize(payload.size() + pad, 0);
  }
  return payload;
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace mantis::rmw::test
