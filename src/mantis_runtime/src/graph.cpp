#include "mantis_runtime/graph.hpp"

#include <algorithm>
#include <set>

#include "endpoint_user_data.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "mantis_runtime/names.hpp"
#include "rmw_dds_common/msg/participant_entities_info.hpp"

namespace mantis::detail {
namespace {

constexpr const char* kDiscoveryTopic = "ros_discovery_info";
constexpr const char* kUnknownName = "_NODE_NAME_UNKNOWN_";
constexpr const char* kUnknownNamespace = "_NODE_NAMESPACE_UNKNOWN_";

rmw_dds_common::msg::Gid to_msg(const rmw::Gid& g) {
  rmw_dds_common::msg::Gid m;
  m.data = g.data;
  return m;
}
rmw::Gid from_msg(const rmw_dds_common::msg::Gid& m) {
  rmw::Gid g;
  g.data = m.data;
  return g;
}

bool strip_suffix(std::string& s, std::string_view suffix) {
  if (s.size() < suffix.size() || s.compare(s.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return false;
  }
  s.resize(s.size() - suffix.size());
  return true;
}

// DDS topic -> ROS name; empty when not a ROS topic of that kind.
std::string ros_name_of(const std::string& dds_topic, bool services) {
  if (!services) {
    if (dds_topic.rfind("rt/", 0) != 0) return {};
    return dds_topic.substr(2);
  }
  std::string s;
  if (dds_topic.rfind("rq/", 0) == 0) {
    s = dds_topic.substr(2);
    if (!strip_suffix(s, "Request")) return {};
  } else if (dds_topic.rfind("rr/", 0) == 0) {
    s = dds_topic.substr(2);
    if (!strip_suffix(s, "Reply")) return {};
  }
  return s;
}

std::string ros_type_of(const std::string& dds_type, bool services) {
  std::string t = dds_type_to_ros(dds_type);
  if (t.empty()) return dds_type;
  if (services && !strip_suffix(t, "_Request")) strip_suffix(t, "_Response");
  return t;
}

}  // namespace

GraphCache::GraphCache(rmw::Participant& participant) : participant_(participant) {}

GraphCache::~GraphCache() { stop(); }

void GraphCache::start() {
  const auto& type = mantis_interfaces::type_info<rmw_dds_common::msg::ParticipantEntitiesInfo>();
  rmw::QosProfile wq;
  wq.reliability = rmw::Reliability::reliable;
  wq.durability = rmw::Durability::transient_local;
  wq.history = rmw::History::keep_last;
  wq.depth = 1;
  rmw::QosProfile rq = wq;
  rq.history = rmw::History::keep_all;
  rmw::WriterOptions wo;
  wo.user_data = endpoint_user_data(type.ros_name, {});
  writer_ = participant_.create_writer(kDiscoveryTopic, std::string(type.dds_name), wq, wo);
  rmw::ReaderOptions ro;
  ro.user_data = wo.user_data;
  ro.ignore_local = true;
  reader_ = participant_.create_reader(kDiscoveryTopic, std::string(type.dds_name), rq, ro);
  reader_->set_on_data_available([this] { on_discovery_data(); });
  on_discovery_data();
  participant_.set_graph_listener([this](const rmw::GraphEvent& e) { on_graph_event(e); });
  {
    std::lock_guard lock(mutex_);
    publish_locked();
  }
  flush();
}

void GraphCache::stop() {
  if (!reader_) return;
  participant_.set_graph_listener(nullptr);
  reader_->set_on_data_available(nullptr);
  std::lock_guard publish_lock(publish_mutex_);
  std::lock_guard lock(mutex_);
  reader_.reset();
  writer_.reset();
}

void GraphCache::bump_locked() {
  ++version_;
  cv_.notify_all();
}

void GraphCache::publish_locked() {
  if (!writer_) return;
  pending_publish_ = true;
  bump_locked();
}

void GraphCache::flush() {
  // Writing may deliver synchronously to readers of other participants in this
  // process (whose callbacks take their own cache's mutex), so mutex_ is not held
  // while writing; publish_mutex_ keeps the snapshots in order.
  std::lock_guard publish_lock(publish_mutex_);
  std::vector<std::uint8_t> bytes;
  {
    std::lock_guard lock(mutex_);
    if (!pending_publish_ || !writer_) return;
    pending_publish_ = false;
    if (!build_locked(bytes)) return;
  }
  // A failure (e.g. a blocked reliable writer) is repaired by the next change.
  (void)writer_->write(bytes.data(), bytes.size());
}

bool GraphCache::build_locked(std::vector<std::uint8_t>& bytes) {
  rmw_dds_common::msg::ParticipantEntitiesInfo msg;
  msg.gid = to_msg(participant_.gid());
  for (const auto& [id, n] : own_nodes_) {
    rmw_dds_common::msg::NodeEntitiesInfo info;
    info.node_namespace = n.ns;
    info.node_name = n.name;
    for (const auto& g : n.readers) info.reader_gid_seq.push_back(to_msg(g));
    for (const auto& g : n.writers) info.writer_gid_seq.push_back(to_msg(g));
    msg.node_entities_info_seq.push_back(std::move(info));
  }
  return mantis_interfaces::serialize(msg, bytes).ok();
}

void GraphCache::on_discovery_data() {
  rmw::SerializedSample s;
  while (reader_ && reader_->take(s)) {
    rmw_dds_common::msg::ParticipantEntitiesInfo msg;
    if (!mantis_interfaces::deserialize(s.data.data(), s.data.size(), msg).ok()) continue;
    std::vector<RemoteNode> nodes;
    for (const auto& n : msg.node_entities_info_seq) {
      RemoteNode r;
      r.ns = n.node_namespace;
      r.name = n.node_name;
      for (const auto& g : n.reader_gid_seq) r.readers.push_back(from_msg(g));
      for (const auto& g : n.writer_gid_seq) r.writers.push_back(from_msg(g));
      nodes.push_back(std::move(r));
    }
    std::lock_guard lock(mutex_);
    remote_[from_msg(msg.gid)] = std::move(nodes);
    bump_locked();
  }
}

void GraphCache::on_graph_event(const rmw::GraphEvent& e) {
  std::lock_guard lock(mutex_);
  if (e.kind == rmw::EntityKind::participant) {
    if (!e.alive) remote_.erase(e.gid);
  } else if (e.alive) {
    endpoints_[e.gid] = e;
  } else {
    endpoints_.erase(e.gid);
  }
  bump_locked();
}

std::uint64_t GraphCache::add_node(const std::string& ns, const std::string& name) {
  std::uint64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_node_id_++;
    own_nodes_[id] = NodeEntry{ns, name, {}, {}};
    publish_locked();
  }
  flush();
  return id;
}

void GraphCache::remove_node(std::uint64_t id) {
  {
    std::lock_guard lock(mutex_);
    own_nodes_.erase(id);
    publish_locked();
  }
  flush();
}

void GraphCache::add_endpoint(std::uint64_t node_id, const rmw::Gid& gid, bool is_writer) {
  {
    std::lock_guard lock(mutex_);
    auto it = own_nodes_.find(node_id);
    if (it == own_nodes_.end()) return;
    (is_writer ? it->second.writers : it->second.readers).push_back(gid);
    publish_locked();
  }
  flush();
}

void GraphCache::remove_endpoint(std::uint64_t node_id, const rmw::Gid& gid) {
  {
    std::lock_guard lock(mutex_);
    auto it = own_nodes_.find(node_id);
    if (it == own_nodes_.end()) return;
    std::erase(it->second.writers, gid);
    std::erase(it->second.readers, gid);
    publish_locked();
  }
  flush();
}

bool GraphCache::node_of(const rmw::Gid& gid, std::string& ns, std::string& name) const {
  auto match = [&](const auto& n) {
    if (std::find(n.readers.begin(), n.readers.end(), gid) != n.readers.end() ||
        std::find(n.writers.begin(), n.writers.end(), gid) != n.writers.end()) {
      ns = n.ns;
      name = n.name;
      return true;
    }
    return false;
  };
  for (const auto& [id, n] : own_nodes_) {
    if (match(n)) return true;
  }
  if (auto it = remote_.find(gid.participant()); it != remote_.end()) {
    for (const auto& n : it->second) {
      if (match(n)) return true;
    }
  }
  return false;
}

std::vector<std::pair<std::string, std::string>> GraphCache::node_names_and_namespaces() const {
  std::lock_guard lock(mutex_);
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [id, n] : own_nodes_) out.emplace_back(n.ns, n.name);
  for (const auto& [gid, nodes] : remote_) {
    for (const auto& n : nodes) out.emplace_back(n.ns, n.name);
  }
  return out;
}

