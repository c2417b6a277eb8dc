// Cyclone DDS 0.10 implementation of the mantis_rmw interface.
//
// Structure: one DomainHandle per DDS domain id in use (created with our
// configuration, see mantis_rmw/cyclonedds_config.hpp), a ParticipantCore per participant that
// owns the DDS participant and the three builtin-topic readers feeding the
// graph, and writer/reader objects that hold a shared_ptr to their core so
// destruction order does not matter. Every Cyclone listener receives a raw
// pointer to its C++ object; that is safe because each object deletes its
// DDS entity first in its destructor, and dds_delete() waits for running
// listener callbacks.

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <dds/dds.h>

#include "mantis_rmw/cyclonedds_config.hpp"
#include "mantis_rmw/detail/endpoint_events.hpp"
#include "mantis_rmw/detail/graph_dispatcher.hpp"
#include "mantis_rmw/middleware.hpp"
#include "mantis_rmw/plugin.hpp"
#include "mantis_rmw/security.hpp"
#include "opaque_type.hpp"
#include "write_batching.hpp"

namespace mantis::rmw::cyclone {

namespace {

std::string dds_error(dds_return_t rc) { return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")"; }

Gid to_gid(const dds_guid_t& g) {
  Gid gid;
  static_assert(sizeof(g.v) == Gid::kSize);
  std::memcpy(gid.data.data(), g.v, Gid::kSize);
  return gid;
}

Gid entity_gid(dds_entity_t e) {
  dds_guid_t g{};
  const dds_return_t rc = dds_get_guid(e, &g);
  if (rc != DDS_RETCODE_OK) {
    throw std::runtime_error("mantis_rmw/cyclonedds: dds_get_guid failed: " + dds_error(rc));
  }
  return to_gid(g);
}

const char* policy_name(uint32_t id) {
  switch (id) {
    case DDS_USERDATA_QOS_POLICY_ID: return "user_data";
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "presentation";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency_budget";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "destination_order";
    case DDS_HISTORY_QOS_POLICY_ID: return "history";
    case DDS_LIFESPAN_QOS_POLICY_ID: return "lifespan";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "type_consistency";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "data_representation";
    case DDS_PARTITION_QOS_POLICY_ID: return "partition";
    default: return "other";
  }
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

struct ListenerDeleter {
  void operator()(dds_listener_t* l) const { dds_delete_listener(l); }
};
using ListenerPtr = std::unique_ptr<dds_listener_t, ListenerDeleter>;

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

QosPtr make_endpoint_qos(const QosProfile& q, bool writer, const std::string& user_data,
                         DurationNs max_blocking_time, bool ignore_local) {
  QosPtr qos(dds_create_qos());
  dds_qset_reliability(qos.get(),
                       q.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       max_blocking_time);
  dds_qset_durability(qos.get(),
                      q.durability == Durability::transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (q.history == History::keep_all) {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, q.depth);
  }
  if (writer && q.durability == Durability::transient_local) {
    // Cyclone keeps durability_service.history (default: keep_last 1) for
    // late joiners, not the writer's history; make them the same.
    dds_qset_durability_service(qos.get(), 0,
                                q.history == History::keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST,
                                q.history == History::keep_all ? DDS_LENGTH_UNLIMITED : q.depth,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  dds_qset_deadline(qos.get(), q.deadline);
  if (writer) {
    dds_qset_lifespan(qos.get(), q.lifespan);
  }
  dds_liveliness_kind_t lk = DDS_LIVELINESS_AUTOMATIC;
  if (q.liveliness == Liveliness::manual_by_participant) {
    lk = DDS_LIVELINESS_MANUAL_BY_PARTICIPANT;
  } else if (q.liveliness == Liveliness::manual_by_topic) {
    lk = DDS_LIVELINESS_MANUAL_BY_TOPIC;
  }
  dds_qset_liveliness(qos.get(), lk, q.liveliness_lease_duration);
  if (!user_data.empty()) {
    dds_qset_userdata(qos.get(), user_data.data(), user_data.size());
  }
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.get(), 1, &xcdr1);
  if (ignore_local) {
    dds_qset_ignorelocal(qos.get(), DDS_IGNORELOCAL_PARTICIPANT);
  }
  return qos;
}

QosProfile qos_from_dds(const dds_qos_t* qos) {
  QosProfile q;
  if (qos == nullptr) {
    return q;
  }
  dds_reliability_kind_t rk;
  dds_duration_t blocking;
  if (dds_qget_reliability(qos, &rk, &blocking)) {
    q.reliability = rk == DDS_RELIABILITY_RELIABLE ? Reliability::reliable : Reliability::best_effort;
  }
  dds_durability_kind_t dk;
  if (dds_qget_durability(qos, &dk)) {
    q.durability = dk == DDS_DURABILITY_VOLATILE ? Durability::volatile_ : Durability::transient_local;
  }
  dds_history_kind_t hk;
  int32_t depth = 0;
  if (dds_qget_history(qos, &hk, &depth)) {
    q.history = hk == DDS_HISTORY_KEEP_ALL ? History::keep_all : History::keep_last;
    q.depth = hk == DDS_HISTORY_KEEP_ALL ? 0 : depth;
  }
  dds_duration_t d;
  if (dds_qget_deadline(qos, &d)) {
    q.deadline = d;
  }
  if (dds_qget_lifespan(qos, &d)) {
    q.lifespan = d;
  }
  dds_liveliness_kind_t lk;
  if (dds_qget_liveliness(qos, &lk, &d)) {
    q.liveliness = lk == DDS_LIVELINESS_AUTOMATIC             ? Liveliness::automatic
                   : lk == DDS_LIVELINESS_MANUAL_BY_PARTICIPANT ? Liveliness::manual_by_participant
                                                               : Liveliness::manual_by_topic;
    q.liveliness_lease_duration = d;
  }
  return q;
}

std::string userdata_from_dds(const dds_qos_t* qos) {
  void* value = nullptr;
  size_t size = 0;
  if (qos == nullptr || !dds_qget_userdata(qos, &value, &size) || value == nullptr) {
    return {};
  }
  std::string s(static_cast<const char*>(value), size);
  dds_free(value);
  return s;
}

// Invokes a user callback from a Cyclone thread. An exception must not unwind
// through Cyclone's C frames: report it on stderr with its message.
template <typename F, typename... Args>
void invoke_user_callback(const char* what, const F& f, Args&&... args) noexcept {
  detail::invoke_user_callback("mantis_rmw/cyclonedds", what, f, std::forward<Args>(args)...);
}

// DDS Security (Cyclone's builtin plugins, loaded by full path: Debian keeps
// them outside the loader's search path) from an enclave's files.
void set_security_properties(dds_qos_t* qos, const SecurityFiles& f) {
  const std::string dir = MANTIS_CYCLONE_SECURITY_DIR;
  auto lib = [&](const char* name) { return dir.empty() ? std::string(name) : dir + "/lib" + name + ".so"; };
  auto uri = [](const std::string& path) { return "file:" + path; };
  const std::pair<std::string, std::string> props[] = {
      {"dds.sec.auth.library.path", lib("dds_security_auth")},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.crypto.library.path", lib("dds_security_crypto")},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.access.library.path", lib("dds_security_ac")},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.auth.identity_ca", uri(f.identity_ca)},
      {"dds.sec.auth.identity_certificate", uri(f.certificate)},
      {"dds.sec.auth.private_key", uri(f.private_key)},
      {"dds.sec.access.permissions_ca", uri(f.permissions_ca)},
      {"dds.sec.access.governance", uri(f.governance)},
      {"dds.sec.access.permissions", uri(f.permissions)},
  };
  for (const auto& [name, value] : props) {
    dds_qset_prop(qos, name.c_str(), value.c_str());
  }
}

// ---------------------------------------------------------------- domains

struct DomainHandle {
  dds_entity_t domain = 0;
  bool localhost_only = false;
  ~DomainHandle() {
    if (domain > 0) {
      dds_delete(domain);
    }
  }
};

class DomainRegistry {
 public:
  std::shared_ptr<DomainHandle> acquire(uint32_t domain_id, bool localhost_only) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (auto existing = it->second.lock()) {
        if (existing->localhost_only != localhost_only) {
          throw std::invalid_argument("create_participant: domain " + std::to_string(domain_id) +
                                      " is already open in this process with localhost_only=" +
                                      (existing->localhost_only ? "true" : "false"));
        }
        return existing;
      }
    }
    const std::string config = cyclonedds_domain_config(localhost_only);
    const dds_entity_t d = dds_create_domain(domain_id, config.c_str());
    if (d < 0) {
      throw std::runtime_error("create_participant: cannot create Cyclone DDS domain " + std::to_string(domain_id) +
                               ": " + dds_error(d) + "; configuration: " + config);
    }
    auto handle = std::make_shared<DomainHandle>();
    handle->domain = d;
    handle->localhost_only = localhost_only;
    domains_[domain_id] = handle;
    return handle;
  }

