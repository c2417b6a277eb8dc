// Fast DDS 2.9 implementation of the mantis_rmw interface.
//
// Structure mirrors the Cyclone plugin: a ParticipantCore owns the DDS
// participant, one publisher, one subscriber, the registered types and
// topics (Fast DDS allows one Topic object per name and participant, so they
// are shared and reference counted) and the graph state fed by the
// DomainParticipantListener. Writers and readers hold a shared_ptr to the
// core so destruction order does not matter.
//
// Graph: the core records its own participant, writers and readers itself
// (so they are known when create_* returns, whatever Fast DDS's callbacks
// do); discovery callbacks for an already known GUID are ignored. Discovery data carries no history policy (DDS does not propagate
// it); endpoints created by this process are reported with their full QoS
// from a process-wide registry, remote ones with keep_last and depth 0.

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/Time_t.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>

#include "mantis_rmw/detail/endpoint_events.hpp"
#include "mantis_rmw/detail/graph_dispatcher.hpp"
#include "mantis_rmw/discovery.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_rmw/plugin.hpp"
#include "mantis_rmw/security.hpp"
#include "opaque_type.hpp"

namespace mantis::rmw::fastdds {

namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

/// Requested socket buffer size; the kernel caps it at net.core.{r,w}mem_max.
constexpr std::uint32_t kSocketBufferSize = 16u * 1024u * 1024u;

std::string rc_name(const ReturnCode& rc) {
  switch (rc()) {
    case ReturnCode::RETCODE_OK: return "OK";
    case ReturnCode::RETCODE_ERROR: return "ERROR";
    case ReturnCode::RETCODE_UNSUPPORTED: return "UNSUPPORTED";
    case ReturnCode::RETCODE_BAD_PARAMETER: return "BAD_PARAMETER";
    case ReturnCode::RETCODE_PRECONDITION_NOT_MET: return "PRECONDITION_NOT_MET";
    case ReturnCode::RETCODE_OUT_OF_RESOURCES: return "OUT_OF_RESOURCES";
    case ReturnCode::RETCODE_NOT_ENABLED: return "NOT_ENABLED";
    case ReturnCode::RETCODE_IMMUTABLE_POLICY: return "IMMUTABLE_POLICY";
    case ReturnCode::RETCODE_INCONSISTENT_POLICY: return "INCONSISTENT_POLICY";
    case ReturnCode::RETCODE_ALREADY_DELETED: return "ALREADY_DELETED";
    case ReturnCode::RETCODE_TIMEOUT: return "TIMEOUT";
    case ReturnCode::RETCODE_NO_DATA: return "NO_DATA";
    case ReturnCode::RETCODE_ILLEGAL_OPERATION: return "ILLEGAL_OPERATION";
    default: return "code " + std::to_string(rc());
  }
}

Gid to_gid(const rtps::GUID_t& g) {
  Gid gid;
  std::memcpy(gid.data.data(), g.guidPrefix.value, Gid::kPrefixSize);
  std::memcpy(gid.data.data() + Gid::kPrefixSize, g.entityId.value, Gid::kSize - Gid::kPrefixSize);
  return gid;
}

Gid to_gid(const rtps::InstanceHandle_t& h) { return to_gid(rtps::iHandle2GUID(h)); }

Duration_t to_duration(DurationNs ns) {
  if (ns == kInfiniteDuration) {
    return eprosima::fastrtps::c_TimeInfinite;
  }
  return Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000), static_cast<std::uint32_t>(ns % 1'000'000'000));
}

DurationNs from_duration(const Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite || d.seconds == Duration_t::INFINITE_SECONDS) {
    return kInfiniteDuration;
  }
  return static_cast<DurationNs>(d.seconds) * 1'000'000'000 + d.nanosec;
}

std::int64_t time_ns(const rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1'000'000'000 + t.nanosec();
}

const char* policy_name(dds::QosPolicyId_t id) {
  switch (id) {
    case dds::USERDATA_QOS_POLICY_ID: return "user_data";
    case dds::DURABILITY_QOS_POLICY_ID: return "durability";
    case dds::PRESENTATION_QOS_POLICY_ID: return "presentation";
    case dds::DEADLINE_QOS_POLICY_ID: return "deadline";
    case dds::LATENCYBUDGET_QOS_POLICY_ID: return "latency_budget";
    case dds::OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case dds::LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case dds::RELIABILITY_QOS_POLICY_ID: return "reliability";
    case dds::DESTINATIONORDER_QOS_POLICY_ID: return "destination_order";
    case dds::HISTORY_QOS_POLICY_ID: return "history";
    case dds::LIFESPAN_QOS_POLICY_ID: return "lifespan";
    case dds::TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID: return "type_consistency";
    case dds::DATAREPRESENTATION_QOS_POLICY_ID: return "data_representation";
    case dds::PARTITION_QOS_POLICY_ID: return "partition";
    default: return "other";
  }
}

