// Publishers, subscriptions (typed and generic), timers, clocks, services and clients:
// the type-independent parts.
#include <cstring>
#include <exception>
#include <stdexcept>
#include <thread>

#include "endpoint_user_data.hpp"
#include "mantis_interfaces/registry.hpp"
#include "mantis_interfaces/type_hash.hpp"
#include "mantis_runtime/client.hpp"
#include "mantis_runtime/clock.hpp"
#include "mantis_runtime/generic.hpp"
#include "mantis_runtime/graph.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/service.hpp"
#include "mantis_runtime/subscription.hpp"
#include "mantis_runtime/timer.hpp"

namespace mantis {
namespace {

/// what() of the exception being handled (inside a catch block), or a stand-in for non-std ones.
std::string current_exception_text() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception not derived from std::exception";
  }
}

bool wait_count(detail::NodeBase& node, std::size_t count, std::chrono::nanoseconds timeout,
                const std::function<std::size_t()>& current) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  detail::GraphCache& graph = node.context().graph();
  std::uint64_t seen = graph.version();
  while (current() < count) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline || !node.context().ok()) return false;
    // Matching may trail the graph event a little: re-check at least every 20 ms.
    const auto slice = std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(20));
    seen = graph.wait_for_change(seen, slice);
  }
  return true;
}

MessageInfo to_info(const rmw::SampleInfo& s) {
  MessageInfo info;
  info.source_timestamp_ns = s.source_timestamp_ns;
  info.received_timestamp_ns = s.reception_timestamp_ns;
  info.publisher_gid = s.publication_gid;
  info.from_intra_process = false;
  return info;
}

QosProfile validated(const QoS& qos) {
  qos.profile().validate();
  return qos.profile();
}