 private:
  std::mutex mutex_;
  std::map<uint32_t, std::weak_ptr<DomainHandle>> domains_;
};

// ------------------------------------------------------------ participant

class ParticipantCore {
 public:
  ParticipantCore(std::shared_ptr<DomainHandle> domain, uint32_t domain_id, const ParticipantOptions& options)
      : domain_(std::move(domain)), domain_id_(domain_id) {
    QosPtr qos(dds_create_qos());
    const std::string user_data = "enclave=" + options.enclave + ";" + options.user_data;
    dds_qset_userdata(qos.get(), user_data.data(), user_data.size());
    const std::optional<SecurityFiles> security = security_for_participant(options.enclave);
    if (security) {
      set_security_properties(qos.get(), *security);
    }
    participant_ = dds_create_participant(domain_id, qos.get(), nullptr);
    if (participant_ < 0) {
      std::string why = "create_participant: dds_create_participant on domain " + std::to_string(domain_id) +
                        " failed: " + dds_error(participant_);
      if (security) {
        why += "; DDS Security was on with enclave '" + security->enclave + "' (" + security->directory +
               "): Cyclone's security plugins refused it (set CYCLONEDDS_URI with <Tracing> for details)";
      }
      throw std::runtime_error(why);
    }
    secured_ = security.has_value();
    gid_ = entity_gid(participant_);
  }