void validate_names(const std::string& topic, const std::string& type, const QosProfile& qos, const char* what) {
  if (topic.empty()) {
    throw std::invalid_argument(std::string(what) + ": DDS topic name is empty");
  }
  if (topic.size() > kMaxTopicNameLength) {
    throw std::invalid_argument(std::string(what) + ": DDS topic name '" + topic.substr(0, 40) + "...' has " +
                                std::to_string(topic.size()) + " characters, the limit is " +
                                std::to_string(kMaxTopicNameLength));
  }
  if (type.empty()) {
    throw std::invalid_argument(std::string(what) + ": DDS type name for topic '" + topic + "' is empty");
  }
  qos.validate();
}

std::string user_data_text(const dds::UserDataQosPolicy& p) {
  const auto& v = p.data_vec();
  return std::string(v.begin(), v.end());
}

std::vector<rtps::octet> user_data_octets(const std::string& s) { return std::vector<rtps::octet>(s.begin(), s.end()); }

dds::LivelinessQosPolicyKind liveliness_kind(Liveliness l) {
  switch (l) {
    case Liveliness::manual_by_participant: return dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS;
    case Liveliness::manual_by_topic: return dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    case Liveliness::automatic: break;
  }
  return dds::AUTOMATIC_LIVELINESS_QOS;
}

// Fills the policies shared by writer and reader QoS objects.
template <typename Q>
void apply_common_qos(Q& dq, const QosProfile& q) {
  dq.reliability().kind = q.reliability == Reliability::reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                 : dds::BEST_EFFORT_RELIABILITY_QOS;
  dq.durability().kind = q.durability == Durability::transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                     : dds::VOLATILE_DURABILITY_QOS;
  if (q.history == History::keep_all) {
    dq.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  } else {
    dq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    dq.history().depth = q.depth;
    // Keyless: one instance; the default per-instance limit (400) would
    // reject deeper histories.
    dq.resource_limits().max_samples_per_instance = q.depth;
    dq.resource_limits().max_samples = q.depth;
  }
  dq.resource_limits().max_instances = 1;
  dq.deadline().period = to_duration(q.deadline);
  dq.liveliness().kind = liveliness_kind(q.liveliness);
  dq.liveliness().lease_duration = to_duration(q.liveliness_lease_duration);
  if (q.liveliness_lease_duration != kInfiniteDuration) {
    // Assert at two thirds of the lease, as the DDS default ratio suggests.
    dq.liveliness().announcement_period = to_duration(q.liveliness_lease_duration / 3 * 2);
  }
  // Samples are variable-size: allocate payloads as needed and reuse them.
  dq.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
}

// XCDR1 (plain CDR), as Cyclone endpoints announce.
void set_xcdr1(dds::DataRepresentationQosPolicy& p) {
  p.m_value.clear();
  p.m_value.push_back(dds::XCDR_DATA_REPRESENTATION);
}

template <typename EndpointQos>
QosProfile qos_from_discovery(const EndpointQos& eq) {
  QosProfile q;
  q.reliability = eq.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS ? Reliability::reliable
                                                                         : Reliability::best_effort;
  q.durability = eq.m_durability.kind == dds::VOLATILE_DURABILITY_QOS ? Durability::volatile_
                                                                      : Durability::transient_local;
  // History is not part of DDS discovery data.
  q.history = History::keep_last;
  q.depth = 0;
  q.deadline = from_duration(eq.m_deadline.period);
  q.liveliness = eq.m_liveliness.kind == dds::AUTOMATIC_LIVELINESS_QOS            ? Liveliness::automatic
                 : eq.m_liveliness.kind == dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS ? Liveliness::manual_by_participant
                                                                                     : Liveliness::manual_by_topic;
  q.liveliness_lease_duration = from_duration(eq.m_liveliness.lease_duration);
  return q;
}

template <typename F, typename... Args>
void invoke_user_callback(const char* what, const F& f, Args&&... args) noexcept {
  detail::invoke_user_callback("mantis_rmw/fastdds", what, f, std::forward<Args>(args)...);
}

// QoS of the endpoints this process created, by GUID, so graph events about
// them (also seen by other participants of this process) carry the history.
class LocalQosRegistry {
 public:
  void add(const Gid& gid, const QosProfile& q) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_[gid] = q;
  }
  void remove(const Gid& gid) {
    std::lock_guard<std::mutex> lock(mutex_);
    map_.erase(gid);
  }
  bool find(const Gid& gid, QosProfile& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = map_.find(gid);
    if (it == map_.end()) {
      return false;
    }
    out = it->second;
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::unordered_map<Gid, QosProfile> map_;
};

