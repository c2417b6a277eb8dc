// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis topic list|info|echo|hz|bw|pub|type`, after ros2 topic (no daemon: each call
// discovers the graph itself for up to --spin-time seconds).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>

#include "cli_common.hpp"

namespace mi = mantis_interfaces;
using namespace std::chrono_literals;

namespace
{

struct QosOptions
{
  std::string reliability, durability;
  int depth = 10;
};

void add_qos_options(CLI::App * cmd, QosOptions & q)
{
  cmd->add_option("--qos-reliability", q.reliability,
    "reliable or best_effort (default: what the publishers offer)");
  cmd->add_option("--qos-durability", q.durability,
    "volatile or transient_local (default: what the publishers offer)");
  cmd->add_option("--qos-depth", q.depth, "History depth (keep_last)")->capture_default_str();
}

// As ros2 does: reliable / transient_local only when every publisher offers it.
mantis::QoS adapted_qos(const mantis::Node & node, const std::string & topic, const QosOptions & q)
{
  mantis::QoS qos(static_cast<std::size_t>(std::max(1, q.depth)));
  const auto pubs = node.get_publishers_info_by_topic(topic);
  bool all_reliable = !pubs.empty(), all_transient = !pubs.empty();
  for (const auto & p : pubs) {
    all_reliable = all_reliable && p.qos.reliability == mantis::Reliability::reliable;
    all_transient = all_transient && p.qos.durability == mantis::Durability::transient_local;
  }
  if (!q.reliability.empty()) {
    qos.profile().reliability = mantis_cli::parse_reliability(q.reliability);
  } else if (!all_reliable) {
    qos.best_effort();
  }
  if (!q.durability.empty()) {
    qos.profile().durability = mantis_cli::parse_durability(q.durability);
  } else if (all_transient) {
    qos.transient_local();
  }
  return qos;
}

std::string upper(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) {return std::toupper(c);});
  return s;
}

std::string duration_text(mantis::rmw::DurationNs ns)
{
  if (ns == mantis::rmw::kInfiniteDuration) {return "Infinite";}
  return std::to_string(ns) + " nanoseconds";
}

void print_endpoint(const mantis::TopicEndpointInfo & e)
{
  const auto & q = e.qos;
  std::cout << "Node name: " << e.node_name << "\n"
            << "Node namespace: " << e.node_namespace << "\n"
            << "Topic type: " << e.topic_type << "\n"
            << "Endpoint type: "
            << (e.endpoint_type == mantis::EndpointType::publisher ? "PUBLISHER" : "SUBSCRIPTION")
            << "\n"
            << "GID: " << e.gid.to_string() << "\n"
            << "QoS profile:\n"
            << "  Reliability: " << upper(mantis::rmw::to_string(q.reliability)) << "\n"
            << "  History (Depth): " << upper(mantis::rmw::to_string(q.history)) << " ("
            << q.depth << ")\n"
            << "  Durability: " << upper(mantis::rmw::to_string(q.durability)) << "\n"
            << "  Lifespan: " << duration_text(q.lifespan) << "\n"
            << "  Deadline: " << duration_text(q.deadline) << "\n"
            << "  Liveliness: " << upper(mantis::rmw::to_string(q.liveliness)) << "\n"
            << "  Liveliness lease duration: " << duration_text(q.liveliness_lease_duration)
            << "\n\n";
}

// Types of `topic` after waiting for discovery; empty when it never appeared.
std::vector<std::string> wait_for_topic(const mantis::Node & node, const std::string & topic,
  double spin_time)
{
  auto types = [&] {
      auto all = node.get_topic_names_and_types();
      auto it = all.find(topic);
      return it == all.end() ? std::vector<std::string>{} : it->second;
    };
  mantis_cli::settle_graph(node, spin_time, [&] {return !types().empty();});
  return types();
}

// Topics given without a leading slash are taken as absolute, as ros2 topic does.
std::string absolute(const std::string & topic)
{
  return topic.empty() || topic[0] == '/' ? topic : "/" + topic;
}

