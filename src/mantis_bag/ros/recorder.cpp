#include "mantis_bag/recorder.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <deque>
#include <regex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "mantis_interfaces/registry.hpp"
#include "mantis_runtime/generic.hpp"

namespace mantis_bag
{

namespace
{

QosDuration to_bag_duration(mantis::rmw::DurationNs ns)
{
  if (ns == mantis::rmw::kInfiniteDuration) {return QosDuration::infinite();}
  return {ns / 1000000000, static_cast<std::uint64_t>(ns % 1000000000)};
}

mantis::rmw::DurationNs from_bag_duration(const QosDuration & d)
{
  if (d == QosDuration::infinite() || (d.sec == 0 && d.nsec == 0)) {
    return mantis::rmw::kInfiniteDuration;
  }
  return d.sec * 1000000000 + static_cast<std::int64_t>(d.nsec);
}

std::int64_t system_now_ns()
{
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
    std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

Compression parse_compression(const std::string & name, const std::string & what)
{
  if (name.empty() || name == "none") {return Compression::kNone;}
  if (name == "zstd") {return Compression::kZstd;}
  if (name == "lz4") {return Compression::kLz4;}
  throw std::invalid_argument(what + ": unknown compression '" + name +
          "' (expected zstd, lz4 or none)");
}

std::string default_bag_name()
{
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof(buf), "rosbag2_%Y_%m_%d-%H_%M_%S", &tm);
  return buf;
}

void RecorderOptions::validate() const
{
  if (!all && regex.empty() && topics.empty()) {
    throw std::invalid_argument(
            "RecorderOptions: nothing to record: give topics, all=true or a regex");
  }
  if (!regex.empty()) {
    try {
      std::regex r(regex);
    } catch (const std::regex_error & e) {
      throw std::invalid_argument("RecorderOptions.regex '" + regex + "' is invalid: " + e.what());
    }
  }
  for (const auto & t : topics) {
    if (t.empty() || t.front() != '/') {
      throw std::invalid_argument(
              "RecorderOptions.topics: '" + t + "' is not a fully qualified name (expected '/...')");
    }
  }
  if (discovery_period.count() <= 0) {
    throw std::invalid_argument("RecorderOptions.discovery_period must be positive");
  }
  if (writer_nice < 0 || writer_nice > 19) {
    throw std::invalid_argument("RecorderOptions.writer_nice must be 0..19, got " +
            std::to_string(writer_nice));
  }
  if (max_queued_bytes == 0) {
    throw std::invalid_argument("RecorderOptions.max_queued_bytes must be positive");
  }
  writer.validate();
}

QosProfile to_bag_qos(const mantis::QosProfile & qos)
{
  QosProfile out;
  out.history = qos.history == mantis::History::keep_all ? HistoryPolicy::kKeepAll :
    HistoryPolicy::kKeepLast;
  out.depth = qos.history == mantis::History::keep_all ? 0 :
    static_cast<std::uint64_t>(std::max(qos.depth, 0));
  out.reliability = qos.reliability == mantis::Reliability::reliable ?
    ReliabilityPolicy::kReliable : ReliabilityPolicy::kBestEffort;
  out.durability = qos.durability == mantis::Durability::transient_local ?
    DurabilityPolicy::kTransientLocal : DurabilityPolicy::kVolatile;
  out.deadline = to_bag_duration(qos.deadline);
  out.lifespan = to_bag_duration(qos.lifespan);
  out.liveliness = qos.liveliness == mantis::rmw::Liveliness::manual_by_topic ?
    LivelinessPolicy::kManualByTopic : LivelinessPolicy::kAutomatic;
  out.liveliness_lease_duration = to_bag_duration(qos.liveliness_lease_duration);
  return out;
}

mantis::QosProfile from_bag_qos(const QosProfile & qos)
{
  mantis::QosProfile out;
  out.history = qos.history == HistoryPolicy::kKeepAll ? mantis::History::keep_all :
    mantis::History::keep_last;
  out.depth = qos.depth == 0 ? 10 : static_cast<std::int32_t>(std::min<std::uint64_t>(qos.depth,
      1u << 20));
  out.reliability = qos.reliability == ReliabilityPolicy::kBestEffort ?
    mantis::Reliability::best_effort : mantis::Reliability::reliable;
  out.durability = qos.durability == DurabilityPolicy::kTransientLocal ?
    mantis::Durability::transient_local : mantis::Durability::volatile_;
  out.deadline = from_bag_duration(qos.deadline);
  out.lifespan = from_bag_duration(qos.lifespan);
  out.liveliness = qos.liveliness == LivelinessPolicy::kManualByTopic ?
    mantis::rmw::Liveliness::manual_by_topic : mantis::rmw::Liveliness::automatic;
  out.liveliness_lease_duration = from_bag_duration(qos.liveliness_lease_duration);
  return out;
}

mantis::QoS recording_qos(const std::vector<mantis::QosProfile> & offered, std::size_t depth)
{
  mantis::QoS qos(depth);
  if (offered.empty()) {return qos;}
  const bool all_reliable = std::all_of(offered.begin(), offered.end(), [](const auto & q) {
        return q.reliability == mantis::Reliability::reliable;
      });
  const bool all_transient = std::all_of(offered.begin(), offered.end(), [](const auto & q) {
        return q.durability == mantis::Durability::transient_local;
      });
  if (all_reliable) {qos.reliable();} else {qos.best_effort();}
  if (all_transient) {
    qos.transient_local();
    std::size_t max_depth = 1;
    for (const auto & q : offered) {
      if (q.history == mantis::History::keep_all) {
        max_depth = std::max(max_depth, depth);
      } else {
        max_depth = std::max(max_depth, static_cast<std::size_t>(std::max(q.depth, 1)));
      }
    }
    qos.keep_last(std::max(max_depth, depth));
  }
  return qos;
}

struct Recorder::Impl
{
  std::shared_ptr<mantis::Node> node;
  RecorderOptions options;
  std::optional<std::regex> regex;
  std::set<std::string> exclude;

