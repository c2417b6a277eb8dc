#include "mantis_bag/player.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/recorder.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/generic.hpp"
#include "mantis_runtime/publisher.hpp"
#include "rosgraph_msgs/msg/clock.hpp"

namespace mantis_bag
{

void PlayerOptions::validate() const
{
  if (uri.empty()) {throw std::invalid_argument("PlayerOptions.uri is empty");}
  if (!(rate > 0.0) || !std::isfinite(rate)) {
    throw std::invalid_argument("PlayerOptions.rate must be a positive number, got " +
            std::to_string(rate));
  }
  if (clock_hz && (!(*clock_hz > 0.0) || !std::isfinite(*clock_hz))) {
    throw std::invalid_argument("PlayerOptions.clock_hz must be positive, got " +
            std::to_string(*clock_hz));
  }
  for (const auto & [from, to] : remaps) {
    if (from.empty() || from.front() != '/' || to.empty() || to.front() != '/') {
      throw std::invalid_argument("PlayerOptions.remaps: '" + from + ":=" + to +
              "' must map fully qualified names ('/a:=/b')");
    }
  }
}

std::map<std::string, QosProfile> load_qos_overrides(const std::filesystem::path & file)
{
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument("QoS override file " + file.string() + ": " + e.what());
  }
  if (!root.IsMap()) {
    throw std::invalid_argument("QoS override file " + file.string() +
            ": expected a map of topic name -> QoS fields");
  }
  std::map<std::string, QosProfile> out;
  for (const auto & entry : root) {
    const std::string topic = entry.first.as<std::string>();
    if (!entry.second.IsMap()) {
      throw std::invalid_argument("QoS override file " + file.string() + ": topic " + topic +
              ": expected a map of QoS fields");
    }
    // Unspecified fields keep the default profile's values.
    YAML::Node merged = YAML::Load(qos_profiles_to_yaml({QosProfile{}}))[0];
    for (const auto & field : entry.second) {
      const std::string key = field.first.as<std::string>();
      if (!merged[key]) {
        throw std::invalid_argument("QoS override file " + file.string() + ": topic " + topic +
                ": unknown field '" + key + "'");
      }
      merged[key] = field.second;
    }
    YAML::Emitter e;
    e << YAML::BeginSeq << merged << YAML::EndSeq;
    out[topic] = qos_profiles_from_yaml(e.c_str(), file.string() + ": " + topic).at(0);
  }
  return out;
}

mantis::QoS playback_qos(const std::vector<QosProfile> & offered)
{
  std::vector<mantis::QosProfile> rmw;
  for (const auto & q : offered) {rmw.push_back(from_bag_qos(q));}
  mantis::QoS qos = recording_qos(rmw, 10);
  if (rmw.size() == 1) {
    // One recorded publisher: offer exactly what it offered.
    qos = mantis::QoS(rmw.front());
  }
  return qos;
}

struct Player::Impl
{
  std::shared_ptr<mantis::Node> node;
  PlayerOptions options;
  BagReader reader;
  std::map<std::string, std::shared_ptr<mantis::GenericPublisher>> publishers;  // by recorded name
  std::shared_ptr<mantis::Publisher<rosgraph_msgs::msg::Clock>> clock_pub;
  std::atomic<bool> stop{false};

  void report(const std::string & line) const
  {
    if (options.progress) {options.progress(line);} else {spdlog::info("{}", line);}
  }

  bool running() const {return !stop.load() && node->get_context()->ok();}

  /// Sleeps until `t` on the steady clock in slices of at most 50 ms, so stop/shutdown are
  /// seen. (No busy-wait: on a loaded machine yielding costs more than a sleep overshoots.)
  bool sleep_until(std::chrono::steady_clock::time_point t) const
  {
    while (running()) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= t) {return true;}
      std::this_thread::sleep_until(std::min(t, now + std::chrono::milliseconds(50)));
    }
    return false;
  }
};

Player::Player(std::shared_ptr<mantis::Node> node, PlayerOptions options)
: impl_(std::make_unique<Impl>())
{
  if (!node) {throw std::invalid_argument("Player: node is null");}
  options.validate();
  impl_->node = std::move(node);
  impl_->options = std::move(options);
  impl_->reader.open(impl_->options.uri);
  const auto & meta = impl_->reader.metadata();
  std::set<std::string> wanted(impl_->options.topics.begin(), impl_->options.topics.end());
  for (const auto & t : wanted) {
    const bool known = std::any_of(meta.topics_with_message_count.begin(),
        meta.topics_with_message_count.end(),
        [&](const auto & m) {return m.topic_metadata.name == t;});
    if (!known) {
      throw std::invalid_argument("Player: topic " + t + " is not in bag " +
              impl_->options.uri.string());
    }
  }
  for (const auto & tm : meta.topics_with_message_count) {
    const auto & t = tm.topic_metadata;
    if (!wanted.empty() && wanted.count(t.name) == 0) {continue;}
    mantis::QoS qos = playback_qos(t.offered_qos_profiles);
    if (auto it = impl_->options.qos_overrides.find(t.name);
      it != impl_->options.qos_overrides.end())
    {
      qos = mantis::QoS(from_bag_qos(it->second));
    }
    std::string out_name = t.name;
    if (auto it = impl_->options.remaps.find(t.name); it != impl_->options.remaps.end()) {
      out_name = it->second;
    }
    impl_->publishers[t.name] = impl_->node->create_generic_publisher(out_name, t.type, qos);
    impl_->report("publishing " + t.name + (out_name != t.name ? " as " + out_name : "") +
      " [" + t.type + "] (" + mantis::rmw::to_string(qos.profile()) + "), " +
      std::to_string(tm.message_count) + " messages");
  }
  if (impl_->options.clock_hz) {
    impl_->clock_pub = impl_->node->create_publisher<rosgraph_msgs::msg::Clock>("/clock",
        mantis::ClockQoS());
    impl_->report("publishing /clock at " + std::to_string(*impl_->options.clock_hz) +
      " Hz (bag time)");
  }
}

