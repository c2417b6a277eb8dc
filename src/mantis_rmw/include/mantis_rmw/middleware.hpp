// The middleware interface of Mantis: participants, writers and readers that
// move serialised CDR samples by DDS topic and type name, plus graph discovery.
//
// This layer knows no message types. A sample is the complete CDR payload as
// it travels in DDS, starting with the 4-byte encapsulation header
// (00 01 00 00 for plain little-endian CDR). Names are DDS names: the runtime
// maps "/scanner/points" to "rt/scanner/points" and "sensor_msgs/msg/Image" to
// "sensor_msgs::msg::dds_::Image_" before calling in here.
//
// Threading model
// - Every object here is thread-safe: any method may be called from any thread.
// - Endpoint callbacks (on_data_available, on_matched, on_qos_event) run on a
//   middleware thread (for Cyclone DDS: its receive or delivery thread, or
//   the thread that wrote a local sample). They must be short and must not
//   block; the intended use is to wake an executor (notify a condition
//   variable). They may call take(), write(), matched_*() and the snapshot
//   queries, but must not create or destroy entities, destroy the object that
//   invokes them, or replace their own callback (that deadlocks).
// - The graph listener runs on a thread of its participant (and, for the
//   replay, on the thread installing it). It may create and destroy writers
//   and readers, but must not call set_graph_listener().
// - Setting a callback to an empty std::function removes it. When the setter
//   returns, the previous callback is no longer running and will not be called
//   again.
// - Destroying a Writer or Reader waits until its callbacks have finished.
//   Writers and readers keep their participant's DDS resources alive, so
//   objects may be destroyed in any order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mantis_rmw/gid.hpp"
#include "mantis_rmw/qos.hpp"

namespace mantis::rmw {

/// Outcome of a hot-path operation (write, wait): ok, or an error with a reason.
class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status success() { return Status(); }
  static Status error(std::string message) { return Status(std::move(message)); }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  /// Empty when ok().
  const std::string& message() const { return message_; }

 private:
  explicit Status(std::string message) : ok_(false), message_(std::move(message)) {}
  bool ok_ = true;
  std::string message_;
};

/// DDS topic names are limited to 256 characters (as in rmw).
inline constexpr std::size_t kMaxTopicNameLength = 256;

struct ParticipantOptions {
  /// Security enclave; goes into the participant USER_DATA as "enclave=<e>;".
  std::string enclave = "/";
  /// Appended verbatim to the USER_DATA after the enclave entry.
  std::string user_data;
  /// Discover and talk over the loopback interface only (127.0.0.1). Tests
  /// set it; from_environment() sets it from ROS_LOCALHOST_ONLY=1 or
  /// ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
  bool localhost_only = false;

  /// Options with localhost_only taken from the environment (see above).
  static ParticipantOptions from_environment();
};

struct WriterOptions {
  /// Endpoint USER_DATA, e.g. "typehash=RIHS01_<64 hex>;".
  std::string user_data;
  /// How long write() may block on a reliable writer whose history is full of
  /// unacknowledged data before it fails with a "timeout" Status.
  DurationNs max_blocking_time = 1'000'000'000;
  /// Pack small samples written in quick succession into shared datagrams, as
  /// ddsperf's publisher does: several times the throughput for messages of a
  /// few hundred bytes to 2 KB, at the cost of latency. A queued sample leaves
  /// when its datagram is full, on flush(), with the next sample too large to
  /// batch (over 3 KB, sent at once), or at the latest about batch_flush_period
  /// after it was written. Cyclone DDS only (other backends send every sample
  /// at once). Cyclone's switch is process-wide: once a batching writer exists,
  /// this backend's other writers flush after each write, but DDS writers the
  /// application creates itself in the same process batch too.
  bool batch_writes = false;
  /// See batch_writes; must be > 0 when it is set.
  DurationNs batch_flush_period = 1'000'000;
};

struct ReaderOptions {
  /// Endpoint USER_DATA, e.g. "typehash=RIHS01_<64 hex>;".
  std::string user_data;
  /// Do not receive samples written by writers of the same participant.
  bool ignore_local = false;
};

/// Metadata of a received sample.
struct SampleInfo {
  /// Time stamp the writer attached (source_timestamp_ns of write()).
  std::int64_t source_timestamp_ns = 0;
  /// System time (ns since the Unix epoch) when the middleware assembled the
  /// sample: the last fragment's arrival for remote writers, the write call
  /// for writers in this process.
  std::int64_t reception_timestamp_ns = 0;
  /// GUID of the writer that wrote it (zero if the writer is already gone).
  Gid publication_gid;
};

/// A received sample: the CDR bytes exactly as received (encapsulation header
/// included) and their metadata. DDS writers pad samples to a multiple of 4
/// bytes; byte 3 & 0x3 of the header (the options' padding count) says how
/// many trailing bytes are padding. Reuse one across take()
/// calls to keep the buffer's capacity.
struct SerializedSample {
  std::vector<std::uint8_t> data;
  SampleInfo info;
};