  mutable std::mutex mutex;          // writer, counts, subscriptions
  BagWriter writer;
  bool open = false;
  std::map<std::string, std::shared_ptr<mantis::GenericSubscription>> subscriptions;
  std::map<std::string, std::uint64_t> counts;
  std::set<std::string> warned;
  std::shared_ptr<mantis::TimerBase> timer;
  std::atomic<std::uint64_t> write_errors{0};

  void report(const std::string & line) const
  {
    if (options.progress) {options.progress(line);} else {spdlog::info("{}", line);}
  }

  bool wanted(const std::string & topic) const
  {
    if (exclude.count(topic) != 0) {return false;}
    if (options.all) {return true;}
    if (regex) {return std::regex_search(topic, *regex);}
    return std::find(options.topics.begin(), options.topics.end(), topic) != options.topics.end();
  }

  // Background writer (options.background_writer): received messages wait here in order.
  struct Pending
  {
    TopicHandle handle;
    std::string topic;
    std::shared_ptr<const mantis::SerializedMessage> msg;
    std::int64_t recv;
    std::int64_t sent;
  };
  std::mutex queue_mutex;
  std::condition_variable queue_cv;  // writer: work or stop
  std::condition_variable space_cv;  // callbacks: room in the queue
  std::deque<Pending> queue;
  std::size_t queued_bytes = 0;
  bool accepting = false;
  bool stop_writer = false;
  std::thread writer_thread;

  void on_message(
    const TopicHandle & handle, const std::string & topic,
    const std::shared_ptr<const mantis::SerializedMessage> & msg)
  {
    const std::int64_t recv = msg->info.received_timestamp_ns != 0 ?
      msg->info.received_timestamp_ns : system_now_ns();
    const std::int64_t sent = msg->info.source_timestamp_ns != 0 ?
      msg->info.source_timestamp_ns : recv;
    if (!options.background_writer) {
      write_one(handle, topic, msg, recv, sent);
      return;
    }
    const std::size_t bytes = msg->data.size();
    std::unique_lock<std::mutex> lock(queue_mutex);
    // A message larger than the whole limit is queued once the queue is empty.
    space_cv.wait(lock, [&] {
        return !accepting || queue.empty() || queued_bytes + bytes <= options.max_queued_bytes;
      });
    if (!accepting) {return;}
    queue.push_back({handle, topic, msg, recv, sent});
    queued_bytes += bytes;
    lock.unlock();
    queue_cv.notify_one();
  }

  void write_one(
    const TopicHandle & handle, const std::string & topic,
    const std::shared_ptr<const mantis::SerializedMessage> & msg, std::int64_t recv, std::int64_t sent)
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!open) {return;}
    const auto bytes = std::as_bytes(std::span<const std::uint8_t>(msg->data));
    // The received message stays alive in the writer until its bytes are on disk: large
    // payloads are not copied into the chunk.
    Status st = writer.write(handle, bytes, msg, static_cast<std::uint64_t>(recv),
        static_cast<std::uint64_t>(sent));
    if (!st) {
      if (write_errors.fetch_add(1) == 0) {
        spdlog::error("recorder: writing {} failed: {}", topic, st.message());
      }
      return;
    }
    ++counts[topic];
  }

  void lower_writer_priority() const
  {
    if (options.writer_nice > 0) {
      // Linux: the nice value of a thread, addressed by its thread id.
      if (::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), options.writer_nice) != 0) {
        spdlog::warn("recorder: cannot set the writer thread's nice value to {}: {}",
          options.writer_nice, std::strerror(errno));
      }
    }
    if (options.writer_idle) {
      sched_param sp{};
      sp.sched_priority = 0;
      const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_IDLE, &sp);
      if (rc != 0) {
        spdlog::warn("recorder: cannot give the writer thread SCHED_IDLE: {}", std::strerror(rc));
      }
    }
  }

  void run_writer()
  {
    lower_writer_priority();
    std::unique_lock<std::mutex> lock(queue_mutex);
    while (true) {
      queue_cv.wait(lock, [this] {return stop_writer || !queue.empty();});
      if (queue.empty()) {return;}  // stopping and drained
      Pending p = std::move(queue.front());
      queue.pop_front();
      lock.unlock();
      write_one(p.handle, p.topic, p.msg, p.recv, p.sent);
      const std::size_t bytes = p.msg->data.size();
      p.msg.reset();  // the writer holds its own reference while the bytes are pending
      lock.lock();
      queued_bytes -= bytes;
      space_cv.notify_all();
    }
  }

  void start_writer()
  {
    std::lock_guard<std::mutex> lock(queue_mutex);
    accepting = true;
    stop_writer = false;
    writer_thread = std::thread([this] {run_writer();});
  }

  /// Lets the writer thread write everything queued, then joins it.
  void drain_writer()
  {
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      accepting = false;
      stop_writer = true;
    }
    queue_cv.notify_all();
    space_cv.notify_all();
    if (writer_thread.joinable()) {writer_thread.join();}
  }
};