LocalQosRegistry& local_qos() {
  static LocalQosRegistry registry;
  return registry;
}

// DDS Security with Fast DDS's builtin plugins (PKI-DH, Access-Permissions,
// AES-GCM-GMAC) from an enclave's files.
void set_security_properties(dds::DomainParticipantQos& pqos, const SecurityFiles& f) {
  auto& props = pqos.properties().properties();
  auto uri = [](const std::string& path) { return "file://" + path; };
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// Unicast discovery peers (MANTIS_DDS_PEERS / ROS_STATIC_PEERS): Fast DDS
// probes each one on the well-known metatraffic ports of participant ids
// 0..maxInitialPeersRange (raised to 32, as Cyclone's MaxAutoParticipantIndex).
void add_initial_peers(dds::DomainParticipantQos& pqos, const std::vector<std::string>& peers) {
  for (const auto& peer : peers) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    addrinfo* res = nullptr;
    if (getaddrinfo(peer.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
      throw std::invalid_argument("discovery peer '" + peer + "' (MANTIS_DDS_PEERS/ROS_STATIC_PEERS): cannot resolve it to an IPv4 address");
    }
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr, text, sizeof text);
    freeaddrinfo(res);
    rtps::Locator_t loc;
    loc.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(loc, text);
    pqos.wire_protocol().builtin.initialPeersList.push_back(loc);
  }
  if (!peers.empty()) {
    pqos.wire_protocol().builtin.discovery_config.initial_announcements.count = 5;
    pqos.wire_protocol().builtin.discovery_config.initial_announcements.period = Duration_t(0, 200'000'000);
  }
}

// ------------------------------------------------------------ participant