  // Separate from the constructor so that a listener firing during creation
  // sees a fully built object.
  void start_graph() {
    graph_.start();
    create_builtin_reader(DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, &ParticipantCore::on_participants);
    create_builtin_reader(DDS_BUILTIN_TOPIC_DCPSPUBLICATION, &ParticipantCore::on_publications);
    create_builtin_reader(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, &ParticipantCore::on_subscriptions);
  }

  ~ParticipantCore() {
    // Deletes the builtin readers too, waiting for their listeners.
    dds_delete(participant_);
    // Never from the graph thread itself: ~CycloneParticipant removes the listener
    // before the participant's last writer or reader can release the core, so
    // no graph callback can run the destructor.
    graph_.stop();
  }

  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  dds_entity_t handle() const { return participant_; }
  bool secured() const { return secured_; }
  BatchFlusher& batch_flusher() { return batch_flusher_; }
  const Gid& gid() const { return gid_; }
  uint32_t domain_id() const { return domain_id_; }

  // One topic entity per endpoint, created with default QoS (QoS lives on the
  // endpoints) so topics of the same name never conflict.
  // `sertype` receives the sertype the topic uses (valid while the topic lives).
  dds_entity_t create_topic(const std::string& topic, const std::string& type, const char* what,
                            const ddsi_sertype** sertype) {
    ddsi_sertype* st = create_opaque_sertype(type);
    const dds_entity_t t = dds_create_topic_sertype(participant_, topic.c_str(), &st, nullptr, nullptr, nullptr);
    if (t < 0) {
      ddsi_sertype_unref(st);
      throw std::runtime_error(std::string(what) + ": cannot create DDS topic '" + topic + "' of type '" + type +
                               "': " + dds_error(t) +
                               (t == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY
                                    ? " (DDS Security: the enclave's permissions do not allow using it)"
                                    : ""));
    }
    *sertype = st;
    return t;
  }

  void set_graph_listener(std::function<void(const GraphEvent&)> listener) {
    graph_.set_listener(std::move(listener));
  }

  std::vector<GraphEvent> graph_snapshot() const { return graph_.snapshot(); }

 private:
  using Handler = void (ParticipantCore::*)(dds_entity_t);

  struct BuiltinArg {
    ParticipantCore* self;
    Handler handler;
  };

  static void on_builtin_data(dds_entity_t reader, void* arg) noexcept {
    auto* a = static_cast<BuiltinArg*>(arg);
    (a->self->*(a->handler))(reader);
  }