Recorder::Recorder(std::shared_ptr<mantis::Node> node, RecorderOptions options)
: impl_(std::make_unique<Impl>())
{
  if (!node) {throw std::invalid_argument("Recorder: node is null");}
  options.validate();
  impl_->node = std::move(node);
  impl_->options = std::move(options);
  if (!impl_->options.regex.empty()) {impl_->regex.emplace(impl_->options.regex);}
  impl_->exclude.insert(impl_->options.exclude.begin(), impl_->options.exclude.end());
}

Recorder::~Recorder()
{
  try {
    stop();
  } catch (const std::exception & e) {
    spdlog::error("recorder: closing the bag failed: {}", e.what());
  }
}

void Recorder::start()
{
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->open) {return;}
    impl_->writer.open(impl_->options.writer);
    impl_->open = true;
  }
  if (impl_->options.background_writer) {impl_->start_writer();}
  impl_->report("recording to " + impl_->writer.directory().string());
  poll_graph();
  impl_->timer = impl_->node->create_wall_timer(impl_->options.discovery_period,
      [this] {poll_graph();});
}

std::vector<std::string> Recorder::poll_graph()
{
  std::vector<std::string> added;
  const auto topics = impl_->node->get_topic_names_and_types();
  for (const auto & [name, types] : topics) {
    if (types.empty() || !impl_->wanted(name)) {continue;}
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      if (!impl_->open || impl_->subscriptions.count(name) != 0) {continue;}
    }
    const auto publishers = impl_->node->get_publishers_info_by_topic(name);
    if (publishers.empty()) {continue;}  // only subscribers so far: wait for a publisher
    const std::string & type = types.front();
    const auto * info = mantis_interfaces::find_type(type);
    if (info == nullptr) {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      if (impl_->warned.insert(name).second) {
        impl_->report("skipping " + name + ": type " + type + " is unknown to mantis_interfaces");
      }
      continue;
    }
    std::vector<mantis::QosProfile> offered;
    TopicInfo topic_info;
    topic_info.name = name;
    topic_info.type = type;
    for (const auto & p : publishers) {
      if (p.topic_type != type) {continue;}
      offered.push_back(p.qos);
      topic_info.offered_qos_profiles.push_back(to_bag_qos(p.qos));
    }
    topic_info.schema_text = std::string(info->schema);
    const mantis::QoS qos = recording_qos(offered);

    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->open || impl_->subscriptions.count(name) != 0) {continue;}
    const TopicHandle handle = impl_->writer.create_topic(topic_info);
    Impl * impl = impl_.get();
    auto sub = impl_->node->create_generic_subscription(name, type, qos,
        [impl, handle, name](std::shared_ptr<const mantis::SerializedMessage> msg) {
          impl->on_message(handle, name, msg);
        });
    impl_->subscriptions.emplace(name, std::move(sub));
    impl_->counts.emplace(name, 0);
    impl_->report("subscribed to " + name + " [" + type + "] (" +
      mantis::rmw::to_string(qos.profile()) + ")");
    added.push_back(name);
  }
  return added;
}

void Recorder::stop()
{
  if (impl_->timer) {
    impl_->timer->cancel();
    impl_->timer.reset();
  }
  std::map<std::string, std::shared_ptr<mantis::GenericSubscription>> subs;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->open) {return;}
    if (!impl_->options.background_writer) {
      impl_->open = false;
      subs.swap(impl_->subscriptions);
      impl_->writer.close();
    }
  }
  if (impl_->options.background_writer) {
    // Everything received so far goes into the bag before it is closed.
    impl_->drain_writer();
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->open = false;
    subs.swap(impl_->subscriptions);
    impl_->writer.close();
  }
  subs.clear();
}

bool Recorder::recording() const
{
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->open;
}

std::map<std::string, std::uint64_t> Recorder::message_counts() const
{
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

std::vector<std::string> Recorder::subscribed_topics() const
{
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<std::string> out;
  for (const auto & [name, sub] : impl_->subscriptions) {out.push_back(name);}
  return out;
}

std::uint64_t Recorder::write_errors() const {return impl_->write_errors.load();}

const std::filesystem::path & Recorder::directory() const {return impl_->writer.directory();}

}  // namespace mantis_bag