class ParticipantCore final : public dds::DomainParticipantListener {
 public:
  ParticipantCore(std::uint32_t domain_id, const ParticipantOptions& options)
      : factory_(dds::DomainParticipantFactory::get_shared_instance()), domain_id_(domain_id) {
    dds::DomainParticipantFactory* factory = factory_.get();
    dds::DomainParticipantQos pqos = factory->get_default_participant_qos();
    pqos.name("mantis");
    user_data_ = "enclave=" + options.enclave + ";" + options.user_data;
    pqos.user_data().data_vec(user_data_octets(user_data_));
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kSocketBufferSize;
    udp->receiveBufferSize = kSocketBufferSize;
    if (options.localhost_only) {
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().use_builtin_transports = false;
    } else {
      // Keep Fast DDS's shared-memory transport for peers on this host; the
      // UDP transport replaces the builtin one to get the larger buffers.
      pqos.transport().use_builtin_transports = true;
    }
    if (!options.localhost_only) {
      add_initial_peers(pqos, static_peers_from_environment());
      udp->maxInitialPeersRange = 32;
      if (multicast_discovery_off_from_environment()) {
        // Unicast locators only (address any, port 0 = Fast DDS fills in the
        // well-known port): no multicast discovery listener, and
        // announcements go to the static peers only.
        rtps::Locator_t any;
        any.kind = LOCATOR_KIND_UDPv4;
        pqos.wire_protocol().builtin.metatrafficMulticastLocatorList.clear();
        pqos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(any);
        pqos.wire_protocol().default_unicast_locator_list.push_back(any);
      }
    }
    pqos.transport().user_transports.push_back(udp);
    pqos.transport().send_socket_buffer_size = kSocketBufferSize;
    pqos.transport().listen_socket_buffer_size = kSocketBufferSize;
    const std::optional<SecurityFiles> security = security_for_participant(options.enclave);
    if (security) {
      set_security_properties(pqos, *security);
    }
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(domain_id), pqos, this,
                                               dds::StatusMask::none());
    if (participant_ == nullptr) {
      std::string why = "create_participant: Fast DDS could not create a participant on domain " +
                        std::to_string(domain_id) + " (see Fast DDS log on stderr)";
      if (security) {
        why += "; DDS Security was on with enclave '" + security->enclave + "' (" + security->directory +
               "): Fast DDS's security plugins refused it";
      }
      throw std::runtime_error(why);
    }
    gid_ = to_gid(participant_->guid());
    secured_ = security.has_value();
    // Endpoints are enabled (and so announced) only after their QoS is in
    // the local registry, so graph events about them carry the history.
    dds::PublisherQos pub_qos = participant_->get_default_publisher_qos();
    pub_qos.entity_factory().autoenable_created_entities = false;
    dds::SubscriberQos sub_qos = participant_->get_default_subscriber_qos();
    sub_qos.entity_factory().autoenable_created_entities = false;
    publisher_ = participant_->create_publisher(pub_qos);
    subscriber_ = participant_->create_subscriber(sub_qos);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      participant_->delete_contained_entities();
      factory->delete_participant(participant_);
      throw std::runtime_error("create_participant: Fast DDS could not create publisher/subscriber on domain " +
                               std::to_string(domain_id));
    }
  }

  void start_graph() {
    graph_.start();
    GraphEvent self;
    self.kind = EntityKind::participant;
    self.gid = gid_;
    self.participant_gid = gid_;
    self.user_data = user_data_;
    record(std::move(self));
  }

  ~ParticipantCore() override {
    participant_->set_listener(nullptr);
    graph_.stop();
    participant_->delete_contained_entities();
    factory_->delete_participant(participant_);
  }

  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  dds::DomainParticipant* participant() const { return participant_; }
  bool secured() const { return secured_; }
  dds::Publisher* publisher() const { return publisher_; }
  dds::Subscriber* subscriber() const { return subscriber_; }
  const Gid& gid() const { return gid_; }
  std::uint32_t domain_id() const { return domain_id_; }

  dds::Topic* acquire_topic(const std::string& topic, const std::string& type, const char* what) {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    if (auto it = topics_.find(topic); it != topics_.end()) {
      if (it->second.type != type) {
        throw std::runtime_error(std::string(what) + ": topic '" + topic + "' already has type '" +
                                 it->second.type + "' in this participant, cannot use it with type '" + type +
                                 "' (Fast DDS allows one type per topic and participant)");
      }
      ++it->second.refs;
      return it->second.topic;
    }
    if (participant_->find_type(type).empty()) {
      const ReturnCode rc = dds::TypeSupport(new OpaqueType(type)).register_type(participant_);
      if (rc != ReturnCode::RETCODE_OK) {
        throw std::runtime_error(std::string(what) + ": cannot register type '" + type + "': " + rc_name(rc));
      }
    }
    dds::Topic* t = participant_->create_topic(topic, type, dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) {
      throw std::runtime_error(std::string(what) + ": cannot create DDS topic '" + topic + "' of type '" + type +
                               "'");
    }
    topics_[topic] = TopicEntry{t, type, 1};
    return t;
  }

  void release_topic(const std::string& topic) {
    std::lock_guard<std::mutex> lock(topics_mutex_);
    auto it = topics_.find(topic);
    if (it != topics_.end() && --it->second.refs == 0) {
      participant_->delete_topic(it->second.topic);
      topics_.erase(it);
    }
  }

  // Readers of this participant created with ReaderOptions::ignore_local.
  // Fast DDS 2.9 matches them with our own writers anyway; writers hide
  // those matches (as Cyclone's ignore-local does not make them).
  void add_ignore_local_reader(const Gid& reader) {
    std::lock_guard<std::mutex> lock(ignore_local_mutex_);
    ignore_local_readers_.insert(reader);
  }
  void remove_ignore_local_reader(const Gid& reader) {
    std::lock_guard<std::mutex> lock(ignore_local_mutex_);
    ignore_local_readers_.erase(reader);
  }
  bool ignores_local_writers(const Gid& reader) const {
    if (!reader.same_participant(gid_)) {
      return false;
    }
    std::lock_guard<std::mutex> lock(ignore_local_mutex_);
    return ignore_local_readers_.count(reader) != 0;
  }

  // Own endpoints, recorded at creation and removal.
  void record(GraphEvent ev) {
    ev.own = ev.gid.same_participant(gid_);
    graph_.update([&](detail::GraphDispatcher::Changes& changes) {
      if (changes.known().count(ev.gid) == 0) {
        changes.appeared(std::move(ev));
      }
    });
  }

  void forget(const Gid& gid) {
    graph_.update([&](detail::GraphDispatcher::Changes& changes) { changes.vanished(gid); });
  }

  void set_graph_listener(std::function<void(const GraphEvent&)> listener) {
    graph_.set_listener(std::move(listener));
  }

  std::vector<GraphEvent> graph_snapshot() const { return graph_.snapshot(); }

  // ---- DomainParticipantListener (Fast DDS threads)

  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    const Gid gid = to_gid(info.info.m_guid);
    switch (info.status) {
      case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT: {
        GraphEvent ev;
        ev.kind = EntityKind::participant;
        ev.gid = gid;
        ev.participant_gid = gid;
        ev.user_data = user_data_text(info.info.m_userData);
        record(std::move(ev));
        break;
      }
      case rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
      default: forget_participant(gid); break;
    }
  }

  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    const Gid gid = to_gid(info.info.guid());
    if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      forget(gid);
      return;
    }
    record(endpoint_event(EntityKind::writer, gid, info.info.topicName().to_string(),
                          info.info.typeName().to_string(), qos_from_discovery(info.info.m_qos),
                          user_data_text(info.info.m_qos.m_userData)));
  }

  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    const Gid gid = to_gid(info.info.guid());
    if (info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER) {
      forget(gid);
      return;
    }
    record(endpoint_event(EntityKind::reader, gid, info.info.topicName().to_string(),
                          info.info.typeName().to_string(), qos_from_discovery(info.info.m_qos),
                          user_data_text(info.info.m_qos.m_userData)));
  }

  static GraphEvent endpoint_event(EntityKind kind, const Gid& gid, std::string topic, std::string type,
                                   QosProfile qos, std::string user_data) {
    GraphEvent ev;
    ev.kind = kind;
    ev.gid = gid;
    ev.participant_gid = gid.participant();
    ev.topic = std::move(topic);
    ev.type = std::move(type);
    QosProfile local;
    ev.qos = local_qos().find(gid, local) ? local : qos;
    ev.user_data = std::move(user_data);
    return ev;
  }

 private:
  struct TopicEntry {
    dds::Topic* topic = nullptr;
    std::string type;
    int refs = 0;
  };

  // A participant that goes takes its endpoints with it.
  void forget_participant(const Gid& participant) {
    graph_.update([&](detail::GraphDispatcher::Changes& changes) {
      changes.participant_vanished(participant);
    });
  }

  // Held so that the factory (and the Fast DDS resources it owns) outlives
  // this participant even when the last one is destroyed from a static
  // destructor at exit, after Fast DDS's own singletons would have gone.
  std::shared_ptr<dds::DomainParticipantFactory> factory_;
  std::uint32_t domain_id_;
  std::string user_data_;
  dds::DomainParticipant* participant_ = nullptr;
  bool secured_ = false;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  Gid gid_;

  std::mutex topics_mutex_;
  std::map<std::string, TopicEntry> topics_;

  mutable std::mutex ignore_local_mutex_;
  std::set<Gid> ignore_local_readers_;

  detail::GraphDispatcher graph_{"mantis_rmw/fastdds"};
};