  void create_builtin_reader(dds_entity_t builtin_topic, Handler handler) {
    builtin_args_.push_back(std::make_unique<BuiltinArg>(BuiltinArg{this, handler}));
    ListenerPtr listener(dds_create_listener(nullptr));
    dds_lset_data_available_arg(listener.get(), &ParticipantCore::on_builtin_data, builtin_args_.back().get(), true);
    QosPtr qos(dds_create_qos());
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    const dds_entity_t r = dds_create_reader(participant_, builtin_topic, qos.get(), listener.get());
    if (r < 0) {
      throw std::runtime_error("create_participant: cannot create DDS builtin-topic reader: " + dds_error(r));
    }
    // Entities that existed before this reader are delivered as historical
    // data while it is created, possibly without a listener call: take them.
    on_builtin_data(r, builtin_args_.back().get());
  }

  template <typename Sample, typename MakeEvent>
  void drain(dds_entity_t reader, EntityKind kind, MakeEvent make_event) {
    // handles_ lives under the graph's lock: it is only touched here.
    graph_.update([&](detail::GraphDispatcher::Changes& changes) {
      constexpr int kBatch = 32;
      for (;;) {
        void* samples[kBatch] = {};
        dds_sample_info_t infos[kBatch];
        const int n = dds_take(reader, samples, infos, kBatch, kBatch);
        if (n <= 0) {
          break;
        }
        for (int i = 0; i < n; ++i) {
          const auto* s = static_cast<const Sample*>(samples[i]);
          const auto handle_key = std::make_pair(static_cast<int>(kind), infos[i].instance_handle);
          if (infos[i].valid_data && infos[i].instance_state == DDS_IST_ALIVE) {
            GraphEvent ev = make_event(*s);
            ev.kind = kind;
            ev.own = ev.gid.same_participant(gid_);
            handles_[handle_key] = ev.gid;
            changes.appeared(std::move(ev));
          } else if (infos[i].instance_state != DDS_IST_ALIVE) {
            Gid gid = to_gid(s->key);
            if (auto h = handles_.find(handle_key); h != handles_.end()) {
              gid = h->second;
              handles_.erase(h);
            }
            changes.vanished(gid);
          }
        }
        dds_return_loan(reader, samples, n);
        if (n < kBatch) {
          break;
        }
      }
    });
  }

  void on_participants(dds_entity_t reader) {
    drain<dds_builtintopic_participant_t>(reader, EntityKind::participant, [](const dds_builtintopic_participant_t& p) {
      GraphEvent ev;
      ev.gid = to_gid(p.key);
      ev.participant_gid = ev.gid;
      ev.user_data = userdata_from_dds(p.qos);
      return ev;
    });
  }

  static GraphEvent endpoint_event(const dds_builtintopic_endpoint_t& e) {
    GraphEvent ev;
    ev.gid = to_gid(e.key);
    ev.participant_gid = to_gid(e.participant_key);
    ev.topic = e.topic_name != nullptr ? e.topic_name : "";
    ev.type = e.type_name != nullptr ? e.type_name : "";
    ev.qos = qos_from_dds(e.qos);
    ev.user_data = userdata_from_dds(e.qos);
    return ev;
  }

  void on_publications(dds_entity_t reader) {
    drain<dds_builtintopic_endpoint_t>(reader, EntityKind::writer, &ParticipantCore::endpoint_event);
  }
  void on_subscriptions(dds_entity_t reader) {
    drain<dds_builtintopic_endpoint_t>(reader, EntityKind::reader, &ParticipantCore::endpoint_event);
  }

  std::shared_ptr<DomainHandle> domain_;
  uint32_t domain_id_;
  dds_entity_t participant_ = 0;
  bool secured_ = false;
  Gid gid_;
  BatchFlusher batch_flusher_;  // outlives the writers: they hold the core
  std::vector<std::unique_ptr<BuiltinArg>> builtin_args_;

  detail::GraphDispatcher graph_{"mantis_rmw/cyclonedds"};
  std::map<std::pair<int, dds_instance_handle_t>, Gid> handles_;  // under graph_'s lock
};

// ------------------------------------------------------------- endpoints

// State and callbacks shared by writers and readers.
class EndpointBase : protected detail::EndpointEvents {
 protected:
  EndpointBase(std::shared_ptr<ParticipantCore> core, std::string topic, std::string type, const QosProfile& qos)
      : detail::EndpointEvents("mantis_rmw/cyclonedds"), core_(std::move(core)), topic_(std::move(topic)), type_(std::move(type)), qos_(qos) {}

