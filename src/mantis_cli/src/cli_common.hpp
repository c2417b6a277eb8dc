// Copyright 2026 Mantis developers. Apache-2.0.
// Shared pieces of the introspection verbs (topic, node, param, service): a hidden CLI
// node, graph settling, YAML -> DynamicValue, and a client that knows its service by name.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/registry.hpp"
#include "mantis_runtime/mantis.hpp"

namespace mantis_cli
{

/// The process's context and one node without parameter services, parameter events or rosout,
/// named "mantis_cli_<verb>_<pid>".
struct CliNode
{
  std::shared_ptr<mantis::Context> context;
  std::shared_ptr<mantis::Node> node;
};
CliNode make_cli_node(const char * argv0, const std::string & verb);

/// Waits up to `spin_time` seconds for discovery: returns early once `ready()` holds and the
/// graph has not changed for 300 ms (a null `ready` waits for that quiet period only).
void settle_graph(
  const mantis::Node & node, double spin_time, const std::function<bool()> & ready = nullptr);

/// A YAML document as a DynamicValue: maps become structs, sequences arrays, scalars strings
/// (encode_dynamic parses them per field type). Throws std::invalid_argument naming `what`
/// for malformed YAML.
mantis_interfaces::DynamicValue yaml_to_dynamic(const std::string & text, const std::string & what);

/// "best_effort" -> Reliability etc.; throws std::invalid_argument naming the option.
mantis::Reliability parse_reliability(const std::string & s);
mantis::Durability parse_durability(const std::string & s);

/// Fully qualified node name from "name" or "/ns/name".
std::string node_fqn(const std::string & name);

/// A service client of a type known only by name: requests and replies are dynamic values.
class DynamicClient : public mantis::ClientBase
{
public:
  DynamicClient(
    const std::shared_ptr<mantis::Node> & node, const std::string & service,
    const mantis_interfaces::ServiceInfo & info);
  /// Encodes the request (std::invalid_argument naming the field on a bad value) and sends it.
  std::shared_future<mantis_interfaces::DynamicValue> send_request(
    const mantis_interfaces::DynamicValue & request);

protected:
  void handle_reply(std::int64_t sequence, const std::uint8_t * data, std::size_t size) override;

private:
  const mantis_interfaces::ServiceInfo & service_info_;
  std::mutex pending_mutex_;
  std::map<std::int64_t, std::promise<mantis_interfaces::DynamicValue>> pending_;
};

/// Calls a typed service once: waits for it (timeout), spins until the reply. Throws
/// std::runtime_error naming the service when it is absent or does not answer.
template<class S>
typename S::Response call_service(
  const std::shared_ptr<mantis::Node> & node, const std::string & service,
  const typename S::Request & request, std::chrono::nanoseconds timeout)
{
  auto client = node->create_client<S>(service);
  if (!client->wait_for_service(timeout)) {
    throw std::runtime_error("service " + service + " is not available (waited " +
            std::to_string(std::chrono::duration<double>(timeout).count()) + " s)");
  }
  auto future = client->async_send_request(request);
  mantis::SingleThreadedExecutor executor;
  executor.add_node(node);
  if (executor.spin_until_future_complete(future, timeout) != mantis::FutureReturnCode::SUCCESS) {
    throw std::runtime_error("service " + service + " did not answer in time");
  }
  executor.remove_node(node);
  return *future.get();
}

}  // namespace mantis_cli