// ------------------------------------------------------------- endpoints

class EndpointBase : protected detail::EndpointEvents {
 protected:
  EndpointBase(std::shared_ptr<ParticipantCore> core, std::string topic, std::string type, const QosProfile& qos)
      : detail::EndpointEvents("mantis_rmw/fastdds"), core_(std::move(core)), topic_(std::move(topic)), type_(std::move(type)), qos_(qos) {}

  std::shared_ptr<ParticipantCore> core_;
  std::string topic_;
  std::string type_;
  QosProfile qos_;
  Gid gid_;
  dds::Topic* topic_entity_ = nullptr;

};

class FastWriter final : public Writer, private EndpointBase, private dds::DataWriterListener {
 public:
  FastWriter(std::shared_ptr<ParticipantCore> core, const std::string& topic, const std::string& type,
             const QosProfile& qos, const WriterOptions& options)
      : EndpointBase(std::move(core), topic, type, qos) {
    validate_names(topic, type, qos, "create_writer");
    if (options.max_blocking_time <= 0) {
      throw std::invalid_argument("create_writer: WriterOptions.max_blocking_time must be > 0 ns, got " +
                                  std::to_string(options.max_blocking_time));
    }
    topic_entity_ = core_->acquire_topic(topic, type, "create_writer");
    dds::DataWriterQos wq = core_->publisher()->get_default_datawriter_qos();
    apply_common_qos(wq, qos);
    set_xcdr1(wq.representation());
    wq.reliability().max_blocking_time = to_duration(options.max_blocking_time);
    wq.lifespan().duration = to_duration(qos.lifespan);
    // Synchronous publication, the rmw_fastrtps default since Humble.
    wq.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
    if (qos.durability == Durability::transient_local) {
      wq.durability_service().history_kind = wq.history().kind;
      wq.durability_service().history_depth = qos.history == History::keep_all ? 1 : qos.depth;
    }
    if (!options.user_data.empty()) {
      wq.user_data().data_vec(user_data_octets(options.user_data));
    }
    entity_ = core_->publisher()->create_datawriter(topic_entity_, wq, this, dds::StatusMask::all());
    if (entity_ == nullptr) {
      core_->release_topic(topic);
      throw std::runtime_error("create_writer: Fast DDS create_datawriter for topic '" + topic +
                               "' failed (QoS " + to_string(qos) + ")" +
                               (core_->secured() ? "; with DDS Security on, the enclave's permissions may not "
                                                   "allow publishing it"
                                                 : ""));
    }
    gid_ = to_gid(entity_->guid());
    local_qos().add(gid_, qos_);
    const ReturnCode enabled = entity_->enable();
    if (enabled != ReturnCode::RETCODE_OK) {
      local_qos().remove(gid_);
      entity_->set_listener(nullptr);
      core_->publisher()->delete_datawriter(entity_);
      core_->release_topic(topic);
      throw std::runtime_error("create_writer: Fast DDS could not enable the datawriter for topic '" + topic +
                               "': " + rc_name(enabled) +
                               (core_->secured() ? " (DDS Security: the enclave's permissions do not allow "
                                                   "publishing it)"
                                                 : ""));
    }
    core_->record(ParticipantCore::endpoint_event(EntityKind::writer, gid_, topic_, type_, qos_, options.user_data));
  }