  std::shared_ptr<ParticipantCore> core_;
  std::string topic_;
  std::string type_;
  QosProfile qos_;
  Gid gid_;
  dds_entity_t topic_entity_ = 0;
  const ddsi_sertype* sertype_ = nullptr;  // the topic's
  dds_entity_t entity_ = 0;

};

class CycloneWriter final : public Writer, private EndpointBase {
 public:
  CycloneWriter(std::shared_ptr<ParticipantCore> core, const std::string& topic, const std::string& type,
                const QosProfile& qos, const WriterOptions& options)
      : EndpointBase(std::move(core), topic, type, qos) {
    validate_names(topic, type, qos, "create_writer");
    if (options.max_blocking_time <= 0) {
      throw std::invalid_argument("create_writer: WriterOptions.max_blocking_time must be > 0 ns, got " +
                                  std::to_string(options.max_blocking_time));
    }
    if (options.batch_writes && options.batch_flush_period <= 0) {
      throw std::invalid_argument("create_writer: WriterOptions.batch_flush_period must be > 0 ns with batch_writes, got " +
                                  std::to_string(options.batch_flush_period));
    }
    topic_entity_ = core_->create_topic(topic, type, "create_writer", &sertype_);
    QosPtr dqos = make_endpoint_qos(qos, true, options.user_data, options.max_blocking_time, false);
    ListenerPtr listener(dds_create_listener(this));
    dds_lset_publication_matched(listener.get(), &CycloneWriter::on_publication_matched);
    dds_lset_offered_incompatible_qos(listener.get(), &CycloneWriter::on_offered_incompatible_qos);
    dds_lset_offered_deadline_missed(listener.get(), &CycloneWriter::on_offered_deadline_missed);
    batches_ = options.batch_writes;
    if (batches_) enable_batching();
    entity_ = dds_create_writer(core_->handle(), topic_entity_, dqos.get(), listener.get());
    if (entity_ < 0) {
      const dds_return_t rc = entity_;
      dds_delete(topic_entity_);
      throw std::runtime_error("create_writer: dds_create_writer for topic '" + topic + "' failed: " + dds_error(rc) +
                               (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY
                                    ? " (DDS Security: the enclave's permissions do not allow publishing it)"
                                    : ""));
    }
    gid_ = entity_gid(entity_);
    if (batches_) {
      core_->batch_flusher().add(entity_, &queued_, std::chrono::nanoseconds(options.batch_flush_period));
    }
  }

  ~CycloneWriter() override {
    if (batches_) {
      core_->batch_flusher().remove(entity_);
      dds_write_flush(entity_);
    }
    dds_delete(entity_);
    dds_delete(topic_entity_);
  }

  Status write(const std::uint8_t* cdr, std::size_t size, std::int64_t source_timestamp_ns) override {
    if (cdr == nullptr || size < 4) {
      return Status::error("write on '" + topic_ + "': a sample needs at least the 4-byte encapsulation header, got " +
                           std::to_string(cdr == nullptr ? 0 : size) + " bytes");
    }
    if (size > UINT32_MAX - 4u) {
      return Status::error("write on '" + topic_ + "': sample of " + std::to_string(size) +
                           " bytes exceeds the 4 GiB DDSI limit");
    }
    OpaqueSample sample;
    sample.data = cdr;
    sample.size = size;
    const dds_return_t rc = source_timestamp_ns == 0 ? dds_write(entity_, &sample)
                                                     : dds_write_ts(entity_, &sample, source_timestamp_ns);
    after_write(size);
    return write_status(rc);
  }