/// Change of the number of matched remote endpoints.
struct MatchedStatus {
  std::int32_t current_count = 0;         ///< endpoints matched now
  std::int32_t current_count_change = 0;  ///< change since the last callback
  std::uint32_t total_count = 0;          ///< ever matched
};

enum class QosEventKind : std::uint8_t {
  offered_incompatible_qos,    ///< writer: a reader requested more than we offer
  requested_incompatible_qos,  ///< reader: a writer offers less than we request
  sample_lost,                 ///< reader: a sample never arrived (best effort gap, history overflow at the writer)
  offered_deadline_missed,     ///< writer: did not write within its deadline
  requested_deadline_missed,   ///< reader: no sample within its deadline
};
const char* to_string(QosEventKind kind);

struct QosEvent {
  QosEventKind kind = QosEventKind::sample_lost;
  std::uint32_t total_count = 0;        ///< cumulative count of this kind
  std::int32_t total_count_change = 0;  ///< change since the previous event of this kind
  /// For incompatible-QoS events: the DDS policy that failed last, e.g.
  /// "reliability", "durability", "deadline", "liveliness". Empty otherwise.
  std::string policy;
};

/// Cumulative event counters of one endpoint.
struct QosEventCounts {
  std::uint32_t incompatible_qos = 0;  ///< offered (writer) or requested (reader)
  std::uint32_t sample_lost = 0;       ///< reader only
  std::uint32_t deadline_missed = 0;
};

class Writer {
 public:
  virtual ~Writer() = default;

  /// Publishes one sample. `cdr` points to `size` bytes including the 4-byte
  /// encapsulation header (size >= 4); the bytes are copied before return.
  /// When size is not a multiple of 4, the sample is zero-padded to the next
  /// multiple and the copy's header gets the padding count in its option bits
  /// (byte 3, bits 0-1), as DDS-XTypes prescribes and Cyclone's own
  /// serialiser does; readers then receive the padded sample.
  /// source_timestamp_ns == 0 means "now" (system clock). Fails (never
  /// throws) on a malformed argument, or with "timeout" when a reliable
  /// writer could not queue the sample within WriterOptions::max_blocking_time.
  virtual Status write(const std::uint8_t* cdr, std::size_t size,
                       std::int64_t source_timestamp_ns = 0) = 0;

  /// Blocks until every matched reliable reader has acknowledged everything
  /// written so far, or the timeout passes ("timeout" Status).
  virtual Status wait_for_acknowledgments(DurationNs timeout) = 0;

  /// Sends the samples a batching writer (WriterOptions::batch_writes) has
  /// queued now. Nothing to do for other writers, and the default.
  virtual void flush() {}

  virtual Gid gid() const = 0;
  virtual const std::string& topic() const = 0;
  virtual const std::string& type() const = 0;
  virtual const QosProfile& qos() const = 0;

  /// Number of readers matched now (local and remote).
  virtual std::int32_t matched_readers() const = 0;
  virtual void set_on_matched(std::function<void(const MatchedStatus&)> callback) = 0;
  /// offered_incompatible_qos and offered_deadline_missed.
  virtual void set_on_qos_event(std::function<void(const QosEvent&)> callback) = 0;
  virtual QosEventCounts qos_event_counts() const = 0;

  /// Publishes one sample of `size` bytes (size >= 4) that `fill` writes
  /// straight into the middleware's own sample buffer, which saves the copy
  /// write() makes (a serialiser writes its output there directly).
  /// `fill(dst)` must write all of dst[0, size), encapsulation header
  /// included, and return ok; when it returns an error nothing is published
  /// and that Status is returned. Padding, timestamps and errors as write().
  /// The default fills a temporary buffer and calls write().
  virtual Status write_in_place(std::size_t size, const std::function<Status(std::uint8_t* dst)>& fill,
                                std::int64_t source_timestamp_ns = 0);
};

class Reader {
 public:
  virtual ~Reader() = default;

  /// Non-blocking: moves the oldest unread sample into `out` and returns
  /// true, or returns false when none is waiting. Only samples carrying data
  /// are returned (instance-state changes are dropped here).
  virtual bool take(SerializedSample& out) = 0;

  /// Called (on a middleware thread) when new samples arrive. Arrivals may
  /// be coalesced into one call: after a call, take() until it returns false.
  /// Samples already waiting when the callback is installed do not trigger
  /// it, so take() once after installing it.
  virtual void set_on_data_available(std::function<void()> callback) = 0;

  virtual Gid gid() const = 0;
  virtual const std::string& topic() const = 0;
  virtual const std::string& type() const = 0;
  virtual const QosProfile& qos() const = 0;