  ~FastWriter() override {
    {
      std::lock_guard<std::mutex> lock(callback_mutex_);
      clear_callbacks_locked();
    }
    entity_->set_listener(nullptr);
    core_->publisher()->delete_datawriter(entity_);
    core_->release_topic(topic_);
    local_qos().remove(gid_);
    core_->forget(gid_);
  }

  Status write(const std::uint8_t* cdr, std::size_t size, std::int64_t source_timestamp_ns) override {
    if (cdr == nullptr || size < 4) {
      return Status::error("write on '" + topic_ + "': a sample needs at least the 4-byte encapsulation header, got " +
                           std::to_string(cdr == nullptr ? 0 : size) + " bytes");
    }
    if (size > UINT32_MAX - 4u) {
      return Status::error("write on '" + topic_ + "': sample of " + std::to_string(size) +
                           " bytes exceeds the 4 GiB RTPS limit");
    }
    OpaqueSample sample;
    sample.data = cdr;
    sample.size = size;
    if (source_timestamp_ns == 0) {
      if (!entity_->write(&sample)) {
        return Status::error("write on '" + topic_ +
                             "': timeout or failure: reliable history full of unacknowledged data for longer than "
                             "max_blocking_time, or the sample was rejected (see Fast DDS log)");
      }
      return Status::success();
    }
    eprosima::fastrtps::Time_t ts(static_cast<std::int32_t>(source_timestamp_ns / 1'000'000'000),
                                  static_cast<std::uint32_t>(source_timestamp_ns % 1'000'000'000));
    const ReturnCode rc = entity_->write_w_timestamp(&sample, dds::HANDLE_NIL, ts);
    if (rc == ReturnCode::RETCODE_TIMEOUT) {
      return Status::error("write on '" + topic_ +
                           "': timeout: reliable history full of unacknowledged data for longer than max_blocking_time");
    }
    if (rc != ReturnCode::RETCODE_OK) {
      return Status::error("write on '" + topic_ + "': " + rc_name(rc));
    }
    return Status::success();
  }

  Status wait_for_acknowledgments(DurationNs timeout) override {
    const ReturnCode rc = entity_->wait_for_acknowledgments(to_duration(timeout));
    if (rc == ReturnCode::RETCODE_TIMEOUT) {
      return Status::error("wait_for_acknowledgments on '" + topic_ + "': timeout");
    }
    if (rc != ReturnCode::RETCODE_OK) {
      return Status::error("wait_for_acknowledgments on '" + topic_ + "': " + rc_name(rc));
    }
    return Status::success();
  }

  Gid gid() const override { return gid_; }
  const std::string& topic() const override { return topic_; }
  const std::string& type() const override { return type_; }
  const QosProfile& qos() const override { return qos_; }

  std::int32_t matched_readers() const override {
    std::lock_guard<std::mutex> lock(matched_mutex_);
    return static_cast<std::int32_t>(matched_.size());
  }
  void set_on_matched(std::function<void(const MatchedStatus&)> cb) override { set_matched(std::move(cb)); }
  void set_on_qos_event(std::function<void(const QosEvent&)> cb) override { set_qos_event(std::move(cb)); }
  QosEventCounts qos_event_counts() const override { return counts(); }

 private:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& st) override {
    // Readers of our participant that ignore local writers are matched by
    // Fast DDS 2.9 but drop our samples: they do not count (as in Cyclone).
    const Gid reader = to_gid(st.last_subscription_handle);
    if (core_->ignores_local_writers(reader)) {
      return;
    }
    MatchedStatus filtered;
    {
      std::lock_guard<std::mutex> lock(matched_mutex_);
      const std::size_t before = matched_.size();
      if (st.current_count_change > 0) {
        if (matched_.insert(reader).second) {
          ++matched_total_;
        }
      } else if (st.current_count_change < 0) {
        matched_.erase(reader);
      }
      filtered.current_count = static_cast<std::int32_t>(matched_.size());
      filtered.current_count_change = filtered.current_count - static_cast<std::int32_t>(before);
      filtered.total_count = matched_total_;
    }
    if (filtered.current_count_change != 0) {
      deliver_matched(filtered.total_count, filtered.current_count, filtered.current_count_change);
    }
  }
  void on_offered_incompatible_qos(dds::DataWriter*, const dds::OfferedIncompatibleQosStatus& st) override {
    deliver_qos_event(QosEventKind::offered_incompatible_qos, st.total_count, st.total_count_change,
                      policy_name(st.last_policy_id));
  }
  void on_offered_deadline_missed(dds::DataWriter*, const dds::OfferedDeadlineMissedStatus& st) override {
    deliver_qos_event(QosEventKind::offered_deadline_missed, st.total_count, st.total_count_change, nullptr);
  }

  dds::DataWriter* entity_ = nullptr;
  mutable std::mutex matched_mutex_;  // matched readers, without local ignore-local ones
  std::set<Gid> matched_;
  std::uint32_t matched_total_ = 0;
};

class FastReader final : public Reader, private EndpointBase, private dds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<ParticipantCore> core, const std::string& topic, const std::string& type,
             const QosProfile& qos, const ReaderOptions& options)
      : EndpointBase(std::move(core), topic, type, qos), ignore_local_(options.ignore_local) {
    validate_names(topic, type, qos, "create_reader");
    topic_entity_ = core_->acquire_topic(topic, type, "create_reader");
    dds::DataReaderQos rq = core_->subscriber()->get_default_datareader_qos();
    apply_common_qos(rq, qos);
    set_xcdr1(rq.type_consistency().representation);
    if (!options.user_data.empty()) {
      rq.user_data().data_vec(user_data_octets(options.user_data));
    }
    entity_ = core_->subscriber()->create_datareader(topic_entity_, rq, this, dds::StatusMask::all());
    if (entity_ == nullptr) {
      core_->release_topic(topic);
      throw std::runtime_error("create_reader: Fast DDS create_datareader for topic '" + topic +
                               "' failed (QoS " + to_string(qos) + ")" +
                               (core_->secured() ? "; with DDS Security on, the enclave's permissions may not "
                                                   "allow subscribing to it"
                                                 : ""));
    }
    gid_ = to_gid(entity_->guid());
    local_qos().add(gid_, qos_);
    if (ignore_local_) {
      core_->add_ignore_local_reader(gid_);  // before enable() matches it
    }
    const ReturnCode enabled = entity_->enable();
    if (enabled != ReturnCode::RETCODE_OK) {
      local_qos().remove(gid_);
      entity_->set_listener(nullptr);
      core_->subscriber()->delete_datareader(entity_);
      core_->remove_ignore_local_reader(gid_);
      core_->release_topic(topic);
      throw std::runtime_error("create_reader: Fast DDS could not enable the datareader for topic '" + topic +
                               "': " + rc_name(enabled) +
                               (core_->secured() ? " (DDS Security: the enclave's permissions do not allow "
                                                   "subscribing to it)"
                                                 : ""));
    }
    core_->record(ParticipantCore::endpoint_event(EntityKind::reader, gid_, topic_, type_, qos_, options.user_data));
  }