  // The serdata is allocated here and `fill` writes into its buffer, which
  // Cyclone then sends from (and keeps for retransmits) as it is.
  Status write_in_place(std::size_t size, const std::function<Status(std::uint8_t* dst)>& fill,
                        std::int64_t source_timestamp_ns) override {
    if (size < 4) {
      return Status::error("write on '" + topic_ + "': a sample needs at least the 4-byte encapsulation header, got " +
                           std::to_string(size) + " bytes");
    }
    if (size > UINT32_MAX - 4u) {
      return Status::error("write on '" + topic_ + "': sample of " + std::to_string(size) +
                           " bytes exceeds the 4 GiB DDSI limit");
    }
    if (source_timestamp_ns < 0) {
      return Status::error("write on '" + topic_ + "': negative source timestamp " +
                           std::to_string(source_timestamp_ns));
    }
    struct Unref {
      void operator()(OpaqueSerdata* d) const { ddsi_serdata_unref(d); }
    };
    std::unique_ptr<OpaqueSerdata, Unref> d(make_data_serdata(sertype_, size));
    if (!d) {
      return Status::error("write on '" + topic_ + "': cannot allocate a sample of " + std::to_string(size) +
                           " bytes");
    }
    if (Status st = fill(d->bytes.get()); !st.ok()) {
      return st;
    }
    pad_to_multiple_of_4(d.get());
    d->statusinfo = 0;
    d->timestamp.v = source_timestamp_ns == 0 ? dds_time() : source_timestamp_ns;
    // dds_forwardcdr takes over our reference, on success and on failure.
    const dds_return_t rc = dds_forwardcdr(entity_, d.release());
    after_write(size);
    return write_status(rc);
  }

  void flush() override {
    if (!batches_) return;
    queued_.store(false);
    dds_write_flush(entity_);
  }

  // With batching on in the process (write_batching.hpp) Cyclone only queues
  // the sample: send it now unless this writer batches and it is small.
  void after_write(std::size_t size) {
    if (batches_ && size <= kMaxBatchedSampleBytes) {
      queued_.store(true);
    } else if (batches_ || batching_enabled()) {
      dds_write_flush(entity_);
    }
  }

  Status write_status(dds_return_t rc) const {
    if (rc == DDS_RETCODE_TIMEOUT) {
      return Status::error("write on '" + topic_ +
                           "': timeout: reliable history full of unacknowledged data for longer than max_blocking_time");
    }
    if (rc != DDS_RETCODE_OK) {
      return Status::error("write on '" + topic_ + "': " + dds_error(rc));
    }
    return Status::success();
  }

  Status wait_for_acknowledgments(DurationNs timeout) override {
    flush();
    const dds_return_t rc = dds_wait_for_acks(entity_, timeout);
    if (rc == DDS_RETCODE_TIMEOUT) {
      return Status::error("wait_for_acknowledgments on '" + topic_ + "': timeout");
    }
    if (rc != DDS_RETCODE_OK) {
      return Status::error("wait_for_acknowledgments on '" + topic_ + "': " + dds_error(rc));
    }
    return Status::success();
  }

  Gid gid() const override { return gid_; }
  const std::string& topic() const override { return topic_; }
  const std::string& type() const override { return type_; }
  const QosProfile& qos() const override { return qos_; }

  // Asked on every publish (is there a reader to serialise for?): kept from
  // the matched listener rather than read under the writer's lock.
  std::int32_t matched_readers() const override { return matched_.load(std::memory_order_relaxed); }
  void set_on_matched(std::function<void(const MatchedStatus&)> cb) override { set_matched(std::move(cb)); }
  void set_on_qos_event(std::function<void(const QosEvent&)> cb) override { set_qos_event(std::move(cb)); }
  QosEventCounts qos_event_counts() const override { return counts(); }

 private:
  bool batches_ = false;
  std::atomic<bool> queued_{false};  // batched samples wait for a flush
  std::atomic<std::int32_t> matched_{0};  // readers, from on_publication_matched