std::uint64_t fnv1a(const rmw::Gid& gid) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::uint8_t b : gid.data) {
    h ^= b;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace

std::string detail::endpoint_user_data(std::string_view ros_type, const std::string& user_data) {
  const std::string_view hash = mantis_interfaces::type_hash(ros_type);
  if (hash.empty() || user_data.find("typehash=") != std::string::npos) return user_data;
  return "typehash=" + std::string(hash) + ";" + user_data;
}

// ------------------------------------------------------------------ publisher

PublisherBase::PublisherBase(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                             const mantis_interfaces::TypeInfo& type, const QoS& qos,
                             const PublisherOptions& options)
    : node_(std::move(node)),
      topic_(node_->resolve(topic, "topic")),
      type_(&type),
      qos_(validated(qos)),
      transient_local_(qos_.durability == Durability::transient_local),
      node_serializations_(node_->serialization_counter(topic_)) {
  rmw::WriterOptions wo;
  wo.user_data = detail::endpoint_user_data(type.ros_name, options.user_data);
  wo.batch_writes = options.batch_writes;
  wo.batch_flush_period = options.batch_flush_period.count();
  writer_ = node_->context().participant().create_writer(to_dds_topic(topic_),
                                                         std::string(type.dds_name), qos_, wo);
  ipc_topic_ = node_->context().intra_process().topic(topic_);
  node_->add_endpoint(writer_->gid(), true);
}

PublisherBase::~PublisherBase() { node_->remove_endpoint(writer_->gid()); }

std::size_t PublisherBase::get_intra_process_subscription_count() const {
  std::vector<std::shared_ptr<detail::IpcSubscriptionBase>> subs;
  ipc_topic_->subscriptions(type_, qos_, subs);
  return subs.size();
}

std::size_t PublisherBase::get_subscription_count() const {
  return static_cast<std::size_t>(std::max(0, writer_->matched_readers())) +
         get_intra_process_subscription_count();
}

bool PublisherBase::wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const {
  return wait_count(*node_, count, timeout, [this] { return get_subscription_count(); });
}

void PublisherBase::write_bytes(const std::vector<std::uint8_t>& bytes) {
  if (auto st = writer_->write(bytes.data(), bytes.size()); !st.ok()) {
    write_failures_.fetch_add(1, std::memory_order_relaxed);
    MANTIS_WARN_THROTTLE(node_->logger(), 1000, "publisher on {}: DDS write failed: {}", topic_,
                         st.message());
  }
}

void PublisherBase::publish_serialized(const std::uint8_t* data, std::size_t size) {
  if (auto st = writer_->write(data, size); !st.ok()) {
    write_failures_.fetch_add(1, std::memory_order_relaxed);
    MANTIS_WARN_THROTTLE(node_->logger(), 1000, "publisher on {}: DDS write failed: {}", topic_,
                         st.message());
  }
}

// ------------------------------------------------------------------ subscription

SubscriptionBase::SubscriptionBase(std::shared_ptr<detail::NodeBase> node,
                                   const std::string& topic,
                                   const mantis_interfaces::TypeInfo& type, const QoS& qos,
                                   const SubscriptionOptions& options, bool intra_process)
    : detail::Executable(node, node->group_or_default(options.callback_group)),
      topic_(node_->resolve(topic, "topic")),
      type_(&type),
      qos_(validated(qos)),
      intra_process_(intra_process),
      middleware_delivery_(options.deliver_on_middleware_thread) {
  rmw::ReaderOptions ro;
  ro.user_data = detail::endpoint_user_data(type.ros_name, options.user_data);
  ro.ignore_local = intra_process;
  reader_ = node_->context().participant().create_reader(to_dds_topic(topic_),
                                                         std::string(type.dds_name), qos_, ro);
  if (middleware_delivery_) {
    dds_ready_.store(false);  // the executor never takes from DDS (start_middleware_delivery)
  } else {
    reader_->set_on_data_available([this] {
      dds_ready_.store(true);
      node_->notify();
    });
  }
  if (intra_process) ipc_topic_ = node_->context().intra_process().topic(topic_);
  node_->add_endpoint(reader_->gid(), false);
}

SubscriptionBase::~SubscriptionBase() {
  reader_->set_on_data_available(nullptr);
  node_->remove_endpoint(reader_->gid());
}

std::size_t SubscriptionBase::get_publisher_count() const {
  std::size_t n = static_cast<std::size_t>(std::max(0, reader_->matched_writers()));
  if (intra_process_) {
    // In-process writers are not matched to an ignore_local reader: count them by graph.
    for (const TopicEndpointInfo& e : node_->context().graph().endpoints(to_dds_topic(topic_), true)) {
      if (e.gid.same_participant(reader_->gid())) ++n;
    }
  }
  return n;
}

bool SubscriptionBase::wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const {
  return wait_count(*node_, count, timeout, [this] { return get_publisher_count(); });
}

bool SubscriptionBase::try_claim() { return dds_ready_.load() || has_queued(); }

void SubscriptionBase::execute() {
  if (dispatch_queued()) return;
  if (middleware_delivery_) return;
  dds_ready_.store(false);
  // Deserialised straight from the middleware's copy of the sample (no
  // intermediate buffer). Several samples may wait behind one notification,
  // so after a take the subscription stays ready until a take finds none.
  reader_->take_in_place([this](const std::uint8_t* data, std::size_t size, const rmw::SampleInfo& info) {
    dds_ready_.store(true);
    dispatch_bytes(data, size, to_info(info));
  });
}

void SubscriptionBase::start_middleware_delivery() {
  if (!middleware_delivery_) return;
  reader_->set_on_data_available([this] { drain_middleware(); });
  drain_middleware();  // what arrived before the listener was set
}

void SubscriptionBase::stop_middleware_delivery() {
  if (middleware_delivery_) reader_->set_on_data_available(nullptr);
}

void SubscriptionBase::drain_middleware() {
  std::lock_guard<std::mutex> lock(delivery_mutex_);
  bool more = true;
  while (more) {
    // An exception from the callback loses its sample only: go on with the next. One from the
    // take itself ends this drain (the next notification tries again).
    bool in_callback = false;
    try {
      more = reader_->take_in_place([&](const std::uint8_t* data, std::size_t size,
                                        const rmw::SampleInfo& info) {
        in_callback = true;
        dispatch_bytes(data, size, to_info(info));
        in_callback = false;
      });
    } catch (...) {
      more = in_callback;
      MANTIS_ERROR_THROTTLE(node_->logger(), 1000, "subscription on {}: {} threw on the middleware thread: {}",
                            topic_, in_callback ? "the callback" : "taking a sample", current_exception_text());
    }
  }
}

void SubscriptionBase::report_bad_sample(const std::string& error) {
  dropped_.fetch_add(1, std::memory_order_relaxed);
  MANTIS_WARN_THROTTLE(node_->logger(), 1000,
                       "subscription on {} ({}): dropped an undecodable sample ({} so far): {}",
                       topic_, type_->ros_name, dropped_.load(), error);
}

// ------------------------------------------------------------------ generic

namespace {
const mantis_interfaces::TypeInfo& find_type_or_throw(const std::string& type_name) {
  const mantis_interfaces::TypeInfo* t = mantis_interfaces::find_type(type_name);
  if (t == nullptr) {
    throw std::invalid_argument("unknown message type '" + type_name +
                                "' (not generated by mantis_interfaces)");
  }
  return *t;
}
}  // namespace

GenericPublisher::GenericPublisher(std::shared_ptr<detail::NodeBase> node, const std::string& topic,
                                   const std::string& type_name, const QoS& qos)
    : node_(std::move(node)),
      topic_(node_->resolve(topic, "topic")),
      type_name_(type_name),
      type_(&find_type_or_throw(type_name)),
      qos_(validated(qos)) {
  rmw::WriterOptions wo;
  wo.user_data = detail::endpoint_user_data(type_->ros_name, {});
  writer_ = node_->context().participant().create_writer(to_dds_topic(topic_),
                                                         std::string(type_->dds_name), qos_, wo);
  ipc_topic_ = node_->context().intra_process().topic(topic_);
  node_->add_endpoint(writer_->gid(), true);
}

GenericPublisher::~GenericPublisher() { node_->remove_endpoint(writer_->gid()); }

void GenericPublisher::publish(const std::uint8_t* data, std::size_t size) {
  std::vector<std::shared_ptr<detail::IpcSubscriptionBase>> subs;
  ipc_topic_->subscriptions(type_, qos_, subs);
  if (!subs.empty()) {
    auto msg = std::make_shared<SerializedMessage>();
    msg->data.assign(data, data + size);
    msg->info.source_timestamp_ns = detail::system_now_ns();
    msg->info.received_timestamp_ns = msg->info.source_timestamp_ns;
    msg->info.publisher_gid = writer_->gid();
    msg->info.from_intra_process = true;
    for (auto& s : subs) s->push_serialized(msg);
  }
  if (qos_.durability == Durability::transient_local || writer_->matched_readers() > 0) {
    if (auto st = writer_->write(data, size); !st.ok()) {
      MANTIS_WARN_THROTTLE(node_->logger(), 1000, "generic publisher on {}: DDS write failed: {}",
                           topic_, st.message());
    }
  }
}

std::size_t GenericPublisher::get_subscription_count() const {
  std::vector<std::shared_ptr<detail::IpcSubscriptionBase>> subs;
  ipc_topic_->subscriptions(type_, qos_, subs);
  return static_cast<std::size_t>(std::max(0, writer_->matched_readers())) + subs.size();
}

bool GenericPublisher::wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const {
  return wait_count(*node_, count, timeout, [this] { return get_subscription_count(); });
}

GenericSubscription::GenericSubscription(std::shared_ptr<detail::NodeBase> node,
                                         const std::string& topic, const std::string& type_name,
                                         const QoS& qos, Callback callback,
                                         const SubscriptionOptions& options)
    : detail::Executable(node, node->group_or_default(options.callback_group)),
      topic_(node_->resolve(topic, "topic")),
      type_name_(type_name),
      callback_(std::move(callback)) {
  const mantis_interfaces::TypeInfo& type = find_type_or_throw(type_name);
  rmw::ReaderOptions ro;
  ro.user_data = detail::endpoint_user_data(type.ros_name, options.user_data);
  reader_ = node_->context().participant().create_reader(
      to_dds_topic(topic_), std::string(type.dds_name), validated(qos), ro);
  reader_->set_on_data_available([this] {
    ready_.store(true);
    node_->notify();
  });
  node_->add_endpoint(reader_->gid(), false);
}

GenericSubscription::~GenericSubscription() {
  reader_->set_on_data_available(nullptr);
  node_->remove_endpoint(reader_->gid());
}

std::size_t GenericSubscription::get_publisher_count() const {
  return static_cast<std::size_t>(std::max(0, reader_->matched_writers()));
}

bool GenericSubscription::wait_for_matched(std::size_t count, std::chrono::nanoseconds timeout) const {
  return wait_count(*node_, count, timeout, [this] { return get_publisher_count(); });
}

bool GenericSubscription::try_claim() { return ready_.load(); }

void GenericSubscription::execute() {
  rmw::SerializedSample sample;
  ready_.store(false);
  if (!reader_->take(sample)) return;
  ready_.store(true);
  auto msg = std::make_shared<SerializedMessage>();
  msg->data = std::move(sample.data);
  msg->info = to_info(sample.info);
  received_.fetch_add(1, std::memory_order_relaxed);
  callback_(std::move(msg));
}

// ------------------------------------------------------------------ clock, time, timer

Time::Time(const builtin_interfaces::msg::Time& msg, ClockType type)
    : ns_(static_cast<std::int64_t>(msg.sec) * 1'000'000'000 + msg.nanosec), type_(type) {}

builtin_interfaces::msg::Time Time::to_msg() const {
  builtin_interfaces::msg::Time t;
  std::int64_t sec = ns_ / 1'000'000'000;
  std::int64_t nsec = ns_ % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(nsec);
  return t;
}

Time Clock::now() const {
  switch (type_) {
    case ClockType::steady_time:
      return Time(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count(),
                  type_);
    case ClockType::ros_time:
      if (override_active_.load()) return Time(override_ns_.load(), type_);
      return Time(detail::system_now_ns(), type_);
    case ClockType::system_time:
      break;
  }
  return Time(detail::system_now_ns(), type_);
}

void Clock::set_ros_time_override_active(bool active) {
  if (type_ != ClockType::ros_time) {
    throw std::invalid_argument("only a ROS-time clock can follow simulation time");
  }
  override_active_.store(active);
}

void Clock::set_ros_time_override(std::int64_t ns) { override_ns_.store(ns); }

TimerBase::TimerBase(std::shared_ptr<detail::NodeBase> node, std::shared_ptr<CallbackGroup> group,
                     std::chrono::nanoseconds period, Callback callback,
                     std::shared_ptr<Clock> clock)
    : detail::Executable(std::move(node), std::move(group)),
      period_(period),
      callback_(std::move(callback)),
      clock_(std::move(clock)) {
  if (period_ <= std::chrono::nanoseconds(0)) {
    throw std::invalid_argument("timer period must be positive, got " +
                                std::to_string(period_.count()) + " ns");
  }
  if (!callback_) throw std::invalid_argument("timer callback is empty");
  sim_ = clock_ && clock_->ros_time_is_active();
  next_ns_ = clock_now() + period_.count();
}

std::int64_t TimerBase::clock_now() const {
  if (clock_) return clock_->now().nanoseconds();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void TimerBase::cancel() { canceled_.store(true); }

void TimerBase::reset() {
  {
    std::lock_guard lock(mutex_);
    sim_ = clock_ && clock_->ros_time_is_active();
    next_ns_ = clock_now() + period_.count();
  }
  canceled_.store(false);
  node_->notify();
}

std::chrono::nanoseconds TimerBase::time_until_trigger() const {
  std::lock_guard lock(mutex_);
  return std::chrono::nanoseconds(next_ns_ - clock_now());
}

bool TimerBase::try_claim() {
  if (canceled_.load()) return false;
  std::lock_guard lock(mutex_);
  const bool sim = clock_ && clock_->ros_time_is_active();
  const std::int64_t now = clock_now();
  if (sim != sim_) {  // the time base changed (use_sim_time): restart the period
    sim_ = sim;
    next_ns_ = now + period_.count();
    return false;
  }
  if (now < next_ns_) return false;
  next_ns_ += period_.count();
  if (next_ns_ <= now) next_ns_ = now + period_.count();  // skip missed periods
  claimed_.fetch_add(1);
  return true;
}

void TimerBase::execute() {
  if (claimed_.fetch_sub(1) <= 0) {
    claimed_.fetch_add(1);
    return;
  }
  calls_.fetch_add(1, std::memory_order_relaxed);
  callback_();
}

std::optional<detail::SteadyTime> TimerBase::next_deadline() const {
  if (canceled_.load()) return std::nullopt;
  std::lock_guard lock(mutex_);
  if (clock_ && clock_->ros_time_is_active()) return std::nullopt;  // woken by /clock
  const std::int64_t left = next_ns_ - clock_now();
  return std::chrono::steady_clock::now() + std::chrono::nanoseconds(std::max<std::int64_t>(0, left));
}

// ------------------------------------------------------------------ services

namespace detail {
void write_request_header(std::vector<std::uint8_t>& bytes, const RequestHeader& h) {
  static_assert(std::endian::native == std::endian::little, "CDR little-endian host assumed");
  std::memcpy(bytes.data() + 4, &h.client_guid, 8);
  std::memcpy(bytes.data() + 12, &h.sequence_number, 8);
}
bool read_request_header(const std::uint8_t* data, std::size_t size, RequestHeader& h) {
  if (size < 4 + kRequestHeaderSize) return false;
  const bool big = data[1] == 0x00;
  std::memcpy(&h.client_guid, data + 4, 8);
  std::memcpy(&h.sequence_number, data + 12, 8);
  if (big) {
    h.client_guid = __builtin_bswap64(h.client_guid);
    h.sequence_number = static_cast<std::int64_t>(
        __builtin_bswap64(static_cast<std::uint64_t>(h.sequence_number)));
  }
  return true;
}
}  // namespace detail

ServiceBase::ServiceBase(std::shared_ptr<detail::NodeBase> node, const std::string& service_name,
                         const mantis_interfaces::ServiceInfo& info, const QoS& qos,
                         std::shared_ptr<CallbackGroup> group)
    : detail::Executable(std::move(node), std::move(group)),
      name_(node_->resolve(service_name, "service")),
      info_(&info) {
  const QosProfile q = validated(qos);
  auto& p = node_->context().participant();
  // Both endpoints of a service carry the service type's hash (as rmw does).
  rmw::ReaderOptions ro;
  ro.user_data = detail::endpoint_user_data(info.ros_name, {});
  rmw::WriterOptions wo;
  wo.user_data = ro.user_data;
  request_reader_ = p.create_reader(to_dds_request_topic(name_),
                                    std::string(info.request->dds_name), q, ro);
  reply_writer_ = p.create_writer(to_dds_reply_topic(name_), std::string(info.response->dds_name), q, wo);
  request_reader_->set_on_data_available([this] {
    ready_.store(true);
    node_->notify();
  });
  node_->add_endpoint(request_reader_->gid(), false);
  node_->add_endpoint(reply_writer_->gid(), true);
}

ServiceBase::~ServiceBase() {
  request_reader_->set_on_data_available(nullptr);
  node_->remove_endpoint(request_reader_->gid());
  node_->remove_endpoint(reply_writer_->gid());
}

bool ServiceBase::try_claim() { return ready_.load(); }

void ServiceBase::execute() {
  rmw::SerializedSample sample;
  ready_.store(false);
  if (!request_reader_->take(sample)) return;
  ready_.store(true);
  detail::RequestHeader h;
  std::string error;
  std::vector<std::uint8_t> reply;
  if (!detail::read_request_header(sample.data.data(), sample.data.size(), h)) {
    error = "request of " + std::to_string(sample.data.size()) + " bytes has no request header";
  } else {
    error = handle(sample.data.data(), sample.data.size(), reply);
  }
  if (!error.empty()) {
    bad_.fetch_add(1, std::memory_order_relaxed);
    MANTIS_WARN_THROTTLE(node_->logger(), 1000, "service {} ({}): dropped a request: {}", name_,
                         info_->ros_name, error);
    return;
  }
  detail::write_request_header(reply, h);
  handled_.fetch_add(1, std::memory_order_relaxed);
  // A client that has just appeared may not be matched on the reply topic yet.
  for (int i = 0; i < 200 && reply_writer_->matched_readers() == 0 && node_->context().ok(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (auto st = reply_writer_->write(reply.data(), reply.size()); !st.ok()) {
    MANTIS_WARN_THROTTLE(node_->logger(), 1000, "service {}: cannot send the reply: {}", name_,
                         st.message());
  }
}

ClientBase::ClientBase(std::shared_ptr<detail::NodeBase> node, const std::string& service_name,
                       const mantis_interfaces::ServiceInfo& info, const QoS& qos,
                       std::shared_ptr<CallbackGroup> group)
    : detail::Executable(std::move(node), std::move(group)),
      name_(node_->resolve(service_name, "service")),
      info_(&info) {
  const QosProfile q = validated(qos);
  auto& p = node_->context().participant();
  rmw::ReaderOptions ro;
  ro.user_data = detail::endpoint_user_data(info.ros_name, {});
  rmw::WriterOptions wo;
  wo.user_data = ro.user_data;
  request_writer_ = p.create_writer(to_dds_request_topic(name_),
                                    std::string(info.request->dds_name), q, wo);
  reply_reader_ = p.create_reader(to_dds_reply_topic(name_), std::string(info.response->dds_name), q, ro);
  guid_ = fnv1a(request_writer_->gid());
  auto on_match = [this](const rmw::MatchedStatus&) {
    { std::lock_guard lock(match_mutex_); }
    match_cv_.notify_all();
  };
  request_writer_->set_on_matched(on_match);
  reply_reader_->set_on_matched(on_match);
  reply_reader_->set_on_data_available([this] {
    ready_.store(true);
    node_->notify();
  });
  node_->add_endpoint(request_writer_->gid(), true);
  node_->add_endpoint(reply_reader_->gid(), false);
}

ClientBase::~ClientBase() {
  reply_reader_->set_on_data_available(nullptr);
  reply_reader_->set_on_matched(nullptr);
  request_writer_->set_on_matched(nullptr);
  node_->remove_endpoint(request_writer_->gid());
  node_->remove_endpoint(reply_reader_->gid());
}

bool ClientBase::service_is_ready() const {
  return request_writer_->matched_readers() > 0 && reply_reader_->matched_writers() > 0;
}

bool ClientBase::wait_for_service(std::chrono::nanoseconds timeout) {
  const bool forever = timeout < std::chrono::nanoseconds(0);
  const auto deadline = std::chrono::steady_clock::now() + (forever ? std::chrono::hours(1) : timeout);
  // The matched counts are read without holding match_mutex_ (the middleware's
  // on_matched callback takes it); a notification between the check and the wait
  // is caught by the next slice.
  while (!service_is_ready()) {
    if (!node_->context().ok()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (!forever && now >= deadline) return false;
    std::unique_lock lock(match_mutex_);
    match_cv_.wait_for(lock, std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(20)));
  }
  // Discovery is asymmetric: our writer may match the server's reader a moment
  // before the server's reader matches our writer, and a volatile reliable
  // reader drops samples from a writer it does not know yet. The first time the
  // service becomes ready, give the other side a short while to catch up.
  if (!settled_.exchange(true)) {
    const auto settle = std::chrono::steady_clock::now() + kSettleTime;
    std::this_thread::sleep_until(forever ? settle : std::min(settle, deadline));
  }
  return true;
}

std::int64_t ClientBase::send(std::vector<std::uint8_t>& bytes) {
  detail::RequestHeader h;
  h.client_guid = guid_;
  h.sequence_number = sequence_.fetch_add(1) + 1;
  detail::write_request_header(bytes, h);
  if (auto st = request_writer_->write(bytes.data(), bytes.size()); !st.ok()) {
    throw std::runtime_error("client " + name_ + ": cannot send the request: " + st.message());
  }
  return h.sequence_number;
}

bool ClientBase::try_claim() { return ready_.load(); }

void ClientBase::execute() {
  rmw::SerializedSample sample;
  ready_.store(false);
  if (!reply_reader_->take(sample)) return;
  ready_.store(true);
  detail::RequestHeader h;
  if (!detail::read_request_header(sample.data.data(), sample.data.size(), h)) return;
  if (h.client_guid != guid_) return;  // a reply to another client of this service
  handle_reply(h.sequence_number, sample.data.data(), sample.data.size());
}

}  // namespace mantis