  ~FastReader() override {
    {
      std::lock_guard<std::mutex> lock(callback_mutex_);
      clear_callbacks_locked();
      on_data_ = nullptr;
    }
    entity_->set_listener(nullptr);
    core_->subscriber()->delete_datareader(entity_);
    core_->remove_ignore_local_reader(gid_);  // after the unmatch callbacks
    core_->release_topic(topic_);
    local_qos().remove(gid_);
    core_->forget(gid_);
  }

  bool take(SerializedSample& out) override {
    for (;;) {
      OpaqueSample sample;
      sample.out = &out.data;
      dds::SampleInfo info;
      const ReturnCode rc = entity_->take_next_sample(&sample, &info);
      if (rc == ReturnCode::RETCODE_NO_DATA) {
        return false;
      }
      if (rc != ReturnCode::RETCODE_OK) {
        throw std::runtime_error("take on '" + topic_ + "': " + rc_name(rc));
      }
      if (!info.valid_data) {
        continue;
      }
      const Gid writer = to_gid(info.publication_handle);
      if (ignore_local_ && writer.same_participant(core_->gid())) {
        continue;  // Fast DDS 2.9 has no per-reader ignore-local: filter here
      }
      out.info.source_timestamp_ns = time_ns(info.source_timestamp);
      out.info.reception_timestamp_ns = time_ns(info.reception_timestamp);
      out.info.publication_gid = writer;
      return true;
    }
  }

  void set_on_data_available(std::function<void()> cb) override {
    std::lock_guard<std::mutex> lock(callback_mutex_);
    on_data_ = std::move(cb);
  }

  Gid gid() const override { return gid_; }
  const std::string& topic() const override { return topic_; }
  const std::string& type() const override { return type_; }
  const QosProfile& qos() const override { return qos_; }

  std::int32_t matched_writers() const override {
    if (ignore_local_) {
      std::lock_guard<std::mutex> lock(matched_mutex_);
      return static_cast<std::int32_t>(matched_remote_.size());
    }
    dds::SubscriptionMatchedStatus st;
    if (entity_->get_subscription_matched_status(st) != ReturnCode::RETCODE_OK) {
      return 0;
    }
    return st.current_count;
  }
  void set_on_matched(std::function<void(const MatchedStatus&)> cb) override { set_matched(std::move(cb)); }
  void set_on_qos_event(std::function<void(const QosEvent&)> cb) override { set_qos_event(std::move(cb)); }
  QosEventCounts qos_event_counts() const override { return counts(); }