  static void on_publication_matched(dds_entity_t, const dds_publication_matched_status_t st, void* arg) noexcept {
    static_cast<CycloneWriter*>(arg)->matched_.store(static_cast<std::int32_t>(st.current_count));
    static_cast<CycloneWriter*>(arg)->deliver_matched(st.total_count, static_cast<int32_t>(st.current_count),
                                                      st.current_count_change);
  }
  static void on_offered_incompatible_qos(dds_entity_t, const dds_offered_incompatible_qos_status_t st,
                                          void* arg) noexcept {
    static_cast<CycloneWriter*>(arg)->deliver_qos_event(QosEventKind::offered_incompatible_qos, st.total_count,
                                                        st.total_count_change, policy_name(st.last_policy_id));
  }
  static void on_offered_deadline_missed(dds_entity_t, const dds_offered_deadline_missed_status_t st,
                                         void* arg) noexcept {
    static_cast<CycloneWriter*>(arg)->deliver_qos_event(QosEventKind::offered_deadline_missed, st.total_count,
                                                        st.total_count_change, nullptr);
  }
};

class CycloneReader final : public Reader, private EndpointBase {
 public:
  CycloneReader(std::shared_ptr<ParticipantCore> core, const std::string& topic, const std::string& type,
                const QosProfile& qos, const ReaderOptions& options)
      : EndpointBase(std::move(core), topic, type, qos) {
    validate_names(topic, type, qos, "create_reader");
    topic_entity_ = core_->create_topic(topic, type, "create_reader", &sertype_);
    QosPtr dqos = make_endpoint_qos(qos, false, options.user_data, DDS_INFINITY, options.ignore_local);
    ListenerPtr listener(dds_create_listener(this));
    dds_lset_data_available(listener.get(), &CycloneReader::on_data_available);
    dds_lset_subscription_matched(listener.get(), &CycloneReader::on_subscription_matched);
    dds_lset_requested_incompatible_qos(listener.get(), &CycloneReader::on_requested_incompatible_qos);
    dds_lset_sample_lost(listener.get(), &CycloneReader::on_sample_lost);
    dds_lset_requested_deadline_missed(listener.get(), &CycloneReader::on_requested_deadline_missed);
    entity_ = dds_create_reader(core_->handle(), topic_entity_, dqos.get(), listener.get());
    if (entity_ < 0) {
      const dds_return_t rc = entity_;
      dds_delete(topic_entity_);
      throw std::runtime_error("create_reader: dds_create_reader for topic '" + topic + "' failed: " + dds_error(rc) +
                               (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY
                                    ? " (DDS Security: the enclave's permissions do not allow subscribing to it)"
                                    : ""));
    }
    gid_ = entity_gid(entity_);
  }

  ~CycloneReader() override {
    dds_delete(entity_);
    dds_delete(topic_entity_);
  }

  bool take(SerializedSample& out) override {
    for (;;) {
      OpaqueSample sample;
      sample.out = &out.data;
      void* buffers[1] = {&sample};
      dds_sample_info_t info;
      const int n = dds_take(entity_, buffers, &info, 1, 1);
      if (n < 0) {
        throw std::runtime_error("take on '" + topic_ + "': " + dds_error(n));
      }
      if (n == 0) {
        return false;
      }
      if (!info.valid_data) {
        continue;  // instance-state change (e.g. all writers gone), no data
      }
      out.info.source_timestamp_ns = info.source_timestamp;
      out.info.reception_timestamp_ns = sample.reception_ns;
      out.info.publication_gid = publication_gid(info.publication_handle);
      return true;
    }
  }

  bool take_in_place(const std::function<void(const std::uint8_t* data, std::size_t size, const SampleInfo& info)>&
                         consume) override {
    struct Unref {
      void operator()(ddsi_serdata* d) const { ddsi_serdata_unref(d); }
    };
    for (;;) {
      ddsi_serdata* raw = nullptr;
      dds_sample_info_t info;
      const int n = dds_takecdr(entity_, &raw, 1, &info, DDS_ANY_STATE);
      if (n < 0) {
        throw std::runtime_error("take on '" + topic_ + "': " + dds_error(n));
      }
      if (n == 0) {
        return false;
      }
      std::unique_ptr<ddsi_serdata, Unref> held(raw);
      if (!info.valid_data) {
        continue;  // instance-state change (e.g. all writers gone), no data
      }
      // Data samples of this reader come from our sertype's constructors.
      const auto* d = static_cast<const OpaqueSerdata*>(raw);
      SampleInfo si;
      si.source_timestamp_ns = info.source_timestamp;
      si.reception_timestamp_ns = d->created_ns;
      si.publication_gid = publication_gid(info.publication_handle);
      consume(d->bytes.get(), d->size, si);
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
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(entity_, &st) != DDS_RETCODE_OK) {
      return 0;
    }
    return static_cast<std::int32_t>(st.current_count);
  }
  void set_on_matched(std::function<void(const MatchedStatus&)> cb) override { set_matched(std::move(cb)); }
  void set_on_qos_event(std::function<void(const QosEvent&)> cb) override { set_qos_event(std::move(cb)); }
  QosEventCounts qos_event_counts() const override { return counts(); }