std::map<std::string, std::vector<std::string>> GraphCache::names_and_types(bool services) const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::set<std::string>> acc;
  for (const auto& [gid, e] : endpoints_) {
    const std::string name = ros_name_of(e.topic, services);
    if (name.empty()) continue;
    acc[name].insert(ros_type_of(e.type, services));
  }
  std::map<std::string, std::vector<std::string>> out;
  for (auto& [k, v] : acc) out[k] = std::vector<std::string>(v.begin(), v.end());
  return out;
}

std::map<std::string, std::vector<std::string>> GraphCache::node_names_and_types(
    const std::string& ns, const std::string& name, bool writers, bool services) const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::set<std::string>> acc;
  for (const auto& [gid, e] : endpoints_) {
    if ((e.kind == rmw::EntityKind::writer) != writers && !services) continue;
    std::string n_ns, n_name;
    if (!node_of(gid, n_ns, n_name) || n_ns != ns || n_name != name) continue;
    const std::string topic = ros_name_of(e.topic, services);
    if (topic.empty()) continue;
    acc[topic].insert(ros_type_of(e.type, services));
  }
  std::map<std::string, std::vector<std::string>> out;
  for (auto& [k, v] : acc) out[k] = std::vector<std::string>(v.begin(), v.end());
  return out;
}

std::vector<TopicEndpointInfo> GraphCache::endpoints(const std::string& dds_topic, bool writers) const {
  std::lock_guard lock(mutex_);
  std::vector<TopicEndpointInfo> out;
  for (const auto& [gid, e] : endpoints_) {
    if (e.topic != dds_topic) continue;
    if ((e.kind == rmw::EntityKind::writer) != writers) continue;
    TopicEndpointInfo info;
    if (!node_of(gid, info.node_namespace, info.node_name)) {
      info.node_name = kUnknownName;
      info.node_namespace = kUnknownNamespace;
    }
    info.topic_type = ros_type_of(e.type, false);
    info.endpoint_type = writers ? EndpointType::publisher : EndpointType::subscription;
    info.gid = gid;
    info.qos = e.qos;
    out.push_back(std::move(info));
  }
  return out;
}

std::size_t GraphCache::count(const std::string& dds_topic, bool writers) const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const auto& [gid, e] : endpoints_) {
    if (e.topic == dds_topic && (e.kind == rmw::EntityKind::writer) == writers) ++n;
  }
  return n;
}

std::uint64_t GraphCache::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

std::uint64_t GraphCache::wait_for_change(std::uint64_t seen, std::chrono::nanoseconds timeout) const {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return version_ > seen; });
  return version_;
}

}  // namespace mantis::detail