  /// Number of writers matched now (local and remote).
  virtual std::int32_t matched_writers() const = 0;
  virtual void set_on_matched(std::function<void(const MatchedStatus&)> callback) = 0;
  /// requested_incompatible_qos, sample_lost and requested_deadline_missed.
  virtual void set_on_qos_event(std::function<void(const QosEvent&)> callback) = 0;
  virtual QosEventCounts qos_event_counts() const = 0;

  /// As take(), but lends the oldest unread data sample to `consume` where
  /// the middleware keeps it, instead of copying it into a SerializedSample:
  /// `data` (size bytes, as take() would return them) is valid only during the
  /// call, so a deserialiser reads it in place. Returns false without calling
  /// `consume` when no sample is waiting. `consume` runs on the calling thread
  /// with no middleware lock held; an exception from it propagates (the
  /// sample is then consumed). The default takes into a temporary
  /// SerializedSample.
  virtual bool take_in_place(
      const std::function<void(const std::uint8_t* data, std::size_t size, const SampleInfo& info)>& consume);
};

inline Status Writer::write_in_place(std::size_t size, const std::function<Status(std::uint8_t* dst)>& fill,
                                     std::int64_t source_timestamp_ns) {
  std::vector<std::uint8_t> buffer(size);
  if (Status st = fill(buffer.data()); !st.ok()) return st;
  return write(buffer.data(), buffer.size(), source_timestamp_ns);
}

inline bool Reader::take_in_place(
    const std::function<void(const std::uint8_t* data, std::size_t size, const SampleInfo& info)>& consume) {
  SerializedSample sample;
  if (!take(sample)) return false;
  consume(sample.data.data(), sample.data.size(), sample.info);
  return true;
}

enum class EntityKind : std::uint8_t { participant, writer, reader };
const char* to_string(EntityKind kind);

/// An entity of the DDS domain appearing (alive) or disappearing, seen
/// through the DDS builtin topics (DCPSParticipant, DCPSPublication,
/// DCPSSubscription). Covers this process's own entities as well as remote ones.
struct GraphEvent {
  EntityKind kind = EntityKind::participant;
  bool alive = true;
  Gid gid;
  /// The participant the entity belongs to (== gid for participants).
  Gid participant_gid;
  /// Endpoints only: DDS topic and type names and QoS as offered/requested.
  std::string topic;
  std::string type;
  QosProfile qos;
  /// USER_DATA as text (participants: "enclave=/;", endpoints: "typehash=...;").
  std::string user_data;
  /// True when the entity belongs to the participant reporting the event.
  bool own = false;
};

class Participant {
 public:
  virtual ~Participant() = default;

  virtual Gid gid() const = 0;
  virtual std::uint32_t domain_id() const = 0;

  /// Creates a writer. Throws std::invalid_argument naming the bad input
  /// (empty or over-long topic, empty type, invalid QoS) and
  /// std::runtime_error with the DDS error when the middleware refuses.
  virtual std::unique_ptr<Writer> create_writer(const std::string& dds_topic,
                                                const std::string& dds_type,
                                                const QosProfile& qos,
                                                const WriterOptions& options = {}) = 0;
  /// Creates a reader; errors as create_writer.
  virtual std::unique_ptr<Reader> create_reader(const std::string& dds_topic,
                                                const std::string& dds_type,
                                                const QosProfile& qos,
                                                const ReaderOptions& options = {}) = 0;

  /// Installs the graph listener. Before the call returns, the listener
  /// receives an alive event for every entity currently known (the snapshot),
  /// and from then on every change, in order and never concurrently. So no
  /// change is missed or seen twice. An empty function removes the listener.
  virtual void set_graph_listener(std::function<void(const GraphEvent&)> listener) = 0;

  /// Every entity currently known to be alive (participants and endpoints,
  /// own and remote).
  virtual std::vector<GraphEvent> graph_snapshot() const = 0;
};

class Middleware {
 public:
  virtual ~Middleware() = default;

  /// Implementation name, e.g. "cyclonedds".
  virtual std::string_view name() const = 0;

  /// Creates a DDS participant on `domain_id` (0..232). The runtime creates
  /// one per process and shares it across nodes; tests may create several.
  /// Throws std::invalid_argument for a bad domain id and std::runtime_error
  /// when the middleware cannot start (message includes the DDS reason).
  virtual std::unique_ptr<Participant> create_participant(std::uint32_t domain_id,
                                                          const ParticipantOptions& options) = 0;
};

/// Highest valid ROS domain id (UDP port arithmetic of the DDSI mapping).
inline constexpr std::uint32_t kMaxDomainId = 232;

/// ROS_DOMAIN_ID (default 0 when unset or empty). Throws std::invalid_argument
/// naming the variable when it is not an integer in 0..232. The runtime calls
/// this and passes the value to create_participant().
std::uint32_t domain_id_from_environment();

/// True for ROS_LOCALHOST_ONLY=1 or ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
bool localhost_only_from_environment();

}  // namespace mantis::rmw