 private:
  Gid publication_gid(dds_instance_handle_t handle) {
    std::lock_guard<std::mutex> lock(gid_cache_mutex_);
    if (auto it = gid_cache_.find(handle); it != gid_cache_.end()) {
      return it->second;
    }
    Gid gid;
    if (dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(entity_, handle)) {
      gid = to_gid(ep->key);
      dds_builtintopic_free_endpoint(ep);
      gid_cache_.emplace(handle, gid);
    }
    return gid;
  }

  static void on_data_available(dds_entity_t, void* arg) noexcept {
    auto* self = static_cast<CycloneReader*>(arg);
    std::lock_guard<std::mutex> lock(self->callback_mutex_);
    invoke_user_callback("data available", self->on_data_);
  }
  static void on_subscription_matched(dds_entity_t, const dds_subscription_matched_status_t st, void* arg) noexcept {
    static_cast<CycloneReader*>(arg)->deliver_matched(st.total_count, static_cast<int32_t>(st.current_count),
                                                      st.current_count_change);
  }
  static void on_requested_incompatible_qos(dds_entity_t, const dds_requested_incompatible_qos_status_t st,
                                            void* arg) noexcept {
    static_cast<CycloneReader*>(arg)->deliver_qos_event(QosEventKind::requested_incompatible_qos, st.total_count,
                                                        st.total_count_change, policy_name(st.last_policy_id));
  }
  static void on_sample_lost(dds_entity_t, const dds_sample_lost_status_t st, void* arg) noexcept {
    static_cast<CycloneReader*>(arg)->deliver_qos_event(QosEventKind::sample_lost, st.total_count,
                                                        st.total_count_change, nullptr);
  }
  static void on_requested_deadline_missed(dds_entity_t, const dds_requested_deadline_missed_status_t st,
                                           void* arg) noexcept {
    static_cast<CycloneReader*>(arg)->deliver_qos_event(QosEventKind::requested_deadline_missed, st.total_count,
                                                        st.total_count_change, nullptr);
  }

  std::function<void()> on_data_;  // guarded by callback_mutex_
  std::mutex gid_cache_mutex_;
  std::unordered_map<dds_instance_handle_t, Gid> gid_cache_;
};

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(std::shared_ptr<ParticipantCore> core) : core_(std::move(core)) {}
  ~CycloneParticipant() override {
    // Writers/readers may outlive this object and keep the DDS participant;
    // the graph listener must not outlive it.
    core_->set_graph_listener({});
  }

  Gid gid() const override { return core_->gid(); }
  std::uint32_t domain_id() const override { return core_->domain_id(); }

  std::unique_ptr<Writer> create_writer(const std::string& dds_topic, const std::string& dds_type,
                                        const QosProfile& qos, const WriterOptions& options) override {
    return std::make_unique<CycloneWriter>(core_, dds_topic, dds_type, qos, options);
  }
  std::unique_ptr<Reader> create_reader(const std::string& dds_topic, const std::string& dds_type,
                                        const QosProfile& qos, const ReaderOptions& options) override {
    return std::make_unique<CycloneReader>(core_, dds_topic, dds_type, qos, options);
  }
  void set_graph_listener(std::function<void(const GraphEvent&)> listener) override {
    core_->set_graph_listener(std::move(listener));
  }
  std::vector<GraphEvent> graph_snapshot() const override { return core_->graph_snapshot(); }

 private:
  std::shared_ptr<ParticipantCore> core_;
};

class CycloneMiddleware final : public Middleware {
 public:
  std::string_view name() const override { return "cyclonedds"; }

  std::unique_ptr<Participant> create_participant(std::uint32_t domain_id,
                                                  const ParticipantOptions& options) override {
    if (domain_id > kMaxDomainId) {
      throw std::invalid_argument("create_participant: domain id " + std::to_string(domain_id) +
                                  " is out of range 0.." + std::to_string(kMaxDomainId));
    }
    auto domain = domains_.acquire(domain_id, options.localhost_only);
    auto core = std::make_shared<ParticipantCore>(std::move(domain), domain_id, options);
    core->start_graph();
    return std::make_unique<CycloneParticipant>(std::move(core));
  }

 private:
  DomainRegistry domains_;
};

}  // namespace

}  // namespace mantis::rmw::cyclone

extern "C" __attribute__((visibility("default"))) mantis::rmw::Middleware* mantis_rmw_create_middleware(
    std::uint32_t abi) {
  if (abi != mantis::rmw::kPluginAbiVersion) {
    return nullptr;
  }
  return new mantis::rmw::cyclone::CycloneMiddleware();
}