 private:
  void on_data_available(dds::DataReader*) override {
    std::lock_guard<std::mutex> lock(callback_mutex_);
    invoke_user_callback("data available", on_data_);
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& st) override {
    if (!ignore_local_) {
      deliver_matched(static_cast<std::uint32_t>(st.total_count), st.current_count, st.current_count_change);
      return;
    }
    // Fast DDS 2.9 matches writers of our own participant even when we
    // ignore them; hide those matches so counts mean what they do in Cyclone.
    const Gid writer = to_gid(st.last_publication_handle);
    if (writer.same_participant(core_->gid())) {
      return;
    }
    MatchedStatus filtered;
    {
      std::lock_guard<std::mutex> lock(matched_mutex_);
      const std::size_t before = matched_remote_.size();
      if (st.current_count_change > 0) {
        if (matched_remote_.insert(writer).second) {
          ++matched_total_;
        }
      } else if (st.current_count_change < 0) {
        matched_remote_.erase(writer);
      }
      filtered.current_count = static_cast<std::int32_t>(matched_remote_.size());
      filtered.current_count_change = filtered.current_count - static_cast<std::int32_t>(before);
      filtered.total_count = matched_total_;
    }
    deliver_matched(filtered.total_count, filtered.current_count, filtered.current_count_change);
  }
  void on_requested_incompatible_qos(dds::DataReader*, const dds::RequestedIncompatibleQosStatus& st) override {
    deliver_qos_event(QosEventKind::requested_incompatible_qos, st.total_count, st.total_count_change,
                      policy_name(st.last_policy_id));
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& st) override {
    deliver_qos_event(QosEventKind::sample_lost, static_cast<std::uint32_t>(st.total_count), st.total_count_change,
                      nullptr);
  }
  void on_requested_deadline_missed(dds::DataReader*, const dds::RequestedDeadlineMissedStatus& st) override {
    deliver_qos_event(QosEventKind::requested_deadline_missed, static_cast<std::uint32_t>(st.total_count),
                      st.total_count_change, nullptr);
  }

  bool ignore_local_;
  dds::DataReader* entity_ = nullptr;
  mutable std::mutex matched_mutex_;  // ignore_local only: matched writers of other participants
  std::set<Gid> matched_remote_;
  std::uint32_t matched_total_ = 0;
  std::function<void()> on_data_;  // guarded by callback_mutex_
};

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(std::shared_ptr<ParticipantCore> core) : core_(std::move(core)) {}
  ~FastParticipant() override { core_->set_graph_listener({}); }

  Gid gid() const override { return core_->gid(); }
  std::uint32_t domain_id() const override { return core_->domain_id(); }

  std::unique_ptr<Writer> create_writer(const std::string& dds_topic, const std::string& dds_type,
                                        const QosProfile& qos, const WriterOptions& options) override {
    return std::make_unique<FastWriter>(core_, dds_topic, dds_type, qos, options);
  }
  std::unique_ptr<Reader> create_reader(const std::string& dds_topic, const std::string& dds_type,
                                        const QosProfile& qos, const ReaderOptions& options) override {
    return std::make_unique<FastReader>(core_, dds_topic, dds_type, qos, options);
  }
  void set_graph_listener(std::function<void(const GraphEvent&)> listener) override {
    core_->set_graph_listener(std::move(listener));
  }
  std::vector<GraphEvent> graph_snapshot() const override { return core_->graph_snapshot(); }

 private:
  std::shared_ptr<ParticipantCore> core_;
};

class FastMiddleware final : public Middleware {
 public:
  std::string_view name() const override { return "fastdds"; }

  std::unique_ptr<Participant> create_participant(std::uint32_t domain_id,
                                                  const ParticipantOptions& options) override {
    if (domain_id > kMaxDomainId) {
      throw std::invalid_argument("create_participant: domain id " + std::to_string(domain_id) +
                                  " is out of range 0.." + std::to_string(kMaxDomainId));
    }
    auto core = std::make_shared<ParticipantCore>(domain_id, options);
    core->start_graph();
    return std::make_unique<FastParticipant>(std::move(core));
  }
};

}  // namespace

}  // namespace mantis::rmw::fastdds

extern "C" __attribute__((visibility("default"))) mantis::rmw::Middleware* mantis_rmw_create_middleware(
    std::uint32_t abi) {
  if (abi != mantis::rmw::kPluginAbiVersion) {
    return nullptr;
  }
  return new mantis::rmw::fastdds::FastMiddleware();
}
