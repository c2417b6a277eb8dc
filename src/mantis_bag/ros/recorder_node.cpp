#include "mantis_bag/recorder_node.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "mantis_container/component.hpp"

namespace mantis_bag
{

RecorderNode::RecorderNode(const mantis::NodeOptions & options)
: Node("recorder", options)
{
  RecorderOptions ro;
  ro.writer.uri = declare_parameter<std::string>("uri", default_bag_name());
  ro.topics = declare_parameter<std::vector<std::string>>("topics", {});
  ro.all = declare_parameter<bool>("all", false);
  ro.regex = declare_parameter<std::string>("regex", "");
  ro.exclude = declare_parameter<std::vector<std::string>>("exclude", {});
  ro.writer.compression = parse_compression(
    declare_parameter<std::string>("compression", ""), "parameter compression");
  ro.background_writer = declare_parameter<bool>("background_writer", false);
  const auto nice = declare_parameter<std::int64_t>("writer_nice", 0);
  if (nice < 0 || nice > 19) {
    throw std::invalid_argument("recorder: parameter writer_nice must be 0..19, got " +
            std::to_string(nice));
  }
  ro.writer_nice = static_cast<int>(nice);
  ro.writer_idle = declare_parameter<bool>("writer_idle", false);
  const auto queued_mb = declare_parameter<std::int64_t>("max_queued_mb", 256);
  if (queued_mb <= 0) {
    throw std::invalid_argument("recorder: parameter max_queued_mb must be positive");
  }
  ro.max_queued_bytes = static_cast<std::size_t>(queued_mb) << 20;
  const auto max_size = declare_parameter<std::int64_t>("max_bag_size", 0);
  const auto max_duration = declare_parameter<double>("max_bag_duration", 0.0);
  if (max_size < 0 || max_duration < 0.0) {
    throw std::invalid_argument("recorder: max_bag_size and max_bag_duration must be >= 0");
  }
  ro.writer.max_bagfile_size = static_cast<std::uint64_t>(max_size);
  ro.writer.max_bagfile_duration_ns = static_cast<std::uint64_t>(max_duration * 1e9);
  recorder_ = std::make_unique<Recorder>(std::shared_ptr<mantis::Node>(this, [](mantis::Node *) {}),
      std::move(ro));
  recorder_->start();
}

RecorderNode::~RecorderNode()
{
  recorder_.reset();
}

}  // namespace mantis_bag

MANTIS_REGISTER_COMPONENT(mantis_bag::RecorderNode)
