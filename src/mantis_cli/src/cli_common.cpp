// Copyright 2026 Mantis developers. Apache-2.0.
#include "cli_common.hpp"

#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <thread>

#include <yaml-cpp/yaml.h>

namespace mi = mantis_interfaces;

namespace mantis_cli
{

CliNode make_cli_node(const char * argv0, const std::string & verb)
{
  CliNode out;
  const char * args[] = {argv0};
  out.context = mantis::init(1, args);
  mantis::NodeOptions opts;
  opts.context(out.context).start_parameter_services(false).start_parameter_event_publisher(false)
  .enable_rosout(false).use_global_arguments(false);
  out.node = std::make_shared<mantis::Node>(
    "mantis_cli_" + verb + "_" + std::to_string(::getpid()), opts);
  return out;
}

namespace
{
struct GraphSnapshot
{
  std::vector<std::string> nodes;
  std::map<std::string, std::vector<std::string>> topics, services;
  bool operator==(const GraphSnapshot &) const = default;
};
GraphSnapshot snapshot(const mantis::Node & node)
{
  return {node.get_node_names(), node.get_topic_names_and_types(),
    node.get_service_names_and_types()};
}
}  // namespace

void settle_graph(const mantis::Node & node, double spin_time, const std::function<bool()> & ready)
{
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const auto deadline = start + std::chrono::duration_cast<clock::duration>(
    std::chrono::duration<double>(spin_time));
  GraphSnapshot last = snapshot(node);
  auto last_change = start;
  while (clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    GraphSnapshot now = snapshot(node);
    if (!(now == last)) {
      last = std::move(now);
      last_change = clock::now();
    }
    const bool quiet = clock::now() - last_change >= std::chrono::milliseconds(300) &&
      clock::now() - start >= std::chrono::milliseconds(500);
    if (quiet && (!ready || ready())) {return;}
  }
}

namespace
{
mi::DynamicValue convert(const YAML::Node & n)
{
  switch (n.Type()) {
    case YAML::NodeType::Map: {
        auto v = mi::DynamicValue::make_struct();
        for (const auto & kv : n) {
          v.add_member(kv.first.as<std::string>(), convert(kv.second));
        }
        return v;
      }
    case YAML::NodeType::Sequence: {
        auto v = mi::DynamicValue::make_array();
        for (const auto & e : n) {v.push_back(convert(e));}
        return v;
      }
    case YAML::NodeType::Scalar:
      return mi::DynamicValue(n.Scalar());
    default:
      return mi::DynamicValue::make_struct();
  }
}
}  // namespace

mi::DynamicValue yaml_to_dynamic(const std::string & text, const std::string & what)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(what + ": not valid YAML: " + e.what());
  }
  if (root.IsNull()) {return mi::DynamicValue::make_struct();}
  if (!root.IsMap()) {
    throw std::invalid_argument(what + ": expected a YAML map of field names (e.g. \"{data: hi}\")");
  }
  return convert(root);
}

mantis::Reliability parse_reliability(const std::string & s)
{
  if (s == "reliable") {return mantis::Reliability::reliable;}
  if (s == "best_effort") {return mantis::Reliability::best_effort;}
  throw std::invalid_argument("--qos-reliability: expected reliable or best_effort, got '" + s + "'");
}

mantis::Durability parse_durability(const std::string & s)
{
  if (s == "volatile") {return mantis::Durability::volatile_;}
  if (s == "transient_local") {return mantis::Durability::transient_local;}
  throw std::invalid_argument("--qos-durability: expected volatile or transient_local, got '" + s + "'");
}

std::string node_fqn(const std::string & name)
{
  return name.empty() || name[0] != '/' ? "/" + name : name;
}

DynamicClient::DynamicClient(
  const std::shared_ptr<mantis::Node> & node, const std::string & service,
  const mi::ServiceInfo & info)
: ClientBase(node->base(), service, info, mantis::ServicesQoS(),
    node->get_default_callback_group()),
  service_info_(info) {}

std::shared_future<mi::DynamicValue> DynamicClient::send_request(const mi::DynamicValue & request)
{
  std::vector<std::uint8_t> body;
  if (auto st = mi::encode_dynamic(*service_info_.request, request, body); !st.ok()) {
    throw std::invalid_argument("request of " + std::string(service_info_.ros_name) + ": " +
            st.message());
  }
  // The 16-byte request header sits between the encapsulation header and the body; 16 is a
  // multiple of every CDR alignment, so the body's padding stays valid.
  std::vector<std::uint8_t> bytes(body.size() + mantis::detail::kRequestHeaderSize);
  std::memcpy(bytes.data(), body.data(), 4);
  std::memcpy(bytes.data() + 4 + mantis::detail::kRequestHeaderSize, body.data() + 4,
    body.size() - 4);
  std::lock_guard lock(pending_mutex_);
  const std::int64_t seq = send(bytes);
  return pending_[seq].get_future().share();
}

void DynamicClient::handle_reply(std::int64_t sequence, const std::uint8_t * data, std::size_t size)
{
  std::promise<mi::DynamicValue> p;
  {
    std::lock_guard lock(pending_mutex_);
    auto it = pending_.find(sequence);
    if (it == pending_.end()) {return;}
    p = std::move(it->second);
    pending_.erase(it);
  }
  std::vector<std::uint8_t> body(data, data + 4);
  body.insert(body.end(), data + 4 + mantis::detail::kRequestHeaderSize, data + size);
  mi::DynamicValue v;
  if (auto st = mi::decode_dynamic(*service_info_.response, body.data(), body.size(), v); !st.ok()) {
    p.set_exception(std::make_exception_ptr(std::runtime_error(
        "reply of " + name_ + ": " + st.message())));
  } else {
    p.set_value(std::move(v));
  }
}

}  // namespace mantis_cli