Player::~Player() = default;

void Player::stop() {impl_->stop.store(true);}

PlaybackStats Player::play()
{
  Impl & im = *impl_;
  PlaybackStats stats;
  if (im.options.wait_for_subscribers > 0) {
    const auto deadline = std::chrono::steady_clock::now() + im.options.wait_timeout;
    for (const auto & [name, pub] : im.publishers) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds(0) ||
        !pub->wait_for_matched(im.options.wait_for_subscribers, left))
      {
        im.report("no " + std::to_string(im.options.wait_for_subscribers) +
          " subscriber(s) on " + pub->get_topic_name() + " yet; playing anyway");
      }
    }
  }
  std::vector<std::string> topics;
  for (const auto & [name, pub] : im.publishers) {topics.push_back(name);}
  if (topics.empty()) {
    im.report("nothing to play");
    return stats;
  }

  // Bag time as the /clock thread sees it: base + (steady now - steady base) * rate.
  std::mutex clock_mutex;
  std::int64_t clock_bag_base = -1;
  std::chrono::steady_clock::time_point clock_steady_base;
  std::thread clock_thread;
  if (im.clock_pub) {
    clock_thread = std::thread([&] {
          const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(1.0 / *im.options.clock_hz));
          auto next = std::chrono::steady_clock::now();
          while (im.sleep_until(next)) {
            next += period;
            std::int64_t t = -1;
            {
              std::lock_guard<std::mutex> lock(clock_mutex);
              if (clock_bag_base >= 0) {
                t = clock_bag_base + static_cast<std::int64_t>(
                  std::chrono::duration<double, std::nano>(
                    std::chrono::steady_clock::now() - clock_steady_base).count() *
                  im.options.rate);
              }
            }
            if (t < 0) {continue;}
            rosgraph_msgs::msg::Clock msg;
            msg.clock.sec = static_cast<std::int32_t>(t / 1000000000);
            msg.clock.nanosec = static_cast<std::uint32_t>(t % 1000000000);
            im.clock_pub->publish(msg);
          }
        });
  }

  const std::uint64_t bag_start = im.reader.metadata().starting_time_ns;
  do {
    BagReadOptions ro;
    ro.topics = topics;
    ro.start_offset_ns = im.options.start_offset_ns;
    MessageCursor cursor = im.reader.messages(ro);
    MessageView m;
    bool first = true;
    std::uint64_t t0 = 0;
    std::chrono::steady_clock::time_point s0;
    std::uint64_t count = 0;
    while (im.running()) {
      Status st = cursor.next(&m);
      if (st.code() == Status::Code::kEndOfData) {break;}
      if (!st) {throw BagError("playing " + im.options.uri.string() + ": " + st.message());}
      if (first) {
        first = false;
        t0 = m.log_time;
        s0 = std::chrono::steady_clock::now();
        std::lock_guard<std::mutex> lock(clock_mutex);
        clock_bag_base = static_cast<std::int64_t>(std::max(t0, bag_start));
        clock_steady_base = s0;
      }
      const double offset_ns = static_cast<double>(m.log_time - t0) / im.options.rate;
      const auto due = s0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double, std::nano>(offset_ns));
      if (!im.sleep_until(due)) {break;}
      const auto lateness = std::chrono::steady_clock::now() - due;
      auto it = im.publishers.find(m.channel->topic);
      if (it == im.publishers.end()) {continue;}
      it->second->publish(reinterpret_cast<const std::uint8_t *>(m.data.data()), m.data.size());
      stats.lateness_ns.push_back(
        std::chrono::duration_cast<std::chrono::nanoseconds>(lateness).count());
      ++stats.messages_published;
      ++stats.per_topic[m.channel->topic];
      if (++count % 1000 == 0) {im.report("published " + std::to_string(count) + " messages");}
    }
    ++stats.loops;
    im.report("pass " + std::to_string(stats.loops) + " done: " + std::to_string(count) +
      " messages");
  } while (im.options.loop && im.running());

  im.stop.store(true);
  if (clock_thread.joinable()) {clock_thread.join();}
  return stats;
}

}  // namespace mantis_bag
