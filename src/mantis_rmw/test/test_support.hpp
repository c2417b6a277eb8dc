// Helpers shared by the mantis_rmw tests and the test peer process.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mantis::rmw::test {

/// A domain id in 1..200 derived from the process id (or MANTIS_RMW_TEST_DOMAIN),
/// so concurrent test runs on one machine rarely share a domain.
std::uint32_t test_domain_id();

/// A topic name unique to this process: "rt/mantis_rmw_test/<pid>/<name>".
std::string unique_topic(const std::string& name);

/// A CDR payload of `size` bytes (>= 4): header 00 01 00 00, then bytes from
/// a seeded xorshift generator.
std::vector<std::uint8_t> make_payload(std::size_t size, std::uint64_t seed);

/// `payload` as a DDS writer sends it: zero-padded to a multiple of 4 with
/// the padding count in the header's option bits (byte 3).
std::vector<std::uint8_t> as_transmitted(std::vector<std::uint8_t> payload);

/// Polls `done` every millisecond until it returns true or `timeout` passes.
bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout);

}  // namespace mantis::rmw::test
