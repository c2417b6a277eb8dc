// Shared by the runtime tests: a per-process ROS domain (from the pid) on
// loopback, so parallel test runs never talk to each other.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <thread>

namespace mantis::test {

/// The domain chosen for this process (also exported as ROS_DOMAIN_ID so
/// child processes join it).
unsigned test_domain();
/// A topic name unique to this process.
std::string unique(const std::string& base);
/// Polls `pred` every 5 ms until it holds or `timeout` passes.
bool eventually(const std::function<bool()>& pred,
                std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

}  // namespace mantis::test
