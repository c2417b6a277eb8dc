#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mantis_bag/player.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/node.hpp"

namespace mantis_bag::cli
{

namespace
{
struct PlayArgs
{
  std::string uri;
  double rate = 1.0;
  bool loop = false;
  double start_offset = 0.0;
  std::vector<std::string> topics;
  std::vector<std::string> remaps;
  std::optional<double> clock_hz;
  std::string qos_overrides;
  std::size_t wait_for_subscribers = 0;
  double wait_timeout = 5.0;
};
}  // namespace

void register_play(CLI::App & app, ExitCode & exit_code)
{
  auto a = std::make_shared<PlayArgs>();
  CLI::App * sub = app.add_subcommand("play",
      "Publish the messages of a bag with their original timing (log-time deltas / rate on a "
      "steady clock) and recorded QoS; exits when done unless --loop.");
  sub->add_option("dir", a->uri, "bag directory or .mcap file")->required()
  ->check(CLI::ExistingPath);
  sub->add_option("-r,--rate", a->rate, "playback speed factor")->check(CLI::PositiveNumber);
  sub->add_flag("-l,--loop", a->loop, "play again and again until Ctrl-C");
  sub->add_option("--start-offset", a->start_offset, "skip this many seconds of the bag start")
  ->check(CLI::NonNegativeNumber);
  sub->add_option("--topics", a->topics, "topics to play (default all)");
  sub->add_option("--remap", a->remaps, "rename a topic: /from:=/to (repeatable)");
  sub->add_option("--clock", a->clock_hz, "publish /clock (bag time) at HZ (default 40)")
  ->expected(0, 1)->default_str("40");
  sub->add_option("--qos-overrides", a->qos_overrides,
      "YAML file: topic -> QoS fields (history, depth, reliability, durability, ...)")
  ->check(CLI::ExistingFile);
  sub->add_option("--wait-for-subscribers", a->wait_for_subscribers,
      "before playing, wait until every topic has this many subscribers");
  sub->add_option("--wait-timeout", a->wait_timeout, "seconds to wait for subscribers")
  ->check(CLI::NonNegativeNumber);
  sub->callback([a, sub, &exit_code] {
      try {
        PlayerOptions po;
        po.uri = a->uri;
        po.rate = a->rate;
        po.loop = a->loop;
        po.start_offset_ns = static_cast<std::uint64_t>(a->start_offset * 1e9);
        po.topics = a->topics;
        for (const auto & r : a->remaps) {
          const auto pos = r.find(":=");
          if (pos == std::string::npos) {
            throw std::invalid_argument("--remap '" + r + "': expected /from:=/to");
          }
          po.remaps[r.substr(0, pos)] = r.substr(pos + 2);
        }
        if (sub->count("--clock") > 0) {po.clock_hz = a->clock_hz.value_or(40.0);}
        if (!a->qos_overrides.empty()) {po.qos_overrides = load_qos_overrides(a->qos_overrides);}
        po.wait_for_subscribers = a->wait_for_subscribers;
        po.wait_timeout = std::chrono::milliseconds(static_cast<int>(a->wait_timeout * 1000));
        po.progress = [](const std::string & line) {std::cerr << line << std::endl;};

        const char * argv0 = "mantis-bag";
        auto context = mantis::init(1, &argv0);
        auto node = std::make_shared<mantis::Node>("mantis_bag_player",
            mantis::NodeOptions().context(context).enable_rosout(false)
            .start_parameter_event_publisher(false).start_parameter_services(false));
        Player player(node, po);
        PlaybackStats st = player.play();
        std::int64_t worst = 0;
        for (auto l : st.lateness_ns) {worst = std::max(worst, l);}
        for (const auto & [topic, n] : st.per_topic) {
          std::cerr << topic << ": " << n << " messages\n";
        }
        std::cerr << "published " << st.messages_published << " messages in " << st.loops
                  << " pass(es); worst lateness " << worst / 1000 << " us\n";
        exit_code.value = 0;
      } catch (const std::exception & e) {
        std::cerr << "mantis-bag play: " << e.what() << "\n";
        exit_code.value = 2;
      }
    });
}

}  // namespace mantis_bag::cli
