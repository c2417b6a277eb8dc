#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mantis_bag/recorder.hpp"
#include "mantis_bag/recorder_node.hpp"
#include "mantis_runtime/context.hpp"
#include "mantis_runtime/executor.hpp"
#include "mantis_runtime/node.hpp"

namespace mantis_bag::cli
{

namespace
{
struct RecordArgs
{
  bool all = false;
  std::vector<std::string> topics;
  std::string regex;
  std::vector<std::string> exclude;
  std::string output;
  std::string compression;
  std::uint64_t max_bag_size = 0;
  double max_bag_duration = 0.0;
  std::uint64_t chunk_size = 4u << 20;
  int discovery_ms = 200;
};
}  // namespace

void register_record(CLI::App & app, ExitCode & exit_code)
{
  auto a = std::make_shared<RecordArgs>();
  CLI::App * sub = app.add_subcommand("record",
      "Record live topics into a bag directory (MCAP) without decoding them. Topics that appear "
      "later are picked up (the graph is polled every 200 ms); each topic is subscribed with a "
      "QoS matching its publishers. Ctrl-C (SIGINT) or SIGTERM closes the bag cleanly.");
  sub->add_option("topics", a->topics, "topics to record (fully qualified, e.g. /chatter)");
  sub->add_flag("-a,--all", a->all, "record every topic");
  sub->add_option("-e,--regex", a->regex, "record topics whose name matches this regex");
  sub->add_option("-x,--exclude", a->exclude, "topics not to record (with -a / --regex)");
  sub->add_option("-o,--output", a->output, "bag directory (default rosbag2_<UTC time>)");
  sub->add_option("--compression", a->compression, "chunk compression")
  ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  sub->add_option("--max-bag-size", a->max_bag_size, "split files at this many bytes (0: never)");
  sub->add_option("--max-bag-duration", a->max_bag_duration,
      "split files after this many seconds (0: never)")->check(CLI::NonNegativeNumber);
  sub->add_option("--chunk-size", a->chunk_size, "bytes of records per MCAP chunk")
  ->check(CLI::PositiveNumber);
  sub->add_option("--discovery-period-ms", a->discovery_ms, "graph poll period")
  ->check(CLI::PositiveNumber);
  sub->callback([a, &exit_code] {
      try {
        RecorderOptions ro;
        ro.all = a->all;
        for (const auto & t : a->topics) {
          ro.topics.push_back(!t.empty() && t.front() != '/' ? "/" + t : t);
        }
        ro.regex = a->regex;
        ro.exclude = a->exclude;
        ro.writer.uri = a->output.empty() ? default_bag_name() : a->output;
        ro.writer.compression = parse_compression(a->compression, "--compression");
        ro.writer.max_bagfile_size = a->max_bag_size;
        ro.writer.max_bagfile_duration_ns =
          static_cast<std::uint64_t>(a->max_bag_duration * 1e9);
        ro.writer.chunk_size = a->chunk_size;
        ro.discovery_period = std::chrono::milliseconds(a->discovery_ms);
        ro.progress = [](const std::string & line) {std::cerr << line << std::endl;};
        ro.validate();

        const char * argv0 = "mantis-bag";
        auto context = mantis::init(1, &argv0);
        auto node = std::make_shared<mantis::Node>("mantis_bag_recorder",
            mantis::NodeOptions().context(context).enable_rosout(false)
            .start_parameter_event_publisher(false).start_parameter_services(false));
        Recorder recorder(node, ro);
        recorder.start();
        mantis::SingleThreadedExecutor executor(context);
        executor.add_node(node);
        executor.spin();  // until SIGINT / SIGTERM
        executor.remove_node(node);
        recorder.stop();
        std::uint64_t total = 0;
        for (const auto & [topic, n] : recorder.message_counts()) {
          std::cerr << topic << ": " << n << " messages\n";
          total += n;
        }
        std::cerr << "recorded " << total << " messages to " << ro.writer.uri.string() << "\n";
        exit_code.value = recorder.write_errors() == 0 ? 0 : 3;
      } catch (const std::exception & e) {
        std::cerr << "mantis-bag record: " << e.what() << "\n";
        exit_code.value = 2;
      }
    });
}

}  // namespace mantis_bag::cli
