// The ROS graph as this process sees it: DDS discovery (readers, writers,
// participants) combined with every participant's ros_discovery_info (which
// node owns which endpoint), reported with ROS names and types.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "mantis_rmw/middleware.hpp"

namespace mantis {

enum class EndpointType { publisher, subscription };

struct TopicEndpointInfo {
  std::string node_name;       ///< "_NODE_NAME_UNKNOWN_" when no ros_discovery_info names it
  std::string node_namespace;  ///< "_NODE_NAMESPACE_UNKNOWN_" likewise
  std::string topic_type;      ///< ROS form, "sensor_msgs/msg/Image"
  EndpointType endpoint_type = EndpointType::publisher;
  rmw::Gid gid;
  rmw::QosProfile qos;
};

namespace detail {

/// Per-Context graph cache and the ros_discovery_info publisher. Thread-safe.
class GraphCache {
 public:
  explicit GraphCache(rmw::Participant& participant);
  ~GraphCache();

  /// Creates the ros_discovery_info writer/reader and installs the graph listener.
  void start();
  /// Removes the listener and the discovery endpoints.
  void stop();

  /// This process's nodes; every change republishes ros_discovery_info.
  std::uint64_t add_node(const std::string& ns, const std::string& name);
  void remove_node(std::uint64_t id);
  void add_endpoint(std::uint64_t node_id, const rmw::Gid& gid, bool is_writer);
  void remove_endpoint(std::uint64_t node_id, const rmw::Gid& gid);

  /// (namespace, name) of every node in the domain, this process's included.
  std::vector<std::pair<std::string, std::string>> node_names_and_namespaces() const;
  /// ROS topic name -> ROS types, from DDS topics "rt/..." (services=false) or
  /// "rq/...Request" / "rr/...Reply" (services=true). Other DDS topics are hidden.
  std::map<std::string, std::vector<std::string>> names_and_types(bool services) const;
  /// Endpoints of one DDS topic.
  std::vector<TopicEndpointInfo> endpoints(const std::string& dds_topic, bool writers) const;
  std::size_t count(const std::string& dds_topic, bool writers) const;
  /// Topics (ROS names) that the node (ns, name) publishes or subscribes, with types.
  std::map<std::string, std::vector<std::string>> node_names_and_types(
      const std::string& ns, const std::string& name, bool writers, bool services) const;

  /// Increases on every graph change.
  std::uint64_t version() const;
  /// Waits until version() > `seen` or `timeout`; returns the new version.
  std::uint64_t wait_for_change(std::uint64_t seen, std::chrono::nanoseconds timeout) const;

 private:
  struct NodeEntry {
    std::string ns, name;
    std::vector<rmw::Gid> readers, writers;
  };
  struct RemoteNode {
    std::string ns, name;
    std::vector<rmw::Gid> readers, writers;
  };
  /// Marks the discovery info as changed; flush() (without mutex_) writes it.
  void publish_locked();
  void flush();
  bool build_locked(std::vector<std::uint8_t>& bytes);
  void on_graph_event(const rmw::GraphEvent& e);
  void on_discovery_data();
  void bump_locked();
  bool node_of(const rmw::Gid& gid, std::string& ns, std::string& name) const;

  rmw::Participant& participant_;
  std::unique_ptr<rmw::Writer> writer_;
  std::unique_ptr<rmw::Reader> reader_;
  std::mutex publish_mutex_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  bool pending_publish_ = false;
  std::uint64_t version_ = 0;
  std::uint64_t next_node_id_ = 1;
  std::map<std::uint64_t, NodeEntry> own_nodes_;
  std::unordered_map<rmw::Gid, std::vector<RemoteNode>> remote_;   // by participant gid
  std::unordered_map<rmw::Gid, rmw::GraphEvent> endpoints_;        // by endpoint gid
};

}  // namespace detail
}  // namespace mantis