// Spins until `done()` or shutdown; `every_second` runs once per second.
void spin_loop(mantis_cli::CliNode & cli, const std::function<bool()> & done,
  const std::function<void()> & every_second = nullptr, double duration = 0)
{
  mantis::SingleThreadedExecutor executor;
  executor.add_node(cli.node);
  const auto start = std::chrono::steady_clock::now();
  auto next_tick = start + 1s;
  while (cli.context->ok() && !done()) {
    executor.spin_once(50ms);
    const auto now = std::chrono::steady_clock::now();
    if (every_second && now >= next_tick) {
      every_second();
      next_tick += 1s;
    }
    if (duration > 0 && now - start >= std::chrono::duration<double>(duration)) {break;}
  }
  executor.remove_node(cli.node);
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{
    "Inspect and use ROS 2 topics (ros2 topic style). Each call discovers the DDS graph "
    "itself (no daemon), waiting up to --spin-time seconds."};
  app.require_subcommand(1);
  double spin_time = 2.0;
  app.add_option("--spin-time", spin_time, "Seconds to wait for discovery")->capture_default_str();

  auto * list = app.add_subcommand("list", "List topics ('/topic [pkg/msg/Type]' with -t)");
  bool show_types = false;
  list->add_flag("-t,--show-types", show_types, "Show each topic's type");

  std::string topic;
  auto * info = app.add_subcommand("info", "Type and publisher/subscription counts of a topic");
  info->add_option("topic", topic, "Topic name, e.g. /chatter")->required();
  bool verbose = false;
  info->add_flag("-v,--verbose", verbose, "List every endpoint: node, type, GID, QoS");

  auto * type_cmd = app.add_subcommand("type", "Print a topic's type");
  type_cmd->add_option("topic", topic, "Topic name")->required();

  auto * echo = app.add_subcommand("echo",
      "Print messages as YAML, each followed by '---' (decoded by type name)");
  echo->add_option("topic", topic, "Topic name")->required();
  std::string type_name;
  echo->add_option("type", type_name, "Message type (default: the type the graph reports)");
  bool once = false, no_arr = false, no_str = false;
  std::string field;
  echo->add_flag("--once", once, "Print one message and exit");
  echo->add_option("--field", field, "Print only this (dotted) field, e.g. header.stamp.sec");
  echo->add_flag("--no-arr", no_arr, "Print array sizes instead of contents");
  echo->add_flag("--no-str", no_str, "Print string sizes instead of contents");
  QosOptions qos_opts;
  add_qos_options(echo, qos_opts);

  auto * hz = app.add_subcommand("hz",
      "Print the receive rate once per second (bytes are not decoded)");
  hz->add_option("topic", topic, "Topic name")->required();
  std::size_t window = 10000;
  hz->add_option("-w,--window", window, "Messages in the rate window")->capture_default_str();
  double duration = 0;
  hz->add_option("--duration", duration, "Exit after this many seconds (0: run until Ctrl-C)");
  add_qos_options(hz, qos_opts);
  hz->footer(
    "Once per second prints\n  average rate: X\n  \tmin: Ys max: Ys std dev: Zs window: N\n"
    "over the arrival times of the last N messages (at most --window), or 'no new messages'.");

  auto * bw = app.add_subcommand("bw", "Print the received bandwidth (serialised bytes) per second");
  bw->add_option("topic", topic, "Topic name")->required();
  std::size_t bw_window = 100;
  bw->add_option("-w,--window", bw_window, "Messages in the window")->capture_default_str();
  bw->add_option("--duration", duration, "Exit after this many seconds (0: run until Ctrl-C)");
  add_qos_options(bw, qos_opts);

  auto * pub = app.add_subcommand("pub", "Publish a message given as YAML");
  pub->add_option("topic", topic, "Topic name")->required();
  pub->add_option("type", type_name, "Message type, e.g. std_msgs/msg/String")->required();
  std::string values = "{}";
  pub->add_option("values", values, "Field values as YAML, e.g. \"{data: hello}\"");
  double rate = 1.0;
  pub->add_option("-r,--rate", rate, "Publishing rate in Hz")->capture_default_str();
  bool pub_once = false;
  pub->add_flag("-1,--once", pub_once, "Publish one message and exit");
  int times = 0;
  pub->add_option("-t,--times", times, "Publish this many messages and exit (0: forever)");
  int wait_matching = 1;
  pub->add_option("-w,--wait-matching-subscriptions", wait_matching,
    "With --once/--times: wait (up to --spin-time) for this many subscriptions first")
  ->capture_default_str();
  QosOptions pub_qos;
  pub_qos.reliability = "reliable";
  pub_qos.durability = "volatile";
  add_qos_options(pub, pub_qos);

  CLI11_PARSE(app, argc, argv);

  try {
    auto cli = mantis_cli::make_cli_node(argv[0], "topic");
    const mantis::Node & node = *cli.node;
    topic = absolute(topic);

    if (*list) {
      mantis_cli::settle_graph(node, spin_time);
      for (const auto & [name, types] : node.get_topic_names_and_types()) {
        std::cout << name;
        if (show_types) {
          std::cout << " [";
          for (std::size_t i = 0; i < types.size(); ++i) {
            std::cout << (i ? ", " : "") << types[i];
          }
          std::cout << "]";
        }
        std::cout << "\n";
      }
      return 0;
    }

    if (*info || *type_cmd) {
      const auto types = wait_for_topic(node, topic, spin_time);
      if (types.empty()) {
        std::cerr << "Unknown topic '" << topic << "'\n";
        return 1;
      }
      if (*type_cmd) {
        for (const auto & t : types) {std::cout << t << "\n";}
        return 0;
      }
      mantis_cli::settle_graph(node, 0.5);
      std::cout << "Type: ";
      for (std::size_t i = 0; i < types.size(); ++i) {std::cout << (i ? ", " : "") << types[i];}
      std::cout << "\n";
      const auto pubs = node.get_publishers_info_by_topic(topic);
      const auto subs = node.get_subscriptions_info_by_topic(topic);
      if (verbose) {std::cout << "\n";}
      std::cout << "Publisher count: " << pubs.size() << "\n";
      if (verbose) {
        std::cout << "\n";
        for (const auto & e : pubs) {print_endpoint(e);}
      }
      std::cout << "Subscription count: " << subs.size() << "\n";
      if (verbose) {
        std::cout << "\n";
        for (const auto & e : subs) {print_endpoint(e);}
      }
      return 0;
    }

    if (*echo || *hz || *bw) {
      if (type_name.empty() || !*echo) {
        const auto types = wait_for_topic(node, topic, spin_time);
        if (types.empty()) {
          std::cerr << "topic " << topic << " does not appear to be published (waited "
                    << spin_time << " s; give the type to subscribe anyway)\n";
          return 1;
        }
        if (type_name.empty()) {type_name = types.front();}
      }
      const mi::TypeInfo * type = mi::find_type(type_name);
      if (type == nullptr) {
        std::cerr << "The message type '" << type_name << "' seen on " << topic
                  << " is not known to Mantis (see `mantis interface list`)\n";
        return 1;
      }
      const mantis::QoS qos = adapted_qos(node, topic, qos_opts);

      if (*echo) {
        mi::YamlOptions yopts;
        yopts.no_arr = no_arr;
        yopts.no_str = no_str;
        bool done = false, bad_field = false;
        auto sub = cli.node->create_generic_subscription(topic, type_name, qos,
            [&](std::shared_ptr<const mantis::SerializedMessage> msg) {
              if (done) {return;}
              mi::DynamicValue v;
              if (auto st = mi::decode_dynamic(*type, msg->data.data(), msg->data.size(), v);
              !st.ok())
              {
                std::cerr << "cannot decode a " << type_name << " sample on " << topic << ": "
                          << st.message() << "\n";
                return;
              }
              const mi::DynamicValue * shown = &v;
              if (!field.empty()) {
                shown = v.find_path(field);
                if (shown == nullptr) {
                  bad_field = true;
                  done = true;
                  return;
                }
              }
              std::string text = mi::to_yaml(*shown, yopts);
              if (!text.empty() && text.back() != '\n') {text += '\n';}
              std::cout << text << "---\n" << std::flush;
              if (once) {done = true;}
            });
        spin_loop(cli, [&] {return done;});
        if (bad_field) {
          std::cerr << "--field " << field << ": no such field in " << type_name << "\n";
          return 1;
        }
        return 0;
      }

      if (*hz) {
        std::deque<std::chrono::steady_clock::time_point> stamps;
        std::uint64_t seen_at_print = 0, received = 0;
        auto sub = cli.node->create_generic_subscription(topic, type_name, qos,
            [&](std::shared_ptr<const mantis::SerializedMessage>) {
              stamps.push_back(std::chrono::steady_clock::now());
              ++received;
              while (stamps.size() > std::max<std::size_t>(window, 2)) {stamps.pop_front();}
            });
        spin_loop(cli, [] {return false;}, [&] {
            if (received == seen_at_print || stamps.size() < 2) {
              if (received == seen_at_print) {std::cout << "no new messages\n" << std::flush;}
              return;
            }
            seen_at_print = received;
            std::vector<double> d;
            for (std::size_t i = 1; i < stamps.size(); ++i) {
              d.push_back(std::chrono::duration<double>(stamps[i] - stamps[i - 1]).count());
            }
            const double mean = std::accumulate(d.begin(), d.end(), 0.0) / d.size();
            double var = 0;
            for (double x : d) {var += (x - mean) * (x - mean);}
            var /= d.size();
            std::printf("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n",
            1.0 / mean, *std::min_element(d.begin(), d.end()), *std::max_element(d.begin(), d.end()),
            std::sqrt(var), stamps.size());
            std::fflush(stdout);
          }, duration);
        return 0;
      }

      // bw
      struct Sample { std::chrono::steady_clock::time_point t; std::size_t bytes; };
      std::deque<Sample> samples;
      auto sub = cli.node->create_generic_subscription(topic, type_name, qos,
          [&](std::shared_ptr<const mantis::SerializedMessage> msg) {
            samples.push_back({std::chrono::steady_clock::now(), msg->data.size()});
            while (samples.size() > bw_window) {samples.pop_front();}
          });
      std::cout << "Subscribed to [" << topic << "]\n" << std::flush;
      auto human = [](double b) {
          char buf[64];
          if (b >= 1e6) {std::snprintf(buf, sizeof(buf), "%.2f MB", b / 1e6);}
          else if (b >= 1e3) {std::snprintf(buf, sizeof(buf), "%.2f KB", b / 1e3);}
          else {std::snprintf(buf, sizeof(buf), "%.0f B", b);}
          return std::string(buf);
        };
      spin_loop(cli, [] {return false;}, [&] {
          if (samples.size() < 2) {return;}
          const double span =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - samples.front().t).count();
          std::size_t total = 0, mn = SIZE_MAX, mx = 0;
          for (const auto & s : samples) {
            total += s.bytes; mn = std::min(mn, s.bytes); mx = std::max(mx, s.bytes);
          }
          std::cout << human(total / span) << "/s from " << samples.size() << " messages\n"
                    << "\tMessage size mean: " << human(double(total) / samples.size())
                    << " min: " << human(mn) << " max: " << human(mx) << "\n" << std::flush;
        }, duration);
      return 0;
    }

    // pub
    const mi::TypeInfo * type = mi::find_type(type_name);
    if (type == nullptr) {
      std::cerr << "The message type '" << type_name << "' is not known to Mantis\n";
      return 1;
    }
    const mi::DynamicValue value = mantis_cli::yaml_to_dynamic(values, "values");
    std::vector<std::uint8_t> bytes;
    if (auto st = mi::encode_dynamic(*type, value, bytes); !st.ok()) {
      std::cerr << "values for " << type_name << ": " << st.message() << "\n";
      return 1;
    }
    mi::DynamicValue shown;
    (void)mi::decode_dynamic(*type, bytes.data(), bytes.size(), shown);
    mantis::QoS qos(static_cast<std::size_t>(std::max(1, pub_qos.depth)));
    qos.profile().reliability = mantis_cli::parse_reliability(pub_qos.reliability);
    qos.profile().durability = mantis_cli::parse_durability(pub_qos.durability);
    auto publisher = cli.node->create_generic_publisher(topic, type_name, qos);
    if (pub_once) {times = 1;}
    if (times > 0 && wait_matching > 0) {
      std::cout << "Waiting for at least " << wait_matching << " matching subscription(s)...\n";
      publisher->wait_for_matched(static_cast<std::size_t>(wait_matching),
        std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(spin_time)));
    }
    std::cout << "publisher: beginning loop\n";
    const auto period = std::chrono::duration<double>(1.0 / std::max(rate, 1e-3));
    auto next = std::chrono::steady_clock::now();
    for (int n = 1; cli.context->ok() && (times == 0 || n <= times); ++n) {
      publisher->publish(bytes.data(), bytes.size());
      std::cout << "publishing #" << n << ": " << type_name << "\n" << mi::to_yaml(shown) << "\n"
                << std::flush;
      if (times != 0 && n == times) {break;}
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      cli.context->sleep_for(next - std::chrono::steady_clock::now());
    }
    // Let reliable delivery finish before the writer goes away.
    cli.context->sleep_for(std::chrono::milliseconds(300));
    return 0;
  } catch (const std::exception & e) {
    std::cerr << "mantis topic: " << e.what() << "\n";
    return 1;
  }
}
